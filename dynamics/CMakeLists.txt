symdock_add_library(NAME dynamics DEPS symdock::kinematics symdock::problems SUNDIALS::cvodes SUNDIALS::nvecserial SUNDIALS::sunmatrixdense SUNDIALS::sunlinsoldense)

symdock_add_library(NAME dynamics DEPS symdock::kinematics SUNDIALS::cvodes SUNDIALS::nvecserial SUNDIALS::sunmatrixdense SUNDIALS::sunlinsoldense)

symdock_add_library(NAME dynamics DEPS symdock::kinematics symdock::problems SUNDIALS::cvodes_static SUNDIALS::nvecserial_static SUNDIALS::sunmatrixdense_static SUNDIALS::sunlinsoldense_static)

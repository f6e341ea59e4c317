symdock_add_library(NAME problems DEPS symdock::kinematics PRIVATE yaml-cpp)

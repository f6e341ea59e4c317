symdock_add_library(NAME kinematics DEPS Eigen3::Eigen Boost::headers)

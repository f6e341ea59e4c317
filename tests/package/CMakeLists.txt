# A downstream project: proves that an installed symdock is usable through find_package(symdock).
cmake_minimum_required(VERSION 3.25)
project(symdock_consumer CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(symdock REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE symdock::kinematics symdock::dynamics symdock::planner symdock::handoff
                                       symdock::campaign)

# A C++ program against an installed symdock: configure with -DCMAKE_PREFIX_PATH=<install prefix>.
cmake_minimum_required(VERSION 3.25)
project(symdock_example CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(symdock REQUIRED)
add_executable(plan_export_campaign plan_export_campaign.cpp)
target_link_libraries(plan_export_campaign PRIVATE symdock::planner symdock::handoff symdock::campaign)

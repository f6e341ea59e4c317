# Planner: OMPL (sampling) + Ipopt (trajectory optimisation) on top of kinematics and dynamics.
find_package(ompl 1.5 REQUIRED)  # variables only (no imported target): wrap them
find_package(Boost 1.74 REQUIRED COMPONENTS serialization filesystem system)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt>=3.11)

# OMPL_INCLUDE_DIRS lists /usr/include itself; as -isystem it breaks libstdc++'s #include_next.
set(_ompl_inc ${OMPL_INCLUDE_DIRS})
list(REMOVE_ITEM _ompl_inc /usr/include /usr/include/eigen3)
add_library(symdock_ompl INTERFACE)
target_include_directories(symdock_ompl SYSTEM INTERFACE ${_ompl_inc})
target_link_libraries(symdock_ompl INTERFACE ${OMPL_LIBRARIES} Boost::serialization Boost::filesystem Boost::system)
install(TARGETS symdock_ompl EXPORT symdockTargets)

symdock_add_library(NAME planner DEPS symdock::dynamics symdock::problems PRIVATE symdock_ompl PkgConfig::IPOPT)
# The C tracker's bridges: flight_tracker.cpp to the flight build (symdock::flight, at most 50
# joints), flight_tracker_wide.cpp to the wide host build (docs/flight.md §5.1), whose definitions
# are set on that one source.
target_link_libraries(symdock_planner PRIVATE symdock::flight symdock::flight_wide)
set_source_files_properties(flight_tracker_wide.cpp PROPERTIES COMPILE_DEFINITIONS "${SYMDOCK_FLIGHT_WIDE_DEFINITIONS}")

# Two subfolders compiled into this library (includes "planner/bound/...", "planner/ompl/..."):
#   bound/  the certified lower bound on T. Only its entry headers are installed (the plan stage and
#           the raw bound over a goal set); the evaluators, the box search and the interval
#           arithmetic are internal.
#   ompl/   the OMPL adapters of the sampling stage: internal, never installed (they include OMPL,
#           a private dependency).
file(GLOB _sub_src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bound/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/bound/*.hpp
     ${CMAKE_CURRENT_SOURCE_DIR}/ompl/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/ompl/*.hpp)
target_sources(symdock_planner PRIVATE ${_sub_src})
install(FILES bound/time_bound.hpp bound/lower_bound.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/symdock/planner/bound)

# Planner: OMPL (sampling) + Ipopt (trajectory optimisation) on top of kinematics and dynamics.
# Neither is linked into the core: the sampling stage's OMPL code and the Ipopt adapter are the OMPL
# and Ipopt modules below, which planner/sampling.cpp and planner/ipopt_client.cpp load on first use
# (docs/architecture.md "The run-time modules").
include(${PROJECT_SOURCE_DIR}/cmake/SymdockModule.cmake)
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

# SCOTCH: the KKT ordering Ipopt's MUMPS uses; ipopt_solver.cpp resets its random state per solve.
# AMD (SuiteSparse) and LAPACK: the small-system KKT solver's ordering and dense remainder
# (kkt_solver.cpp).
find_library(SCOTCH_LIBRARY NAMES scotch REQUIRED)
find_library(AMD_LIBRARY NAMES amd REQUIRED)
find_package(LAPACK REQUIRED)
symdock_add_library(NAME planner DEPS symdock::dynamics symdock::problems PRIVATE ${AMD_LIBRARY} LAPACK::LAPACK fmt::fmt ${CMAKE_DL_LIBS})
# ipopt_solver.cpp is the Ipopt module's, not the core's (below).
get_target_property(_planner_src symdock_planner SOURCES)
list(REMOVE_ITEM _planner_src ${CMAKE_CURRENT_SOURCE_DIR}/ipopt_solver.cpp)
set_property(TARGET symdock_planner PROPERTY SOURCES ${_planner_src})
# The C tracker's bridges: flight_tracker.cpp to the flight build (symdock::flight, at most 50
# joints), flight_tracker_wide.cpp to the wide host build (docs/flight.md §5.1), whose definitions
# are set on that one source.
target_link_libraries(symdock_planner PRIVATE symdock::flight symdock::flight_wide)
set_source_files_properties(flight_tracker_wide.cpp PROPERTIES COMPILE_DEFINITIONS "${SYMDOCK_FLIGHT_WIDE_DEFINITIONS}")

# Two subfolders (includes "planner/bound/...", "planner/ompl/..."):
#   bound/  the certified lower bound on T, compiled into this library. Only its entry headers are
#           installed (the plan stage and the raw bound over a goal set); the evaluators, the box
#           search and the interval arithmetic are internal.
#   ompl/   the OMPL adapters of the sampling stage: the OMPL module's sources, never installed.
file(GLOB _sub_src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bound/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/bound/*.hpp)
target_sources(symdock_planner PRIVATE ${_sub_src})
install(FILES bound/time_bound.hpp bound/lower_bound.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/symdock/planner/bound)

# The run-time modules' loader (planner/module_loader.cpp) looks in ../lib/symdock from the
# executables' folder (cmake/SymdockModule.cmake); programs built against an installed symdock find
# the installed modules through their run path.
symdock_module_reldir(_module_reldir)
set_source_files_properties(module_loader.cpp PROPERTIES COMPILE_DEFINITIONS "SYMDOCK_MODULE_RELDIR=\"${_module_reldir}\"")
if(IS_ABSOLUTE "${CMAKE_INSTALL_LIBDIR}")
  set(_module_install_dir "${CMAKE_INSTALL_LIBDIR}/symdock")
else()
  set(_module_install_dir "$<INSTALL_PREFIX>/${CMAKE_INSTALL_LIBDIR}/symdock")
endif()
target_link_options(symdock_planner INTERFACE "$<INSTALL_INTERFACE:LINKER:-rpath$<COMMA>${_module_install_dir}>")

# The OMPL module libsymdock_ompl.so (planner/ompl_module_detail.hpp): the only code that links OMPL.
file(GLOB _ompl_src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/ompl/*.cpp)
symdock_add_module(TARGET symdock_ompl_module FILE symdock_ompl SOURCES ${_ompl_src})
target_compile_features(symdock_ompl_module PRIVATE cxx_std_20)
target_link_libraries(symdock_ompl_module PRIVATE symdock_ompl Eigen3::Eigen)  # OMPL's headers include Eigen

# The Ipopt module libsymdock_ipopt.so (planner/ipopt_module_detail.hpp): the only code that links
# Ipopt and its MUMPS and SCOTCH. The small-system KKT solver it registers with Ipopt
# (planner/kkt_solver.cpp: pure code, its scratch per thread) is compiled into it as well as into
# the core (SparseLdl).
symdock_add_module(TARGET symdock_ipopt_module FILE symdock_ipopt SOURCES ipopt_solver.cpp kkt_solver.cpp)
target_compile_features(symdock_ipopt_module PRIVATE cxx_std_20)
target_link_libraries(symdock_ipopt_module PRIVATE PkgConfig::IPOPT ${SCOTCH_LIBRARY} ${AMD_LIBRARY} LAPACK::LAPACK
                                                   Eigen3::Eigen)  # Eigen: ipopt_solver.hpp's types
# Everything that links the planner finds the modules built.
add_dependencies(symdock_planner symdock_ompl_module symdock_ipopt_module)

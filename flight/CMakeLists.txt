# symdock::flight — the onboard tracker in freestanding C99 (docs/flight.md), C only, no dependency
# but libm. Consumers include "symdock_flight.h". The strict flags of docs/flight.md §2.1 (-Werror)
# are checked by the CTest flight_strict_flags, not imposed on every build of the project.
set(_flight_sources sdf_tracker.c sdf_kinematics.c sdf_trajectory.c sdf_crc.c)
set(_flight_headers symdock_flight.h sdf_host_names.h)
set(SYMDOCK_FLIGHT_WARNINGS -Wall -Wextra -Wpedantic -Wconversion -Wshadow -Wdouble-promotion -Wfloat-equal)

# The wide host build's SDF_MAX_JOINTS: the ground tracker of validation and of plans for more than
# the flight build's 50 joints (docs/flight.md §5.1). Its callers compile with the same definitions.
set(SYMDOCK_FLIGHT_WIDE_MAX_JOINTS 500)
set(SYMDOCK_FLIGHT_WIDE_DEFINITIONS SDF_HOST_WIDE_NAMES SDF_MAX_JOINTS=${SYMDOCK_FLIGHT_WIDE_MAX_JOINTS}
    CACHE INTERNAL "compile definitions of the callers of symdock::flight_wide")

# symdock_flight_library(<target> [FLOAT | WIDE]): one build of the sources; FLOAT is the host build
# of SDF_REAL=float, whose public names carry the prefix sdff_, WIDE the host build of
# SDF_MAX_JOINTS = SYMDOCK_FLIGHT_WIDE_MAX_JOINTS, prefix sdfw_ (sdf_host_names.h). The wide build's
# definitions are PRIVATE: its one caller (planner/flight_tracker_wide.cpp) sets them on its own
# source, so that they reach no other file of the target that links it.
function(symdock_flight_library target)
  cmake_parse_arguments(ARG "FLOAT;WIDE" "" "" ${ARGN})
  add_library(${target} STATIC ${_flight_sources} ${_flight_headers} sdf_internal.h)
  set_target_properties(${target} PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF
                                             POSITION_INDEPENDENT_CODE ON)
  target_compile_options(${target} PRIVATE ${SYMDOCK_FLIGHT_WARNINGS} -ffp-contract=off)
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/symdock/flight>)
  target_link_libraries(${target} PUBLIC m)
  if(ARG_FLOAT)
    target_compile_definitions(${target} PUBLIC SDF_REAL=float SDF_HOST_FLOAT_NAMES)
  elseif(ARG_WIDE)
    target_compile_definitions(${target} PRIVATE ${SYMDOCK_FLIGHT_WIDE_DEFINITIONS})
  endif()
endfunction()

symdock_flight_library(symdock_flight)
add_library(symdock::flight ALIAS symdock_flight)
set_target_properties(symdock_flight PROPERTIES EXPORT_NAME flight)
symdock_flight_library(symdock_flight_wide WIDE)
add_library(symdock::flight_wide ALIAS symdock_flight_wide)
set_target_properties(symdock_flight_wide PROPERTIES EXPORT_NAME flight_wide)
install(TARGETS symdock_flight symdock_flight_wide EXPORT symdockTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(FILES ${_flight_headers} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/symdock/flight)

# The float build for the host tests (float SIL, float unit tests); not installed.
if(SYMDOCK_BUILD_TESTS)
  symdock_flight_library(symdock_flight_float FLOAT)
  add_library(symdock::flight_float ALIAS symdock_flight_float)
endif()

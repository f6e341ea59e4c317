# symdock::flight — the onboard tracker in freestanding C99 (docs/flight.md), C only, no dependency
# but libm. Consumers include "symdock_flight.h". The strict flags of docs/flight.md §2.1 (-Werror)
# are checked by the CTest flight_strict_flags, not imposed on every build of the project.
set(_flight_sources sdf_tracker.c sdf_kinematics.c sdf_trajectory.c sdf_crc.c)
set(_flight_headers symdock_flight.h sdf_host_float_names.h)
set(SYMDOCK_FLIGHT_WARNINGS -Wall -Wextra -Wpedantic -Wconversion -Wshadow -Wdouble-promotion)

# symdock_flight_library(<target> [FLOAT]): one build of the sources; FLOAT is the host build of
# SDF_REAL=float, whose public names carry the prefix sdff_ (sdf_host_float_names.h).
function(symdock_flight_library target)
  cmake_parse_arguments(ARG "FLOAT" "" "" ${ARGN})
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
  endif()
endfunction()

symdock_flight_library(symdock_flight)
add_library(symdock::flight ALIAS symdock_flight)
set_target_properties(symdock_flight PROPERTIES EXPORT_NAME flight)
install(TARGETS symdock_flight EXPORT symdockTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(FILES ${_flight_headers} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/symdock/flight)

# The float build for the host tests (float SIL, float unit tests); not installed.
if(SYMDOCK_BUILD_TESTS)
  symdock_flight_library(symdock_flight_float FLOAT)
  add_library(symdock::flight_float ALIAS symdock_flight_float)
endif()

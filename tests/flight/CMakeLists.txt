# The flight tracker's tests (docs/flight.md §6): the unit tests of both builds, the
# software-in-the-loop flights, the strict-flags and cppcheck checks, the QEMU replays. Label: flight.
symdock_libraries(_libs)
set(_problems SYMDOCK_PROBLEMS_DIR="${PROJECT_SOURCE_DIR}/problems")

# test_flight_unit.cpp twice: the double build (test_flight) and the float build (test_flight_float,
# whose ctest names carry the prefix float.).
foreach(_variant flight flight_float)
  add_executable(test_${_variant} test_flight_unit.cpp flight_support.hpp)
  target_link_libraries(test_${_variant} PRIVATE ${_libs} symdock::${_variant} GTest::gtest GTest::gtest_main)
  target_include_directories(test_${_variant} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(test_${_variant} PRIVATE ${_problems})
  if(_variant STREQUAL "flight_float")
    set(_prefix "float.")
  else()
    set(_prefix "")
  endif()
  gtest_discover_tests(test_${_variant} TEST_PREFIX "${_prefix}" NO_PRETTY_VALUES DISCOVERY_TIMEOUT 60
                       PROPERTIES TIMEOUT 600 LABELS flight)
endforeach()

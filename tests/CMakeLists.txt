# One GoogleTest executable per tests/test_*.cpp, linked against every symdock library.
include(GoogleTest)
symdock_libraries(_libs)
file(GLOB _tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(_src ${_tests})
  get_filename_component(_name ${_src} NAME_WE)
  add_executable(${_name} ${_src})
  target_link_libraries(${_name} PRIVATE ${_libs} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${_name} PRIVATE
    SYMDOCK_PROBLEMS_DIR="${PROJECT_SOURCE_DIR}/problems"
    SYMDOCK_BINARY="$<TARGET_FILE:symdock>")
  add_dependencies(${_name} symdock)
  gtest_discover_tests(${_name} NO_PRETTY_VALUES DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endforeach()
# The thread test also checks the OMPL module's quiet scope on OMPL's console (ompl::msg).
target_link_libraries(test_plan_threads PRIVATE symdock_ompl)
# The ICD test compares the header's annotations with the compiled C types.
target_link_libraries(test_handoff_flight_icd PRIVATE symdock::flight)

# find_package(symdock) from an installed tree (not under the sanitizer: the consumer is a plain build).
if(NOT SYMDOCK_SANITIZE)
  add_test(NAME package_config COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/package/check.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
  # One regular expression over both lines (a list would pass when either matched).
  set_tests_properties(package_config PROPERTIES TIMEOUT 300 PASS_REGULAR_EXPRESSION
    "b = 0.3000 n = 4 T = 2.0000\nhandoff: [^\n]+ planned, exported [0-9]+ samples \\(csv, crc32 0x[0-9a-f]+\\) and verified: replay captured\ncampaign: 10 of 10 runs, tracker docked [0-9]+ [^\n]+\nmatunaga_four_link: T = [^\n]+ replay captured\nmontecarlo: the tracker docked [0-9]+ of 20 [^\n]+\npython: matunaga_four_link planned")
endif()
add_subdirectory(flight)  # tests/flight: the C flight tracker (docs/flight.md)
add_subdirectory(slurm)   # tests/slurm: a resumed campaign under a one-node Slurm cluster

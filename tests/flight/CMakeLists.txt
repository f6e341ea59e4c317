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

# Software in the loop: both builds' trackers on the true dynamics. float_tracker.cpp is compiled
# against the float header (symdock::flight_float's public definitions); test_flight_sil.cpp names
# no C type.
add_executable(test_flight_sil test_flight_sil.cpp float_tracker.cpp float_tracker.hpp)
target_link_libraries(test_flight_sil PRIVATE ${_libs} symdock::flight_float GTest::gtest GTest::gtest_main)
target_compile_definitions(test_flight_sil PRIVATE ${_problems})
gtest_discover_tests(test_flight_sil NO_PRETTY_VALUES DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 LABELS flight)

# flight_export: plan (or a synthetic trajectory) + SIL flight -> sdf_plan_data.h/.c and
# tracker_log.csv (flight_export.cpp), for the resource measurements at sizes the planner is slow at.
add_executable(flight_export flight_export.cpp)
target_link_libraries(flight_export PRIVATE ${_libs})
# The planner's run-time modules (build/lib/symdock is not beside this folder).
symdock_module_build_rpath(test_flight test_flight_float test_flight_sil flight_export)

# The strict C99 flags with -Werror (host and, when installed, the two flight processors), and cppcheck
# (plain, and its MISRA C:2012 addon against the deviation list).
add_test(NAME flight_strict_flags COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/strict_flags.sh ${CMAKE_C_COMPILER}
                                          ${PROJECT_SOURCE_DIR}/flight)
add_test(NAME flight_cppcheck COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cppcheck.sh ${PROJECT_SOURCE_DIR}/flight
                                      ${PROJECT_SOURCE_DIR}/flight/misra_deviations.txt)
add_test(NAME flight_fast_math_refused COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/fast_math.sh ${CMAKE_C_COMPILER}
                                               ${PROJECT_SOURCE_DIR}/flight)
add_test(NAME flight_abi_mismatch COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/abi_mismatch.sh ${CMAKE_C_COMPILER}
                                          ${PROJECT_SOURCE_DIR}/flight)
set_tests_properties(flight_strict_flags flight_cppcheck flight_fast_math_refused flight_abi_mismatch PROPERTIES LABELS flight TIMEOUT 300
                     SKIP_RETURN_CODE 77)

# Replays of a planned flight's tracker log (flight/target/replay) on the real CLI's output: the
# fixture flight_export_<p> runs `symdock plan p --out W/plan`, `symdock export W/plan --format
# flight-c --out W/export` and `symdock verify W/export --problem p --out W/verify` (whose SIL log
# must equal the plan's, cli_export.sh); the host replay (both builds, never skipped) and the QEMU
# replay (Cortex-M7 double on mps2-an500, Cortex-M4F float on mps2-an386; skipped without
# arm-none-eabi-gcc or qemu-system-arm) re-run W/plan/tracker_log.csv through the folder's code.
foreach(_p matunaga_four_link fold_four_link homogeneous_12_link)
  set(_dir ${CMAKE_CURRENT_BINARY_DIR}/cli/${_p})
  add_test(NAME flight_export_${_p}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_export.sh $<TARGET_FILE:symdock> ${PROJECT_SOURCE_DIR}/problems/${_p}.yaml ${_dir})
  set_tests_properties(flight_export_${_p} PROPERTIES FIXTURES_SETUP flight_export_${_p} LABELS flight TIMEOUT 600)
  add_test(NAME flight_host_replay_${_p}
           COMMAND ${PROJECT_SOURCE_DIR}/flight/target/replay --host ${_dir}/export ${_dir}/plan/tracker_log.csv)
  add_test(NAME flight_qemu_replay_${_p}
           COMMAND ${PROJECT_SOURCE_DIR}/flight/target/replay ${_dir}/export ${_dir}/plan/tracker_log.csv)
  # Processor in the loop: the folder's example firmware in QEMU against the true dynamics (pil.sh).
  foreach(_t cortex-m7 cortex-m4f)
    add_test(NAME flight_pil_${_t}_${_p}
             COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/pil.sh $<TARGET_FILE:symdock> ${_dir}/export
                     ${PROJECT_SOURCE_DIR}/problems/${_p}.yaml ${_t} ${_dir}/pil-${_t})
    set_tests_properties(flight_pil_${_t}_${_p} PROPERTIES FIXTURES_REQUIRED flight_export_${_p} SKIP_RETURN_CODE 77
                         LABELS flight TIMEOUT 900)
  endforeach()
  set_tests_properties(flight_host_replay_${_p} PROPERTIES ENVIRONMENT CC=${CMAKE_C_COMPILER})
  set_tests_properties(flight_host_replay_${_p} flight_qemu_replay_${_p} PROPERTIES
                       FIXTURES_REQUIRED flight_export_${_p} SKIP_RETURN_CODE 77 LABELS flight TIMEOUT 900
                       FAIL_REGULAR_EXPRESSION "replay: FAIL")
endforeach()

# A flight-c folder builds on its own: its Makefile's host builds (double, float; sdf_init accepts
# the plan in both) and, with arm-none-eabi-gcc, both ARM builds, all with the strict flags.
add_test(NAME flight_c_make COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/make_export.sh ${CMAKE_CURRENT_BINARY_DIR}/cli/matunaga_four_link/export)
set_tests_properties(flight_c_make PROPERTIES ENVIRONMENT CC=${CMAKE_C_COMPILER} FIXTURES_REQUIRED flight_export_matunaga_four_link
                     LABELS flight TIMEOUT 600)

# The folder's example firmware on its own: `make qemu-m7`, `make qemu-m4f` (example_qemu.sh).
add_test(NAME flight_example_qemu COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/example_qemu.sh ${CMAKE_CURRENT_BINARY_DIR}/cli/matunaga_four_link/export)
set_tests_properties(flight_example_qemu PROPERTIES FIXTURES_REQUIRED flight_export_matunaga_four_link SKIP_RETURN_CODE 77
                     LABELS flight TIMEOUT 600)

# docs/flight.md §8's tables are what benchmarks/flight_resources.sh measures now (QEMU -icount).
add_test(NAME flight_resources_doc COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/resources_doc.sh ${PROJECT_SOURCE_DIR}
                                           ${PROJECT_BINARY_DIR})
set_tests_properties(flight_resources_doc PROPERTIES SKIP_RETURN_CODE 77 LABELS flight TIMEOUT 600)

# More joints than the flight build's 50: a 201-link chain planned, validated by the wide host build
# (docs/flight.md §5.1), exported, verified, and its folder built with its Makefile's SIZES.
set(_chain201 ${CMAKE_CURRENT_BINARY_DIR}/cli/chain_201)
add_test(NAME flight_export_chain_201
         COMMAND sh -c "mkdir -p '${_chain201}' && python3 '${PROJECT_SOURCE_DIR}/benchmarks/chain_problem.py' 201 '${_chain201}.yaml' && '${CMAKE_CURRENT_SOURCE_DIR}/cli_export.sh' '$<TARGET_FILE:symdock>' '${_chain201}.yaml' '${_chain201}'")
set_tests_properties(flight_export_chain_201 PROPERTIES FIXTURES_SETUP flight_export_chain_201 LABELS flight TIMEOUT 900)
add_test(NAME flight_c_make_chain_201 COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/make_export.sh ${_chain201}/export)
set_tests_properties(flight_c_make_chain_201 PROPERTIES ENVIRONMENT CC=${CMAKE_C_COMPILER}
                     FIXTURES_REQUIRED flight_export_chain_201 LABELS flight TIMEOUT 600)

# libFuzzer targets (SYMDOCK_FUZZ=ON with clang; see the top-level CMakeLists.txt for the flags).
# tests/fuzz/run.sh holds the fuzzer's options; scripts/fuzz configures + builds build-fuzz/ and
# calls it. ctest -L fuzz: replay the regression inputs, then fuzz for 60 s.
symdock_libraries(_libs)
add_executable(fuzz_problem fuzz_problem.cpp)
target_link_libraries(fuzz_problem PRIVATE ${_libs})
target_compile_options(fuzz_problem PRIVATE -fsanitize=fuzzer)
target_link_options(fuzz_problem PRIVATE -fsanitize=fuzzer)
symdock_module_build_rpath(fuzz_problem)  # the planner's run-time modules (build/lib/symdock)

set(_run ${CMAKE_CURRENT_SOURCE_DIR}/run.sh)
add_test(NAME fuzz_problem_regressions COMMAND ${_run} $<TARGET_FILE:fuzz_problem> 0 ${CMAKE_CURRENT_BINARY_DIR}/findings)
add_test(NAME fuzz_problem_60s COMMAND ${_run} $<TARGET_FILE:fuzz_problem> 60 ${CMAKE_CURRENT_BINARY_DIR}/findings)
set_tests_properties(fuzz_problem_regressions PROPERTIES LABELS fuzz TIMEOUT 600)
# 60 s of fuzzing + the replay + one slow last input (-timeout) and the sanitizers' exit.
set_tests_properties(fuzz_problem_60s PROPERTIES LABELS fuzz TIMEOUT 300 DEPENDS fuzz_problem_regressions)

# fuzz_flight: the C flight tracker's sdf_init / sdf_step / sdf_rate under arbitrary inputs
# (fuzz_flight.cpp). run_flight.sh: the regression inputs of regressions_flight/, then SECONDS of
# fuzzing from an empty corpus.
add_executable(fuzz_flight fuzz_flight.cpp)
target_link_libraries(fuzz_flight PRIVATE symdock::flight)
target_compile_options(fuzz_flight PRIVATE -fsanitize=fuzzer)
target_link_options(fuzz_flight PRIVATE -fsanitize=fuzzer)
set(_run_flight ${CMAKE_CURRENT_SOURCE_DIR}/run_flight.sh)
add_test(NAME fuzz_flight_regressions COMMAND ${_run_flight} $<TARGET_FILE:fuzz_flight> 0 ${CMAKE_CURRENT_BINARY_DIR}/findings_flight)
add_test(NAME fuzz_flight_60s COMMAND ${_run_flight} $<TARGET_FILE:fuzz_flight> 60 ${CMAKE_CURRENT_BINARY_DIR}/findings_flight)
set_tests_properties(fuzz_flight_regressions PROPERTIES LABELS fuzz TIMEOUT 300)
set_tests_properties(fuzz_flight_60s PROPERTIES LABELS fuzz TIMEOUT 300 DEPENDS fuzz_flight_regressions)

# One Google Benchmark program per benchmarks/bench_*.cpp. Not run by ctest: speed is measured here only.
symdock_libraries(_libs)
file(GLOB _benches CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(_src ${_benches})
  get_filename_component(_name ${_src} NAME_WE)
  add_executable(${_name} ${_src})
  target_link_libraries(${_name} PRIVATE ${_libs} benchmark::benchmark benchmark::benchmark_main)
  target_compile_definitions(${_name} PRIVATE SYMDOCK_PROBLEMS_DIR="${PROJECT_SOURCE_DIR}/problems")
endforeach()

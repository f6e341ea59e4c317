cmake_minimum_required(VERSION 3.25)
project(symdock VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Deformation docking of free-floating symmetric adaptive space structures")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SYMDOCK_BUILD_TESTS "Build the GoogleTest suite" ON)
option(SYMDOCK_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(SYMDOCK_BUILD_PYTHON "Build the Python module (pybind11, numpy)" ON)
option(SYMDOCK_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
# libFuzzer targets of tests/fuzz (clang only; scripts/fuzz configures build-fuzz/ with it): every
# library is compiled with ASan + UBSan (as SYMDOCK_SANITIZE) and -fsanitize=fuzzer-no-link, the
# fuzz targets are linked with -fsanitize=fuzzer,address,undefined.
option(SYMDOCK_FUZZ "Build the libFuzzer targets in tests/fuzz (clang; implies the sanitizers)" OFF)

add_compile_options(-Wall -Wextra -Wpedantic)
if(SYMDOCK_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "SYMDOCK_FUZZ needs clang (CXX=clang++), got ${CMAKE_CXX_COMPILER_ID}")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
if(SYMDOCK_SANITIZE OR SYMDOCK_FUZZ)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  # Under ASan Eigen switches to its own aligned allocator; memory it hands to an uninstrumented
  # library (OMPL) would then be freed with the wrong function. glibc's malloc is 16-byte aligned.
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
  add_link_options(-fsanitize=address,undefined)
endif()
if(SYMDOCK_SANITIZE)
  # Debian's g++ links with --as-needed unless -fsanitize is given (its specs); the sanitizer build
  # links as the Release build does, so that its binaries need only what they use (no OMPL or
  # Ipopt: tests/test_planner_modules.cpp). The sanitizer runtimes stay needed (the driver links
  # them with --no-as-needed).
  add_link_options(-Wl,--as-needed)
endif()

include(GNUInstallDirs)
include(cmake/SymdockLibrary.cmake)
find_package(Eigen3 3.4 REQUIRED CONFIG)
find_package(yaml-cpp REQUIRED CONFIG)
find_package(nlohmann_json 3.11 REQUIRED CONFIG)
find_package(CLI11 REQUIRED CONFIG)
find_package(fmt REQUIRED CONFIG)
find_package(Boost 1.74 REQUIRED CONFIG)  # header-only Boost.Math quadrature in kinematics
find_package(SUNDIALS 6.4 REQUIRED CONFIG COMPONENTS cvodes arkode nvecserial sunmatrixdense sunlinsoldense)
# symdock export / verify: HDF5 (serial, with the high-level H5LT API) and OpenSSL's libcrypto (SHA-256).
enable_language(C)  # FindHDF5 test-compiles a C program
set(HDF5_PREFER_PARALLEL OFF)
find_package(HDF5 1.10 REQUIRED COMPONENTS C HL)
find_package(OpenSSL 3 REQUIRED COMPONENTS Crypto)

# Libraries, one way only: kinematics <- problems <- dynamics <- planner <- handoff <- campaign;
# flight (C99, no dependency) <- planner.
add_subdirectory(flight)
foreach(_lib kinematics problems dynamics planner handoff campaign)
  if(EXISTS ${PROJECT_SOURCE_DIR}/${_lib}/CMakeLists.txt)
    add_subdirectory(${_lib})
  endif()
endforeach()
add_subdirectory(apps)

if(SYMDOCK_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED CONFIG)
  add_subdirectory(tests)
endif()
# The Python module: not under the sanitizers (an instrumented extension needs the ASan runtime
# preloaded into the interpreter) nor in the fuzz build.
if(SYMDOCK_BUILD_PYTHON AND NOT SYMDOCK_SANITIZE AND NOT SYMDOCK_FUZZ)
  add_subdirectory(python)
endif()
if(SYMDOCK_FUZZ)
  enable_testing()
  add_subdirectory(tests/fuzz)
endif()
if(SYMDOCK_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED CONFIG)
  add_subdirectory(benchmarks)
endif()

# Installed package: find_package(symdock) gives symdock::kinematics, symdock::problems, ...
include(CMakePackageConfigHelpers)
install(EXPORT symdockTargets NAMESPACE symdock:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/symdock)
configure_package_config_file(cmake/symdockConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/symdockConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/symdock)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/symdockConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/symdockConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/symdockConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/symdock)

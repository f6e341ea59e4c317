# The Python module `symdock` (pybind11 + numpy from Debian): a thin front end over the libraries.
# The package is assembled in ${CMAKE_BINARY_DIR}/python/symdock (importable with
# PYTHONPATH=build/python) and installed into SYMDOCK_PYTHON_INSTALL_DIR.
#
# The interpreter is Debian's /usr/bin/python3 by default (its numpy and pytest are Debian
# packages); another one can be chosen with -DPython_EXECUTABLE=...
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python 3.9 COMPONENTS Interpreter Development.Module NumPy)
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.10 CONFIG)
if(NOT Python_FOUND OR NOT Python_NumPy_FOUND OR NOT pybind11_FOUND)
  message(STATUS "symdock: the Python module is not built (needs pybind11-dev, python3-dev, python3-numpy)")
  return()
endif()

set(_pkg ${CMAKE_BINARY_DIR}/python/symdock)
set(SYMDOCK_PYTHON_INSTALL_DIR lib/python3/dist-packages CACHE PATH
    "Where `cmake --install` puts the symdock Python package (relative to the prefix)")
pybind11_add_module(symdock_python MODULE NO_EXTRAS src/module.cpp src/problem.cpp src/reports.cpp src/campaign.cpp src/convert.cpp src/view.cpp)
# The flights' traces as symdock.Trace records (docs/python.md "Traces").
target_sources(symdock_python PRIVATE src/traces.cpp)
set_target_properties(symdock_python PROPERTIES OUTPUT_NAME _core LIBRARY_OUTPUT_DIRECTORY ${_pkg})
symdock_libraries(_libs)
target_link_libraries(symdock_python PRIVATE ${_libs} nlohmann_json::nlohmann_json)
# The run-time modules (OMPL, Ipopt, HDF5: cmake/SymdockModule.cmake) beside the extension, where
# the core looks first (planner/module_loader_detail.hpp): in the package built here, installed, and
# in the wheel (setup.py copies every libsymdock_*.so of the package).
get_property(_modules GLOBAL PROPERTY SYMDOCK_MODULES)
set(_module_copies)
foreach(_m ${_modules})
  get_target_property(_file ${_m} OUTPUT_NAME)
  set(_copy ${_pkg}/lib${_file}.so)
  add_custom_command(OUTPUT ${_copy}
                     COMMAND ${CMAKE_COMMAND} -E copy $<TARGET_FILE:${_m}> ${_copy}
                     DEPENDS ${_m} $<TARGET_FILE:${_m}> VERBATIM)
  list(APPEND _module_copies ${_copy})
  install(FILES $<TARGET_FILE:${_m}> DESTINATION ${SYMDOCK_PYTHON_INSTALL_DIR}/symdock)
endforeach()
add_custom_target(symdock_python_modules DEPENDS ${_module_copies})
add_dependencies(symdock_python symdock_python_modules)

# The pure-Python part of the package (with its type stubs and py.typed marker), copied next to the
# extension at build time.
file(GLOB _py CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/symdock/*.py ${CMAKE_CURRENT_SOURCE_DIR}/symdock/*.pyi)
list(APPEND _py ${CMAKE_CURRENT_SOURCE_DIR}/symdock/py.typed)
foreach(_f ${_py})
  get_filename_component(_name ${_f} NAME)
  configure_file(${_f} ${_pkg}/${_name} COPYONLY)
endforeach()

install(TARGETS symdock_python LIBRARY DESTINATION ${SYMDOCK_PYTHON_INSTALL_DIR}/symdock)
install(FILES ${_py} DESTINATION ${SYMDOCK_PYTHON_INSTALL_DIR}/symdock)

if(SYMDOCK_BUILD_TESTS)
  # The pytest suite, one ctest entry; pytest's exit 5 (no test collected) is a failure here.
  add_test(NAME python_pytest
           COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(python_pytest PROPERTIES TIMEOUT 1200
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;SYMDOCK_BINARY=$<TARGET_FILE:symdock>;SYMDOCK_PROBLEMS_DIR=${PROJECT_SOURCE_DIR}/problems;PYTHONDONTWRITEBYTECODE=1")
  # The package (pyproject.toml, setup.py): a wheel built offline from this source tree, reusing this build
  # directory's symdock_python, installed into a fresh venv and imported from outside the source tree;
  # exit 77 (skipped) without python3-venv or a wheel builder (python3-build or pip).
  add_test(NAME python_wheel
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tests/wheel.sh ${Python_EXECUTABLE} ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}
                   $<TARGET_FILE:symdock> ${PROJECT_SOURCE_DIR}/problems/matunaga_four_link.yaml)
  set_tests_properties(python_wheel PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 900 ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1")
endif()

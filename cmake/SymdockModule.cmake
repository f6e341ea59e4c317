# The run-time modules (docs/architecture.md "The run-time modules"): shared objects that the core
# loads with dlopen on first use (planner/module_loader_detail.hpp), each the only code that links
# its library (OMPL, Ipopt, HDF5). They sit in <libdir>/symdock: as installed, and in the build tree
# at the same place relative to the executables' folders (build/apps, build/tests,
# build/benchmarks: build/lib/symdock); python/ copies them beside the extension.
include_guard(GLOBAL)

# <out_var>: the modules' folder relative to the executables' (../lib/symdock), which the loader
# looks in (SYMDOCK_MODULE_RELDIR).
function(symdock_module_reldir out_var)
  file(RELATIVE_PATH _rel ${CMAKE_INSTALL_FULL_BINDIR} ${CMAKE_INSTALL_FULL_LIBDIR}/symdock)
  set(${out_var} ${_rel} PARENT_SCOPE)
endfunction()

# <out_var>: the build tree's module folder (build/lib/symdock).
function(symdock_module_builddir out_var)
  symdock_module_reldir(_rel)
  cmake_path(ABSOLUTE_PATH _rel BASE_DIRECTORY ${PROJECT_BINARY_DIR}/apps NORMALIZE OUTPUT_VARIABLE _dir)
  set(${out_var} ${_dir} PARENT_SCOPE)
endfunction()

# symdock_module_build_rpath(<targets...>): build-tree programs whose folder is not beside build/lib
# (build/tests/flight, build/tests/fuzz) find the modules through their run path (the loader's last
# place) instead.
function(symdock_module_build_rpath)
  symdock_module_builddir(_dir)
  foreach(_t ${ARGN})
    set_property(TARGET ${_t} APPEND PROPERTY BUILD_RPATH ${_dir})
  endforeach()
endfunction()

# symdock_add_module(TARGET <target> FILE <name> SOURCES <files...>): lib<name>.so, a MODULE
# library with hidden visibility (its one exported function says otherwise) that must resolve every
# symbol from the libraries it links (--no-undefined: none of the core's static libraries), built
# into the build tree's module folder and installed into <libdir>/symdock. The global property
# SYMDOCK_MODULES lists the targets (python/ copies them beside the extension).
function(symdock_add_module)
  cmake_parse_arguments(ARG "" "TARGET;FILE" "SOURCES" ${ARGN})
  symdock_module_builddir(_dir)
  add_library(${ARG_TARGET} MODULE ${ARG_SOURCES})
  set_target_properties(${ARG_TARGET} PROPERTIES PREFIX lib OUTPUT_NAME ${ARG_FILE} LIBRARY_OUTPUT_DIRECTORY ${_dir}
                        C_VISIBILITY_PRESET hidden CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
  target_include_directories(${ARG_TARGET} PRIVATE ${PROJECT_SOURCE_DIR})
  if(NOT SYMDOCK_SANITIZE AND NOT SYMDOCK_FUZZ)
    target_link_options(${ARG_TARGET} PRIVATE LINKER:--no-undefined)
  endif()
  install(TARGETS ${ARG_TARGET} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/symdock)
  set_property(GLOBAL APPEND PROPERTY SYMDOCK_MODULES ${ARG_TARGET})
endfunction()

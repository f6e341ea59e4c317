# symdock_add_library(NAME <name> DEPS <targets...>)
# One library per top-level folder: every .cpp in the folder is a source, the folder is the public
# include root (#include "kinematics/chain.hpp" with the project root on the include path). Its
# headers are installed, except the internal *_detail.hpp ones.
function(symdock_add_library)
  cmake_parse_arguments(ARG "" "NAME" "DEPS" ${ARGN})
  file(GLOB _src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
  file(GLOB _hdr CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.hpp)
  add_library(symdock_${ARG_NAME} ${_src} ${_hdr})
  add_library(symdock::${ARG_NAME} ALIAS symdock_${ARG_NAME})
  set_target_properties(symdock_${ARG_NAME} PROPERTIES EXPORT_NAME ${ARG_NAME} POSITION_INDEPENDENT_CODE ON)
  target_include_directories(symdock_${ARG_NAME} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/symdock>)
  target_compile_features(symdock_${ARG_NAME} PUBLIC cxx_std_20)
  target_link_libraries(symdock_${ARG_NAME} PUBLIC ${ARG_DEPS})
  install(TARGETS symdock_${ARG_NAME} EXPORT symdockTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  # *_detail.hpp headers are internal to the folder's sources and not installed.
  set(_public ${_hdr})
  list(FILTER _public EXCLUDE REGEX "_detail\\.hpp$")
  install(FILES ${_public} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/symdock/${ARG_NAME})
endfunction()

# symdock_libraries(<out_var>): the symdock library targets defined so far, in dependency order
# (the apps, tests, benchmarks and fuzz targets link them all).
function(symdock_libraries out_var)
  set(_libs)
  foreach(_lib kinematics problems dynamics planner handoff campaign)
    if(TARGET symdock::${_lib})
      list(APPEND _libs symdock::${_lib})
    endif()
  endforeach()
  set(${out_var} ${_libs} PARENT_SCOPE)
endfunction()

# handoff: what symdock hands to others. The plan directory, the JSON reports of the commands, the
# sample table, limits, CRC-32 and SHA-256, the export formats' writers and readers, verification,
# and atomic output files. The public interface shows nlohmann::json and fmt; yaml-cpp and libdl are
# used inside. OpenSSL's libcrypto (EVP SHA-256) is not linked: handoff/checksum.cpp dlopens it by
# its soname on the first SHA-256, so only its headers are needed here. HDF5 is not linked: the
# hdf5 format loads the HDF5 module below on first use (handoff/hdf5_module_detail.hpp).
symdock_add_library(NAME handoff DEPS symdock::planner fmt::fmt nlohmann_json::nlohmann_json
                    PRIVATE yaml-cpp ${CMAKE_DL_LIBS})
target_include_directories(symdock_handoff PRIVATE ${OPENSSL_INCLUDE_DIR})

# The HDF5 module libsymdock_hdf5.so (docs/architecture.md "The run-time modules"): the only code
# that links libhdf5 (C and its high-level H5LT API), C with one exported function, loaded by
# handoff/hdf5_module.cpp through the planner's module loader (cmake/SymdockModule.cmake: where it
# is built and installed, and looked for).
symdock_add_module(TARGET symdock_hdf5 FILE symdock_hdf5 SOURCES hdf5_module/symdock_hdf5_module.c)
set_target_properties(symdock_hdf5 PROPERTIES C_STANDARD 11 C_STANDARD_REQUIRED ON)
target_link_libraries(symdock_hdf5 PRIVATE hdf5::hdf5_hl HDF5::HDF5)
# Everything that links handoff finds the module built.
add_dependencies(symdock_handoff symdock_hdf5)
# The one version number: project(VERSION) (kSymdockVersion, handoff/plan_data.hpp).
target_compile_definitions(symdock_handoff PUBLIC SYMDOCK_VERSION="${PROJECT_VERSION}")

# The flight-c export carries the tracker's sources byte for byte: flight/'s files embedded at build
# time (cmake/embed_files.cmake), so that an installed symdock writes them too.
set(_flight_files symdock_flight.h sdf_host_names.h sdf_internal.h sdf_tracker.c sdf_kinematics.c
                  sdf_trajectory.c sdf_crc.c
                  example/main.c example/board.h example/board_mps2.c example/startup_mps2.c example/mps2.ld
                  example/plant.h example/plant_model.c example/plant_link.c)
list(TRANSFORM _flight_files PREPEND ${PROJECT_SOURCE_DIR}/flight/)
set(_embedded ${CMAKE_CURRENT_BINARY_DIR}/flight_sources_embedded.cpp)
add_custom_command(OUTPUT ${_embedded}
                   COMMAND ${CMAKE_COMMAND} "-DOUTPUT=${_embedded}" "-DBASE=${PROJECT_SOURCE_DIR}/flight" "-DFILES=${_flight_files}"
                           -P ${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake
                   DEPENDS ${_flight_files} ${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake
                   COMMENT "Embedding the flight tracker's sources" VERBATIM)
target_sources(symdock_handoff PRIVATE ${_embedded})

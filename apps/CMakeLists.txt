# The commands (every apps/*.cpp but the two mains) as one object library, linked into `symdock`
# (main.cpp) and, when MPI is found, into `symdock-mpi` (mpi_main.cpp: bench and montecarlo split
# over MPI ranks). Link and compile requirements of the commands go on symdock_cli.
file(GLOB _src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM _src ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp ${CMAKE_CURRENT_SOURCE_DIR}/mpi_main.cpp)
symdock_libraries(_libs)
add_library(symdock_cli OBJECT ${_src})
target_link_libraries(symdock_cli PUBLIC ${_libs} CLI11::CLI11 nlohmann_json::nlohmann_json fmt::fmt)
add_executable(symdock main.cpp)
target_link_libraries(symdock PRIVATE symdock_cli)
install(TARGETS symdock RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# symdock-mpi (optional: OpenMPI's libopenmpi-dev). Debian's sequential MUMPS (libdmumps_seq,
# libmumps_common_seq) exports stub MPI_Init, MPI_Comm_rank, MPI_Finalize and MPI_Wtime; it is not
# linked here but loaded with the Ipopt module (RTLD_LOCAL, at the first optimisation, after
# MPI_Init), so the program's MPI calls bind to OpenMPI's libmpi at start-up whatever the link
# order (LD_DEBUG=bindings: MPI_Init_thread, MPI_Comm_rank, MPI_Finalize -> libmpi.so.40). MUMPS
# itself calls the Fortran stubs (mpi_comm_rank_, ...), which the C library libmpi does not define.
set(MPI_CXX_SKIP_MPICXX TRUE)  # the C API only (no deprecated C++ bindings)
find_package(MPI COMPONENTS CXX)
if(MPI_CXX_FOUND)
  add_executable(symdock-mpi mpi_main.cpp)
  target_link_libraries(symdock-mpi PRIVATE MPI::MPI_CXX symdock_cli)
  install(TARGETS symdock-mpi RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()

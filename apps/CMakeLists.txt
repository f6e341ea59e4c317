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

# symdock-mpi (optional: OpenMPI's libopenmpi-dev). MPI comes FIRST on the link line: Debian's
# sequential MUMPS (libdmumps_seq, linked through Ipopt's pkg-config) exports stub MPI_Init and
# MPI_Comm_rank, and whichever library comes first in the executable's DT_NEEDED order wins.
set(MPI_CXX_SKIP_MPICXX TRUE)  # the C API only (no deprecated C++ bindings)
find_package(MPI COMPONENTS CXX)
if(MPI_CXX_FOUND)
  add_executable(symdock-mpi mpi_main.cpp)
  target_link_libraries(symdock-mpi PRIVATE MPI::MPI_CXX symdock_cli)
  install(TARGETS symdock-mpi RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()

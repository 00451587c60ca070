# backend/dist: the MPI communicator (OpenMPI from Debian) and the byte
# formats that travel over it. The only code of s2c that includes mpi.h.
# Without mpirun (or srun) nothing here calls MPI: one process, rank 0 of 1.
add_library(s2c_dist STATIC dist.cpp pack.cpp shards.cpp)
target_link_libraries(s2c_dist PUBLIC s2c_base PRIVATE MPI::MPI_C)

# MPI (backend/dist and `mpirun -np K s2c experiment`). The MPI runs are the
# CI's: mpirun --allow-run-as-root --oversubscribe -np 2 (two ranks on any
# machine, as root in a container too).
set(S2C_MPIRUN ${MPIEXEC_EXECUTABLE} --allow-run-as-root --oversubscribe)

# Folder packs, message fields, one process without a launcher; the same
# binary's DistRanks suite under two ranks.
# (The DistRanks suite is not registered as a single process: it would only skip.)
add_executable(test_dist test_dist.cpp)
target_link_libraries(test_dist PRIVATE s2c_dist s2c_base GTest::gtest GTest::gtest_main)
gtest_discover_tests(test_dist TEST_FILTER "-DistRanks.*" PROPERTIES LABELS unit TIMEOUT 60 DISCOVERY_TIMEOUT 60)
add_test(NAME mpi_dist_np2
         COMMAND ${S2C_MPIRUN} ${MPIEXEC_NUMPROC_FLAG} 2 $<TARGET_FILE:test_dist> --gtest_filter=DistRanks.*)
set_tests_properties(mpi_dist_np2 PROPERTIES LABELS mpi TIMEOUT 120)

# `s2c experiment` on two ranks: the same games and Elo, trained best responses
# and stage-1 filters (two, with the hull_margin ablation) as one process; a
# failing or killed rank stops the run, and the rerun resumes.
s2c_add_test(test_mpi_experiment SOURCES test_mpi_experiment.cpp LIBS s2c_base LABELS "e2e;mpi" TIMEOUT 300)
string(REPLACE ";" " " S2C_MPIRUN_LINE "${S2C_MPIRUN} ${MPIEXEC_NUMPROC_FLAG} 2")
target_compile_definitions(test_mpi_experiment PRIVATE S2C_EXE="$<TARGET_FILE:s2c>"
                           S2C_MPIRUN_NP2="${S2C_MPIRUN_LINE}"
                           S2C_TINY_CONFIG="${CMAKE_CURRENT_SOURCE_DIR}/tiny-experiment.yaml")
add_dependencies(test_mpi_experiment s2c)

# `mpirun -np 2 s2c train` (data-parallel stage 2, train.ppo.shards): the same
# policies and log as one process with the same shards; resume with another K;
# bad shard settings exit 2 with one line.
s2c_add_test(test_mpi_train SOURCES test_mpi_train.cpp LIBS s2c_base LABELS "e2e;mpi" TIMEOUT 300)
string(REPLACE ";" " " S2C_MPIRUN_NP1_LINE "${S2C_MPIRUN} ${MPIEXEC_NUMPROC_FLAG} 1")
target_compile_definitions(test_mpi_train PRIVATE S2C_EXE="$<TARGET_FILE:s2c>"
                           S2C_MPIRUN_NP2="${S2C_MPIRUN_LINE}" S2C_MPIRUN_NP1="${S2C_MPIRUN_NP1_LINE}"
                           S2C_TINY_TRAIN="${CMAKE_CURRENT_SOURCE_DIR}/tiny-train.yaml")
add_dependencies(test_mpi_train s2c)

# Communication costs (not a test; docs/BENCHMARKS.md, "MPI"):
#   mpirun -np 2 build/tests/mpi/bench_dist
add_executable(bench_dist bench_dist.cpp)
target_link_libraries(bench_dist PRIVATE s2c_dist s2c_base)

# `mpirun -np 2 s2c synthesize` (data-parallel stage 1, synthesis.shards): the
# same filter and synth.csv as one process with the same shards; shards = 1 the
# synthesizer of before; resume with another K; bad shard settings exit 2.
s2c_add_test(test_mpi_synth SOURCES test_mpi_synth.cpp LIBS s2c_base LABELS "e2e;mpi" TIMEOUT 300)
target_compile_definitions(test_mpi_synth PRIVATE S2C_EXE="$<TARGET_FILE:s2c>"
                           S2C_MPIRUN_NP2="${S2C_MPIRUN_LINE}" S2C_MPIRUN_NP1="${S2C_MPIRUN_NP1_LINE}"
                           S2C_TINY_SYNTH="${CMAKE_CURRENT_SOURCE_DIR}/tiny-synth.yaml")
add_dependencies(test_mpi_synth s2c)

# shapesim under `mpirun -np 2`: the matrix byte-identical to one process, the
# same top-k from a sharded index, a broken file on one rank failing the whole
# job (exit 2, file named, never a hang), and sharded indexes without MPI.
# The mpirun tests skip themselves when mpirun is absent or shapesim was built
# without MPI.
find_program(SHAPESIM_MPIEXEC NAMES mpirun mpiexec DOC "MPI launcher for the Mpi tests")
get_property(shapesim_have_mpi GLOBAL PROPERTY SHAPESIM_HAVE_MPI)
set(test_mpiexec "")
if (shapesim_have_mpi AND SHAPESIM_MPIEXEC)
  set(test_mpiexec "${SHAPESIM_MPIEXEC}")
endif ()
shapesim_add_gtest(TestMpiCollections
  SOURCES TestMpiCollections.cxx
  LIBRARIES ShapeSim::Collections
  LABELS Mpi)
target_compile_definitions(TestMpiCollections PRIVATE "SHAPESIM_MPIEXEC=\"${test_mpiexec}\"")

# Belos/Ifpack2 pressure solver (Trilinos 13.2 as packaged by Debian: MPI + Kokkos Serial).
# Trilinos is linked by hand: the Debian CMake package configs (find_package(Trilinos/Belos/Ifpack2/TpetraCore)) need
# many more -dev packages than the libraries do (libtrilinos-*-dev of Debian 12 ship configs that find_package cannot satisfy with the libraries alone).
if(NOT TALUS_WITH_TRILINOS)
  return()
endif()

find_path(BELOS_TRILINOS_INCLUDE_DIR Tpetra_Core.hpp PATH_SUFFIXES trilinos)
if(NOT BELOS_TRILINOS_INCLUDE_DIR)
  message(FATAL_ERROR "belos plug-in: Trilinos headers (Tpetra_Core.hpp) not found. Install the Trilinos "
    "tpetra/belos/ifpack2/muelu -dev packages (scripts/install-deps.sh) and libopenmpi-dev, or configure with -DTALUS_WITH_TRILINOS=OFF.")
endif()
talus_trilinos_libraries(belos_trilinos WHAT "belos plug-in" LIBRARIES
  # MueLu (algebraic multigrid preconditioner) needs, besides libtrilinos-muelu-dev, the headers of Xpetra, Thyra,
  # RTOp, Epetra and EpetraExt (Debian's MueLu_config.hpp defines HAVE_MUELU_EPETRAEXT; Xpetra_BlockedCrsMatrix.hpp
  # includes Thyra), see scripts/install-deps.sh.
  trilinos_muelu-adapters trilinos_muelu-interface trilinos_muelu trilinos_xpetra-sup trilinos_xpetra trilinos_ifpack2
  trilinos_belostpetra trilinos_belos trilinos_tpetra trilinos_kokkoskernels trilinos_teuchoscomm
  trilinos_teuchosparameterlist trilinos_teuchoscore trilinos_teuchosnumerics trilinos_kokkoscore)
target_include_directories(belos_trilinos SYSTEM INTERFACE "${BELOS_TRILINOS_INCLUDE_DIR}")

# Sanitizer build: Open MPI and Kokkos keep process-lifetime allocations, some in MCA components that are unloaded
# before LeakSanitizer reports (so no suppression can name them). The belos tests keep AddressSanitizer and UBSan but
# not leak detection; every other test keeps all three.
if(TALUS_SANITIZE)
  set(TALUS_TEST_ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0")
endif()
talus_add_plugin(belos SOURCES belos_solver.cpp muelu_preconditioner.cpp plugin.cpp LIBRARIES belos_trilinos TESTS test_belos_solver.cpp)

# Debian's MueLu headers are not valid C++20 (muelu_preconditioner.hpp): that one TU is compiled as C++17 (the last
# -std option wins).
set_source_files_properties(muelu_preconditioner.cpp PROPERTIES COMPILE_OPTIONS "-std=c++17")

# The test also checks agreement with the eigen solver on the same systems: compile its source in (linking the eigen
# plug-in's objects would bring a second talus_plugin_info).
if(TARGET test_belos)
  target_sources(test_belos PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/../pressure_eigen/eigen_solver.cpp")
  target_include_directories(test_belos PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/../pressure_eigen")
  # the RILUK-vs-MueLu scaling table: a benchmark executable, not a test (bin/bench_belos_scaling)
  add_executable(bench_belos_scaling test_belos_solver.cpp "${CMAKE_CURRENT_SOURCE_DIR}/../pressure_eigen/eigen_solver.cpp")
  target_include_directories(bench_belos_scaling PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/../pressure_eigen")
  target_link_libraries(bench_belos_scaling PRIVATE belos_objects GTest::gtest_main)
  target_compile_definitions(bench_belos_scaling PRIVATE TALUS_BELOS_BENCH)
  set_target_properties(bench_belos_scaling PROPERTIES EXCLUDE_FROM_ALL ON)
  # The same tests over two MPI processes (rows in contiguous blocks per rank, the preconditioners distributed), as a
  # cluster runs them; --oversubscribe: this may be more processes than cores. The N-independence of MueLu holds on
  # one process only (the coarsest level is smoothed, not solved, over several), so it is left out here rather than
  # skipped.
  if(MPIEXEC_EXECUTABLE)
    add_test(NAME BelosSolver.AllOverTwoMpiProcesses
             COMMAND "${MPIEXEC_EXECUTABLE}" ${MPIEXEC_NUMPROC_FLAG} 2 --oversubscribe $<TARGET_FILE:test_belos>
                     --gtest_filter=-BelosSolver.MueLuIterationsHardlyGrowWithTheNumberOfUnknowns)
    set_tests_properties(BelosSolver.AllOverTwoMpiProcesses PROPERTIES LABELS "integration;mpi"
      ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMP_NUM_THREADS=1;${TALUS_TEST_ENVIRONMENT}")
  else()
    message(FATAL_ERROR "belos plug-in: mpiexec not found (Debian package openmpi-bin, scripts/install-deps.sh); the "
      "two-process tests need it")
  endif()
endif()

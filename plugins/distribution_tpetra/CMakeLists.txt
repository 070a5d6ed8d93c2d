# The tpetra distribution module: MPI processes through Teuchos, Tpetra::Distributor and Zoltan2, with the Tpetra run
# environment (MPI + Kokkos), created only for scenes that select it. Trilinos is linked by hand, as by the belos
# plug-in (plugins/pressure_belos/CMakeLists.txt says why).
if(NOT TALUS_WITH_TRILINOS)
  return()
endif()

find_path(DISTRIBUTION_TRILINOS_INCLUDE_DIR Zoltan2_PartitioningProblem.hpp PATH_SUFFIXES trilinos)
find_path(DISTRIBUTION_SCOTCH_INCLUDE_DIR ptscotch.h PATH_SUFFIXES scotch)
if(NOT DISTRIBUTION_TRILINOS_INCLUDE_DIR OR NOT DISTRIBUTION_SCOTCH_INCLUDE_DIR)
  message(FATAL_ERROR "distribution_tpetra plug-in: Zoltan2 headers (Zoltan2_PartitioningProblem.hpp) or ptscotch.h not "
    "found. Install libtrilinos-zoltan2-dev, libtrilinos-zoltan-dev and libptscotch-dev (scripts/install-deps.sh), "
    "or configure with -DTALUS_WITH_TRILINOS=OFF.")
endif()
talus_trilinos_libraries(distribution_trilinos WHAT "distribution_tpetra plug-in" LIBRARIES
  trilinos_zoltan2 trilinos_zoltan trilinos_tpetra trilinos_kokkoskernels trilinos_teuchoscomm
  trilinos_teuchosparameterlist trilinos_teuchoscore trilinos_teuchosnumerics trilinos_kokkoscore)
target_include_directories(distribution_trilinos SYSTEM INTERFACE "${DISTRIBUTION_TRILINOS_INCLUDE_DIR}"
  "${DISTRIBUTION_SCOTCH_INCLUDE_DIR}")

talus_add_plugin(distribution_tpetra SOURCES plugin.cpp tpetra_distribution.cpp zoltan2_partition.cpp
  LIBRARIES distribution_trilinos)
# Debian's Zoltan2 and Teuchos validator headers are not valid C++20: that one TU is C++17 (the last -std wins).
set_source_files_properties(zoltan2_partition.cpp PROPERTIES COMPILE_OPTIONS "-std=c++17")

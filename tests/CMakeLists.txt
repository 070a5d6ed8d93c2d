# Framework tests. Every tests/<label>/test_*.cpp is its own GoogleTest executable, labelled by its folder
# (unit, integration, validation); adding a test edits nothing shared.
add_subdirectory(plugins)
foreach(label unit integration validation)
  file(GLOB sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/${label}/test_*.cpp")
  foreach(src ${sources})
    get_filename_component(stem "${src}" NAME_WE)
    add_executable(${stem} "${src}")
    target_link_libraries(${stem} PRIVATE talus_core GTest::gtest_main nlohmann_json::nlohmann_json)
    target_compile_options(${stem} PRIVATE ${TALUS_WARNINGS})
    target_compile_definitions(${stem} PRIVATE
      TALUS_TEST_PLUGIN_DIR="${CMAKE_CURRENT_BINARY_DIR}/plugins"
      TALUS_PLUGIN_DIR="${TALUS_PLUGIN_OUTPUT_DIR}"
      TALUS_EXECUTABLE="$<TARGET_FILE:talus>"
      TALUS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    add_dependencies(${stem} talus test_plugins)
    gtest_discover_tests(${stem} PROPERTIES LABELS ${label} ENVIRONMENT "${TALUS_TEST_ENVIRONMENT}"
      DISCOVERY_TIMEOUT 60)
  endforeach()
endforeach()

# Regression harness (tests/regression): bit-for-bit digests of every example scene and option set.
add_executable(test_regression "${CMAKE_CURRENT_SOURCE_DIR}/regression/test_regression.cpp")
target_link_libraries(test_regression PRIVATE GTest::gtest_main nlohmann_json::nlohmann_json)
target_compile_options(test_regression PRIVATE ${TALUS_WARNINGS})
target_compile_definitions(test_regression PRIVATE TALUS_EXECUTABLE="$<TARGET_FILE:talus>"
  TALUS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(test_regression talus)
gtest_discover_tests(test_regression PROPERTIES LABELS regression ENVIRONMENT "${TALUS_TEST_ENVIRONMENT}"
  DISCOVERY_TIMEOUT 60)

# Distributed runs (tests/mpi, labels integration and mpi): each test starts `mpiexec -n N talus run ...` itself and compares with one process.
# --oversubscribe there: up to 4 processes on a 2-core machine.
if(TALUS_WITH_TRILINOS)
  if(NOT MPIEXEC_EXECUTABLE)
    find_package(MPI COMPONENTS CXX)
  endif()
  if(NOT MPIEXEC_EXECUTABLE)
    message(FATAL_ERROR "tests/mpi: mpiexec not found (Debian package openmpi-bin, scripts/install-deps.sh)")
  endif()
  file(GLOB sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/mpi/test_*.cpp")
  foreach(src ${sources})
    get_filename_component(stem "${src}" NAME_WE)
    add_executable(${stem} "${src}")
    target_link_libraries(${stem} PRIVATE GTest::gtest_main nlohmann_json::nlohmann_json)
    target_compile_options(${stem} PRIVATE ${TALUS_WARNINGS})
    target_compile_definitions(${stem} PRIVATE TALUS_EXECUTABLE="$<TARGET_FILE:talus>"
      TALUS_SOURCE_DIR="${PROJECT_SOURCE_DIR}" TALUS_MPIEXEC="${MPIEXEC_EXECUTABLE}")
    target_include_directories(${stem} PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/integration")
    add_dependencies(${stem} talus)
    # tests found in the source at configure time (gtest_add_tests), so that they can take a list of labels; the tests
    # set OMPI_ALLOW_RUN_AS_ROOT themselves
    gtest_add_tests(TARGET ${stem} SOURCES "${src}" TEST_LIST mpi_tests)
    set_tests_properties(${mpi_tests} PROPERTIES LABELS "integration;mpi" ENVIRONMENT "${TALUS_TEST_ENVIRONMENT}")
  endforeach()
endif()

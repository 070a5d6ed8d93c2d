configure_file(include/talus/version.hpp.in "${CMAKE_CURRENT_BINARY_DIR}/include/talus/version.hpp" @ONLY)

# The core library: particle storage, neighbour search, SPH operators, module interfaces, plug-in loading and
# registry, scene input and validation, time-loop driver, output. Its public headers are the plug-in SDK.
add_library(talus_core SHARED
  src/params.cpp src/registry.cpp src/plugin.cpp src/loader.cpp src/particles.cpp src/neighbours.cpp
  src/sph.cpp src/output.cpp src/input.cpp src/simulation.cpp src/blocks.cpp src/implicit_stress.cpp
  src/complementarity.cpp src/isph/geometry.cpp src/isph/stress.cpp src/isph/time_step.cpp src/isph/viscous_step.cpp
  src/isph/predictor.cpp src/isph/projection.cpp src/isph/corrector.cpp src/isph/density_correction.cpp
  src/run_folder.cpp src/interrupt.cpp src/budget.cpp src/estimates.cpp src/distribution.cpp
  src/distributed_run.cpp)
add_library(talus::core ALIAS talus_core)
set_target_properties(talus_core PROPERTIES OUTPUT_NAME talus_core EXPORT_NAME core
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
target_include_directories(talus_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(talus_core PUBLIC cxx_std_20)
target_link_libraries(talus_core PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX
  PRIVATE yaml-cpp nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS})
target_compile_options(talus_core PRIVATE ${TALUS_WARNINGS})
target_compile_definitions(talus_core PRIVATE
  TALUS_PLUGIN_RELDIR="${TALUS_PLUGIN_INSTALL_DIR}")

add_executable(talus app/main.cpp app/compare.cpp app/compare_report.cpp app/run_report.cpp)
target_link_libraries(talus PRIVATE talus_core Boost::program_options nlohmann_json::nlohmann_json)
target_compile_options(talus PRIVATE ${TALUS_WARNINGS})
set_target_properties(talus PROPERTIES INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")

install(TARGETS talus_core EXPORT talusTargets LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS talus RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/talus DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.hpp")
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/include/talus/version.hpp" DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/talus)

# GCC 12 reports a false -Wrestrict inside std::string operator+ at -O2/-O3 (GCC bug 105329); silence it for the one
# file where it fires rather than for the project.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  set_source_files_properties(src/output.cpp PROPERTIES COMPILE_OPTIONS "-Wno-restrict")
endif()

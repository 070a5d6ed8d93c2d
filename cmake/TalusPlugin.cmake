# talus_add_plugin(<name> SOURCES <src>... [LIBRARIES <lib>...] [TESTS <test-src>...] [LABELS <label>...])
#
# Builds <name>.so, a MODULE library with hidden visibility that exports only `talus_plugin_info`, into the plug-in
# directory (in-tree: build/lib/talus/plugins; out-of-tree: the target's own output dir, found through
# TALUS_PLUGIN_PATH or a path in the scene's `plugins:` list). TESTS are GoogleTest sources linked with the plug-in's
# objects, registered with CTest (label `unit` unless LABELS says otherwise).
include_guard(GLOBAL)

function(talus_add_plugin name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBRARIES;TESTS;LABELS" ${ARGN})
  if(NOT ARG_SOURCES)
    message(FATAL_ERROR "talus_add_plugin(${name}): SOURCES is required")
  endif()
  if(TARGET talus_core)
    set(core talus_core)
  else()
    set(core talus::core)
  endif()
  add_library(${name}_objects OBJECT ${ARG_SOURCES})
  set_target_properties(${name}_objects PROPERTIES POSITION_INDEPENDENT_CODE ON
    CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
  target_link_libraries(${name}_objects PUBLIC ${core} ${ARG_LIBRARIES})
  if(DEFINED TALUS_WARNINGS)
    target_compile_options(${name}_objects PRIVATE ${TALUS_WARNINGS})
  endif()
  add_library(${name} MODULE $<TARGET_OBJECTS:${name}_objects>)
  target_link_libraries(${name} PRIVATE ${name}_objects)
  set_target_properties(${name} PROPERTIES PREFIX "" OUTPUT_NAME "${name}"
    CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
  if(TALUS_IN_TREE)
    set_target_properties(${name} PROPERTIES LIBRARY_OUTPUT_DIRECTORY "${TALUS_PLUGIN_OUTPUT_DIR}")
    install(TARGETS ${name} LIBRARY DESTINATION "${TALUS_PLUGIN_INSTALL_DIR}")
  endif()
  if(ARG_TESTS AND TARGET GTest::gtest_main)
    if(NOT ARG_LABELS)
      set(ARG_LABELS unit)
    endif()
    add_executable(test_${name} ${ARG_TESTS})
    target_link_libraries(test_${name} PRIVATE ${name}_objects GTest::gtest_main)
    if(DEFINED TALUS_WARNINGS)
      target_compile_options(test_${name} PRIVATE ${TALUS_WARNINGS})
    endif()
    gtest_discover_tests(test_${name} PROPERTIES LABELS "${ARG_LABELS}" ENVIRONMENT "${TALUS_TEST_ENVIRONMENT}"
      DISCOVERY_TIMEOUT 60)
  endif()
endfunction()

# An INTERFACE target `target` that links the Trilinos libraries `LIBRARIES` (found by name, e.g. trilinos_tpetra)
# and MPI: Trilinos as packaged by Debian is linked by hand (plugins/pressure_belos/CMakeLists.txt says why). `WHAT`
# names the user in the message for a missing library.
function(talus_trilinos_libraries target)
  cmake_parse_arguments(ARG "" "WHAT" "LIBRARIES" ${ARGN})
  find_package(MPI REQUIRED COMPONENTS CXX)
  add_library(${target} INTERFACE)
  foreach(lib ${ARG_LIBRARIES})
    find_library(TALUS_TRILINOS_LIB_${lib} ${lib})
    if(NOT TALUS_TRILINOS_LIB_${lib})
      message(FATAL_ERROR "${ARG_WHAT}: library ${lib} not found (or configure with -DTALUS_WITH_TRILINOS=OFF)")
    endif()
    target_link_libraries(${target} INTERFACE "${TALUS_TRILINOS_LIB_${lib}}")
  endforeach()
  target_link_libraries(${target} INTERFACE MPI::MPI_CXX)
endfunction()

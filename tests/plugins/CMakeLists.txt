# Test-only plug-ins for the loader tests: a good one, a duplicate of it, one with a wrong fingerprint, and a shared
# object that is not a Talus plug-in. Built into this folder (not the plug-in directory), so `talus list` never sees them.
function(test_plugin name src)
  add_library(${name} MODULE ${src})
  target_link_libraries(${name} PRIVATE talus_core)
  target_compile_options(${name} PRIVATE ${TALUS_WARNINGS})
  set_target_properties(${name} PROPERTIES PREFIX "" LIBRARY_OUTPUT_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}"
    CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
  target_compile_definitions(${name} PRIVATE ${ARGN})
endfunction()
test_plugin(test_good good_plugin.cpp)
test_plugin(test_duplicate good_plugin.cpp)
test_plugin(test_bad_fingerprint bad_fingerprint_plugin.cpp)
test_plugin(test_not_a_plugin not_a_plugin.cpp)
test_plugin(test_escape escape_scene.cpp)
add_custom_target(test_plugins DEPENDS test_good test_duplicate test_bad_fingerprint test_not_a_plugin test_escape)

talus_add_plugin(elastoplastic SOURCES plugin.cpp TESTS test_elastoplastic.cpp)
if(TARGET test_elastoplastic)
  target_link_libraries(test_elastoplastic PRIVATE talus_rheology_conformance)
endif()

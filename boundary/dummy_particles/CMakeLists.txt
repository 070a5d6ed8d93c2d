talus_add_plugin(dummy_particles SOURCES dummy_particles.cpp plugin.cpp TESTS test_dummy_particles.cpp)

# The serial distribution module (one process): no Trilinos, no MPI, so a serial run initialises neither.
talus_add_plugin(distribution SOURCES plugin.cpp)

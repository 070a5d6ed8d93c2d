/// Registration of the serial distribution module (one process; talus/distribution.hpp). The tpetra module is
/// plugins/distribution_tpetra, which brings MPI: a serial run initialises none.
#include "talus/distribution.hpp"
#include "talus/plugin.hpp"

TALUS_PLUGIN("distribution", "1.0.0") {
  registry.add<talus::Distribution, talus::SerialDistribution>("serial", "one process: every particle is this process's");
}

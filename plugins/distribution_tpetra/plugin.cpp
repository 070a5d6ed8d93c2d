/// Registration of the tpetra distribution module and of the Tpetra run environment it needs.
#include "talus/plugin.hpp"
#include "tpetra_distribution.hpp"

TALUS_PLUGIN("distribution_tpetra", "1.0.0") {
  registry.add<talus::Distribution, talus::distribution::TpetraDistribution>(
      "tpetra", "MPI processes through Trilinos (Teuchos::Comm, Tpetra::Distributor, Zoltan2 partitioner)");
  registry.add_environment("tpetra_distribution", &talus::distribution::tpetra_environment);
}

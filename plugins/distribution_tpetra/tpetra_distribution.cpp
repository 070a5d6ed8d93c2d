#include "tpetra_distribution.hpp"

#include <chrono>
#include <numeric>
#include <stdexcept>

#pragma GCC visibility push(default)
#include <mpi.h>
#include <Teuchos_CommHelpers.hpp>
#include <Teuchos_DefaultMpiComm.hpp>
#include <Tpetra_Core.hpp>
#include <Tpetra_Distributor.hpp>
#pragma GCC visibility pop

namespace talus::distribution {

using Teuchos::RCP;

std::shared_ptr<void> tpetra_environment(int& argc, char**& argv) {
  if (Tpetra::isInitialized()) return {};
  return std::make_shared<Tpetra::ScopeGuard>(&argc, &argv);
}

struct TpetraDistribution::Impl {
  RCP<const Teuchos::Comm<int>> comm;
  std::string algorithm;
  double tolerance = 1.05, threshold = 1.1;
  std::unique_ptr<Tpetra::Distributor> ghosts;  // the repeated (ghost) exchange
  std::size_t ghost_rows = 0;
  double partition_seconds = 0.0, bytes_sent = 0.0;
  std::size_t partitions = 0;
};

void TpetraDistribution::declare(ParamDecl& decl) {
  decl.choice("partitioner", "multijagged", {"multijagged", "rcb"},
              "Zoltan2 geometric partitioner of the particle positions (weights: neighbour counts): multijagged "
              "(several cuts per dimension at once) or rcb (recursive coordinate bisection)");
  decl.real("imbalance_tolerance", 1.05, "-", Range::closed(1.0, 2.0),
            "the partitioner's target: largest load / mean load of a partition");
  decl.real("repartition_threshold", 1.1, "-", Range::closed(1.0, 10.0),
            "repartition when the largest load exceeds this many times the mean (checked at every neighbour-list "
            "rebuild; loads: 1 + neighbour count)");
}

TpetraDistribution::TpetraDistribution(const Params& params) : impl_(std::make_unique<Impl>()) {
  if (!Tpetra::isInitialized())
    throw std::logic_error("tpetra distribution: Tpetra is not initialised; create the 'tpetra' run environment first");
  impl_->comm = Tpetra::getDefaultComm();
  impl_->algorithm = params.string("partitioner") == "rcb" ? "rcb" : "multijagged";
  impl_->tolerance = params.real("imbalance_tolerance");
  impl_->threshold = params.real("repartition_threshold");
}

TpetraDistribution::~TpetraDistribution() = default;

int TpetraDistribution::rank() const { return impl_->comm->getRank(); }
int TpetraDistribution::size() const { return impl_->comm->getSize(); }

namespace {
void reduce(const Teuchos::Comm<int>& comm, Teuchos::EReductionType op, std::span<double> v) {
  if (v.empty()) return;
  std::vector<double> in(v.begin(), v.end());
  Teuchos::reduceAll(comm, op, static_cast<int>(v.size()), in.data(), v.data());
}
}  // namespace

void TpetraDistribution::sum(std::span<double> v) const { reduce(*impl_->comm, Teuchos::REDUCE_SUM, v); }
void TpetraDistribution::max(std::span<double> v) const { reduce(*impl_->comm, Teuchos::REDUCE_MAX, v); }
void TpetraDistribution::min(std::span<double> v) const { reduce(*impl_->comm, Teuchos::REDUCE_MIN, v); }

std::vector<double> TpetraDistribution::all_gather(std::span<const double> rows, std::size_t width,
                                                   std::vector<std::size_t>& counts) const {
  const auto& comm = *impl_->comm;
  const int np = comm.getSize();
  const int mine = static_cast<int>(rows.size());
  std::vector<int> sizes(static_cast<std::size_t>(np));
  Teuchos::gatherAll(comm, 1, &mine, np, sizes.data());
  std::vector<int> offsets(static_cast<std::size_t>(np), 0);
  for (int r = 1; r < np; ++r) offsets[r] = offsets[r - 1] + sizes[r - 1];
  const std::size_t total = static_cast<std::size_t>(offsets.back() + sizes.back());
  std::vector<double> all(total);
  // Teuchos has no variable-size gather (gatherv: "the general case is not implemented"): MPI's, on its communicator
  const auto mpi = Teuchos::rcp_dynamic_cast<const Teuchos::MpiComm<int>>(impl_->comm, true);
  MPI_Allgatherv(rows.data(), mine, MPI_DOUBLE, all.data(), sizes.data(), offsets.data(), MPI_DOUBLE,
                 (*mpi->getRawMpiComm())());
  counts.resize(static_cast<std::size_t>(np));
  for (int r = 0; r < np; ++r) counts[r] = width ? static_cast<std::size_t>(sizes[r]) / width : 0;
  return all;
}

std::vector<int> TpetraDistribution::partition(std::span<const Vec> points, std::span<const Real> weights) {
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<double> x(points.size()), y(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) x[i] = points[i][0], y[i] = points[i][1];
  std::vector<int> parts = zoltan2_partition(&impl_->comm, impl_->algorithm, impl_->tolerance, x.data(), y.data(),
                                             weights.data(), points.size());
  impl_->partition_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ++impl_->partitions;
  return parts;
}

std::vector<double> TpetraDistribution::send(std::span<const double> rows, std::size_t width,
                                             std::span<const int> dest) {
  Tpetra::Distributor d(impl_->comm);
  const std::size_t incoming = d.createFromSends(Teuchos::ArrayView<const int>(dest.data(), dest.size()));
  std::vector<double> received(incoming * width);
  if (width > 0)
    d.doPostsAndWaits(Teuchos::ArrayView<const double>(rows.data(), rows.size()), width,
                      Teuchos::ArrayView<double>(received.data(), received.size()));
  impl_->bytes_sent += 8.0 * static_cast<double>(rows.size());
  return received;
}

std::size_t TpetraDistribution::plan(std::span<const int> dest) {
  impl_->ghosts = std::make_unique<Tpetra::Distributor>(impl_->comm);
  impl_->ghost_rows = impl_->ghosts->createFromSends(Teuchos::ArrayView<const int>(dest.data(), dest.size()));
  return impl_->ghost_rows;
}

void TpetraDistribution::exchange(std::span<const double> rows, std::size_t width, std::span<double> received) {
  if (!impl_->ghosts) throw std::logic_error("tpetra distribution: exchange() before plan()");
  if (received.size() != impl_->ghost_rows * width)
    throw std::logic_error("tpetra distribution: exchange() into a buffer of the wrong size");
  if (width == 0) return;
  impl_->ghosts->doPostsAndWaits(Teuchos::ArrayView<const double>(rows.data(), rows.size()), width,
                                 Teuchos::ArrayView<double>(received.data(), received.size()));
  impl_->bytes_sent += 8.0 * static_cast<double>(rows.size());
}

double TpetraDistribution::repartition_threshold() const { return impl_->threshold; }

std::vector<std::pair<std::string, double>> TpetraDistribution::counters() const {
  return {{"partitions", static_cast<double>(impl_->partitions)},
          {"partition_seconds", impl_->partition_seconds},
          {"bytes_sent", impl_->bytes_sent}};
}

}  // namespace talus::distribution

#pragma once
/// Distribution over MPI processes with Trilinos: Teuchos::Comm reductions and gathers, Tpetra::Distributor for the
/// particle and ghost exchanges, and a Zoltan2 geometric partitioner (multi-jagged by default, or RCB) on the particle
/// positions weighted by their neighbour counts.
///
/// Input:  distribution: {type: tpetra, partitioner: multijagged, imbalance_tolerance: 1.05}
///         (chosen by itself when `talus run` is started by mpirun with more than one process)
/// Limits: every call is collective; processes must make the same calls in the same order (the framework does).
/// References: Devine, Boman, Heaphy, Hendrickson & Vaughan, Comput. Sci. Eng. 4 (2002) 90-97 (Zoltan);
///             Deveci, Rajamanickam, Devine & Catalyurek, IEEE TPDS 27 (2016) 1-14 (multi-jagged partitioning);
///             Berger & Bokhari, IEEE Trans. Comput. C-36 (1987) 570-580 (recursive coordinate bisection).
#include <memory>

#include "talus/distribution.hpp"
#include "talus/params.hpp"

namespace talus::distribution {

class TpetraDistribution final : public Distribution {
 public:
  static void declare(ParamDecl& decl);
  explicit TpetraDistribution(const Params& params);
  ~TpetraDistribution() override;
  int rank() const override;
  int size() const override;
  void sum(std::span<double> values) const override;
  void max(std::span<double> values) const override;
  void min(std::span<double> values) const override;
  std::vector<double> all_gather(std::span<const double> rows, std::size_t width,
                                 std::vector<std::size_t>& counts) const override;
  std::vector<int> partition(std::span<const Vec> points, std::span<const Real> weights) override;
  std::vector<double> send(std::span<const double> rows, std::size_t width, std::span<const int> dest) override;
  std::size_t plan(std::span<const int> dest) override;
  void exchange(std::span<const double> rows, std::size_t width, std::span<double> received) override;
  std::vector<std::pair<std::string, double>> counters() const override;
  double repartition_threshold() const override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// MPI and Kokkos through Tpetra::ScopeGuard, unless another plug-in made them already (the run environment).
std::shared_ptr<void> tpetra_environment(int& argc, char**& argv);

/// The Zoltan2 part of the plug-in, in its own C++17 translation unit (Debian's Zoltan2 headers are not C++20).
std::vector<int> zoltan2_partition(const void* comm, const std::string& algorithm, double tolerance,
                                   const double* x, const double* y, const double* weights, std::size_t n);

}  // namespace talus::distribution

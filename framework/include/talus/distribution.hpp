#pragma once
/// Distribution family: how the particles of one run are spread over processes, and the communication between them.
///
/// A run over N processes (`mpirun -np N talus run ...`) gives each process a spatial subdomain: it owns the particles
/// inside it and keeps copies (ghosts) of the other processes' particles within the kernel support plus the Verlet
/// skin of its own. The framework decides what moves where (framework/src/distribution.cpp: the ghost layer, migration,
/// the halo refresh before every stage that reads a neighbour's field); a Distribution module only provides the
/// communication engine and the partitioner. `serial` is one process; `tpetra` is Trilinos (Teuchos::Comm reductions,
/// Tpetra::Distributor exchanges, a Zoltan2 geometric partitioner), the engine of the distributed pressure solvers.
///
/// Every call is collective: all processes make it, in the same order.
#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "talus/config.hpp"
#include "talus/module.hpp"
#include "talus/params.hpp"

namespace talus {

/// An axis-aligned box [lower, upper] (a process's region or the bounding box of its particles).
struct Box {
  Vec lower = Vec::Zero(), upper = Vec::Zero();
};

class Distribution : public Module {
 public:
  static constexpr const char* family = "distribution";
  virtual int rank() const = 0;
  virtual int size() const = 0;
  /// Element-wise global reductions, in place.
  virtual void sum(std::span<double> values) const = 0;
  virtual void max(std::span<double> values) const = 0;
  virtual void min(std::span<double> values) const = 0;
  /// Every process's rows (`width` doubles each), concatenated in rank order, on every process; counts[r] = rows of
  /// rank r.
  virtual std::vector<double> all_gather(std::span<const double> rows, std::size_t width,
                                         std::vector<std::size_t>& counts) const = 0;
  /// A balanced partition of this process's points (with weights, e.g. neighbour counts): the new owner of each.
  virtual std::vector<int> partition(std::span<const Vec> points, std::span<const Real> weights) = 0;
  /// One-off exchange: row k (`width` doubles) goes to process dest[k]; returns the rows received, grouped by source
  /// process in increasing rank, each group in its sender's order.
  virtual std::vector<double> send(std::span<const double> rows, std::size_t width, std::span<const int> dest) = 0;
  /// A repeated exchange: fix who receives which rows (dest[k] for the k-th row handed to exchange()); returns the
  /// number of rows this process receives from exchange().
  virtual std::size_t plan(std::span<const int> dest) = 0;
  /// Run the plan: send `rows` (the planned rows in plan order, `width` doubles each), receive into `received`
  /// (plan()'s count of rows, in the order send() would give).
  virtual void exchange(std::span<const double> rows, std::size_t width, std::span<double> received) = 0;
  /// Repartition when the largest load exceeds this many times the mean.
  virtual double repartition_threshold() const { return 1.1; }
  /// Counters for summary.json (repartition time, bytes moved, ...), name -> value.
  virtual std::vector<std::pair<std::string, double>> counters() const { return {}; }
};

/// One process: reductions are the identity, nothing moves. Registered as the module `serial`.
class SerialDistribution final : public Distribution {
 public:
  SerialDistribution() = default;
  explicit SerialDistribution(const Params&) {}
  static void declare(ParamDecl&) {}
  int rank() const override { return 0; }
  int size() const override { return 1; }
  void sum(std::span<double>) const override {}
  void max(std::span<double>) const override {}
  void min(std::span<double>) const override {}
  std::vector<double> all_gather(std::span<const double> rows, std::size_t width,
                                 std::vector<std::size_t>& counts) const override {
    counts.assign(1, width ? rows.size() / width : 0);
    return {rows.begin(), rows.end()};
  }
  std::vector<int> partition(std::span<const Vec> points, std::span<const Real>) override {
    return std::vector<int>(points.size(), 0);
  }
  std::vector<double> send(std::span<const double> rows, std::size_t, std::span<const int>) override {
    return {rows.begin(), rows.end()};
  }
  std::size_t plan(std::span<const int> dest) override { return dest.size(); }
  void exchange(std::span<const double> rows, std::size_t, std::span<double> received) override {
    std::copy(rows.begin(), rows.end(), received.begin());
  }
};

}  // namespace talus

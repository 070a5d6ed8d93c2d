#pragma once
/// Pressure-solver family: solves the symmetric positive definite pressure system A p = b assembled by the framework.
#include <span>
#include <string>
#include <vector>

#include "talus/config.hpp"
#include "talus/module.hpp"

namespace talus {

/// Square sparse matrix in CSR form, symmetric positive definite, column indices sorted within each row (diagonal
/// included). `pattern_id` changes exactly when row_ptr/col change; between changes only `val` is rewritten in place.
struct SparseSystem {
  std::size_t n = 0;
  std::vector<int> row_ptr;  ///< size n + 1
  std::vector<int> col;
  std::vector<Real> val;
  std::uint64_t pattern_id = 0;
  /// Changes whenever `val` is rewritten with other values; a solver may keep its preconditioner while pattern_id and
  /// values_id are both unchanged (e.g. the two velocity components of the implicit stress solve, or the coupled
  /// step's sweeps, which re-assemble the same matrices). 0 means "unknown": always refresh.
  std::uint64_t values_id = 0;
  /// Changes whenever the mapping of rows to particles changes (particles re-sorted, added or removed). While it is
  /// unchanged a solver may keep a preconditioner built for an earlier pattern or earlier values: the rows still stand
  /// for the same particles, which have moved little, so the old factor is a stale but symmetric positive definite
  /// preconditioner (CG still converges to the tolerance; it may need more iterations). 0 means "unknown": a new
  /// pattern always gets a new preconditioner.
  std::uint64_t ordering_id = 0;
  /// Distributed runs (several processes): rows [0, owned) are this process's particles, the others its ghosts
  /// (assembled, not solved); global[i] is the global index of local row and column i (halo::global_rows: owned rows
  /// numbered process by process). b and x have n entries; a solver reads b and writes x on the owned rows only.
  /// Empty on one process: the whole system is here.
  std::vector<long long> global;
  std::size_t owned = 0;
  /// The rows' particle positions when the pattern was built [m], kDim per row (x0, y0, x1, ...): for solvers that
  /// partition geometrically, e.g. MueLu's repartitioning of the coarse levels over several processes. Filled only
  /// for distributed systems (empty otherwise).
  std::vector<Real> coordinates;
  bool distributed() const { return !global.empty(); }
};

struct SolveStats {
  int iterations = 0;
  Real residual = 0.0;         ///< final relative residual ||b - A x|| / ||b|| as the solver measures it
  bool converged = false;
  double setup_seconds = 0.0;  ///< preconditioner (structure + values) and matrix set-up
  double solve_seconds = 0.0;
  std::string message;         ///< why it did not converge, if it did not
};

class PressureSolver : public Module {
 public:
  static constexpr const char* family = "pressure_solver";
  /// True when the solver takes distributed systems (SparseSystem::global); the framework refuses a distributed run
  /// with a solver that does not.
  virtual bool solves_distributed_systems() const { return false; }
  /// Solve A x = b. On entry x holds the initial guess (the previous pressure: warm start).
  virtual SolveStats solve(const SparseSystem& A, std::span<const Real> b, std::span<Real> x) = 0;
  /// Solve A x_k = b_k for several right-hand sides with one matrix (the velocity components of the implicit stress
  /// solve): one set-up for all, and a solver may run the solves concurrently. The default calls solve() for each.
  virtual std::vector<SolveStats> solve_multiple(const SparseSystem& A, std::span<const std::span<const Real>> b,
                                                 std::span<const std::span<Real>> x) {
    std::vector<SolveStats> stats;
    stats.reserve(b.size());
    for (std::size_t k = 0; k < b.size() && k < x.size(); ++k) stats.push_back(solve(A, b[k], x[k]));
    return stats;
  }
};

}  // namespace talus

#include "eigen_solver.hpp"
#include "mic0.hpp"

#include <Eigen/IterativeLinearSolvers>
#include <Eigen/SparseCore>
#include <chrono>
#include <algorithm>
#include <cmath>
#include <type_traits>
#include <cstdint>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

#include <omp.h>

namespace talus::solver {

namespace {

// A symmetric matrix's CSR arrays are its CSC arrays, so the system is viewed in place: no copy, and nothing to keep
// between calls but the preconditioner (copying the arrays into a SparseMatrix costs ~2.5 ms at N = 8192, about a
// quarter of the IC factorisation; refilling a kept copy's values 0.05 ms). The view is rebuilt and re-grabbed by CG at
// every solve, so CG never touches the caller's arrays outside solve(). Lower|Upper: CG multiplies with the full stored
// matrix (Eigen runs it as a row-major product, threaded through Eigen::nbThreads()); on one thread that is ~25%
// faster than the half-matrix selfadjoint product (Lower) for diagonal CG, and the same for IC.
using Matrix = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;
using MatrixView = Eigen::Map<const Matrix>;
using Ic = Eigen::IncompleteCholesky<double, Eigen::Lower, Eigen::NaturalOrdering<int>>;
using Diagonal = Eigen::DiagonalPreconditioner<double>;

// Sets Eigen's thread count for the lifetime of the object (0: leaves it alone).
class EigenThreads {
 public:
  explicit EigenThreads(int threads) : saved_(Eigen::nbThreads()), active_(threads > 0 && threads != saved_) {
    if (active_) Eigen::setNbThreads(threads);
  }
  ~EigenThreads() {
    if (active_) Eigen::setNbThreads(saved_);
  }
  EigenThreads(const EigenThreads&) = delete;
  EigenThreads& operator=(const EigenThreads&) = delete;

 private:
  int saved_;
  bool active_;
};

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::string sci(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

}  // namespace

using mic0::Mic0;
using mic0::Pruned;

namespace {

struct Work {
  Eigen::VectorXd r, z, p, Ap;
  Eigen::VectorXd b, x;  // right-hand side and solution in the renumbered order (modified_ic0 with blocks > 1)
};

/// Preconditioned conjugate gradients (Hestenes & Stiefel 1952), the same stopping rule as Eigen's
/// ConjugateGradient: ||b - A x|| <= tol ||b|| on the recursively updated residual. `mult(p, Ap)` computes A p,
/// `precond(r, z)` z = M^-1 r.
template <class Mult, class Precond>
void pcg(const Mult& mult, const Eigen::Map<const Eigen::VectorXd>& b, Eigen::Map<Eigen::VectorXd>& x,
         const Precond& precond, double tol, long long max_iterations, Work& w, SolveStats& stats) {
  const double b2 = b.squaredNorm();
  if (b2 == 0.0) {
    x.setZero();
    stats.converged = true;
    stats.iterations = 0;
    stats.residual = 0.0;
    return;
  }
  const double threshold = tol * tol * b2;
  mult(x, w.Ap);
  w.r.noalias() = b - w.Ap;
  double r2 = w.r.squaredNorm();
  long long k = 0;
  if (r2 > threshold) {
    precond(w.r, w.z);
    w.p = w.z;
    double rz = w.r.dot(w.z);
    while (k < max_iterations) {
      mult(w.p, w.Ap);
      const double pAp = w.p.dot(w.Ap);
      if (!(pAp > 0.0)) break;  // not positive definite (or breakdown): reported as not converged
      const double alpha = rz / pAp;
      x.noalias() += alpha * w.p;
      w.r.noalias() -= alpha * w.Ap;
      ++k;
      r2 = w.r.squaredNorm();
      if (r2 <= threshold) break;
      precond(w.r, w.z);
      const double rz_new = w.r.dot(w.z);
      w.p = w.z + (rz_new / rz) * w.p;
      rz = rz_new;
    }
  }
  stats.iterations = static_cast<int>(k);
  stats.residual = std::sqrt(r2 / b2);
  stats.converged = r2 <= threshold;
}

using RowMatrixView = Eigen::Map<const Eigen::SparseMatrix<double, Eigen::RowMajor, int>>;

}  // namespace

struct EigenSolver::Impl {
  std::variant<Ic, Diagonal, Mic0> precond;
  std::string preconditioner;
  double tolerance = 0.0;
  double relaxation = 0.0;  // modified_ic0: omega
  double omega_used = 0.0;  // omega of the current factor (0 after a failed relaxed factorisation)
  long long max_iterations = 0;
  int threads = 1;
  long long refactor_interval = 1;
  double refactor_growth = 0.0;
  bool analysed = false;  // a pattern has been analysed
  std::uint64_t pattern_id = 0, values_id = 0, ordering_id = 0;
  std::size_t n = 0, nnz = 0;
  long long solves_since_factor = 0;
  int base_iterations = -1;  // iterations of the first solve after the last factorisation
  int last_iterations = 0;
  Pruned pruned;             // modified_ic0: A without its explicit zeros (for the products and the factor)
  std::vector<Work> work;    // CG vectors, one set per concurrent right-hand side, kept between calls

  bool mic() const { return std::holds_alternative<Mic0>(precond); }

  /// Brings the preconditioner (and, for modified_ic0, the pruned matrix) up to date for A; false if the
  /// factorisation failed. `fresh` tells whether a new factor was built.
  bool prepare(const SparseSystem& A, bool& fresh, std::string& message);
  /// One CG solve with the current preconditioner, started from x.
  void run(const SparseSystem& A, std::span<const Real> b, std::span<Real> x, Work& w, SolveStats& stats) const;
  /// Refactorise for the current matrix (after a stale factor failed to converge).
  bool refactorise(const SparseSystem& A, std::string& message);
};

void EigenSolver::declare(ParamDecl& decl) {
  decl.choice("preconditioner", "modified_ic0", {"modified_ic0", "incomplete_cholesky", "diagonal"},
              "modified_ic0 (MIC(0) on the matrix's nonzero pattern, explicit zeros dropped; Gustafsson 1978), "
              "incomplete_cholesky (Eigen's Lin-More IC, natural ordering) or diagonal (Jacobi); their costs: "
              "docs/performance.md");
  decl.real("tolerance", 1e-8, "-", Range::open(0.0, 1.0),
            "relative residual ||b - A p|| / ||b|| at which CG stops");
  decl.integer("max_iterations", 2000, Range::closed(1, 1e9),
               "CG iterations after which the solve is reported as not converged");
  decl.integer("threads", 1, Range::closed(0, 1024),
               "OpenMP threads of the CG matrix-vector product during the solve (0: keep Eigen's setting)");
  decl.integer("blocks", 1, Range::closed(0, 4096),
               "modified_ic0: the rows are cut into this many contiguous ranges (compact parts of the cell-sorted "
               "particles) and renumbered interiors first, the rows coupled across a cut last, so that the "
               "interiors factorise and solve one per OpenMP thread (an exact reordering of MIC(0), no coupling "
               "dropped; refactor_interval is ignored with it). 1 (default): natural order, serial. A fixed number "
               "gives the same bits on any thread count (docs/performance.md); 0: one block per "
               "OpenMP thread when the solver is made, so results then change (within the solver tolerance per "
               "step) with OMP_NUM_THREADS");
  decl.real("relaxation", 0.95, "-", Range::closed(0.0, 1.0),
            "modified_ic0: share omega of the dropped fill added to the diagonal (0: IC(0), 1: Gustafsson's "
            "row-sum preserving MIC); a non-positive pivot falls back to omega = 0 for that factorisation");
  decl.integer("refactor_interval", 1, Range::closed(1, 1e9),
               "incomplete_cholesky / modified_ic0: largest number of solves one factorisation serves while the "
               "rows stand for the same particles (ordering_id); 1 (default) refactorises at every new matrix");
  decl.real("refactor_growth", 0.5, "-", Range::closed(0.0, 100.0),
            "incomplete_cholesky / modified_ic0: refactorise once a solve needs more than (1 + growth) x the "
            "iterations of the first solve after the last factorisation, plus 2");
}

EigenSolver::EigenSolver(const Params& params) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.preconditioner = params.string("preconditioner");
  if (m.preconditioner == "incomplete_cholesky")
    m.precond.emplace<Ic>();
  else if (m.preconditioner == "modified_ic0")
    m.precond.emplace<Mic0>();
  else if (m.preconditioner == "diagonal")
    m.precond.emplace<Diagonal>();
  else
    params.fail("preconditioner", "unknown preconditioner '" + m.preconditioner +
                                      "'; valid names: modified_ic0, incomplete_cholesky, diagonal");
  m.tolerance = params.real("tolerance");
  if (!(m.tolerance > 0.0 && m.tolerance < 1.0))
    params.fail("tolerance", "must be in (0, 1), got " + sci(m.tolerance));
  m.max_iterations = params.integer("max_iterations");
  if (m.max_iterations < 1)
    params.fail("max_iterations", "must be at least 1, got " + std::to_string(m.max_iterations));
  const long long threads = params.integer("threads");
  if (threads < 0) params.fail("threads", "must be 0 or positive, got " + std::to_string(threads));
  m.threads = static_cast<int>(threads);
  long long blocks = params.integer("blocks");
  if (blocks < 0) params.fail("blocks", "must be 0 (one per thread) or positive, got " + std::to_string(blocks));
  if (blocks == 0) blocks = m.preconditioner == "modified_ic0" ? std::max(1, omp_get_max_threads()) : 1;
  if (blocks > 1 && m.preconditioner != "modified_ic0")
    params.fail("blocks", "only modified_ic0 is renumbered in blocks; got blocks = " + std::to_string(blocks) +
                              " with preconditioner " + m.preconditioner);
  m.pruned.blocks = static_cast<int>(blocks);
  m.relaxation = params.real("relaxation");
  if (!(m.relaxation >= 0.0 && m.relaxation <= 1.0))
    params.fail("relaxation", "must be in [0, 1], got " + sci(m.relaxation));
  m.refactor_interval = params.integer("refactor_interval");
  if (m.refactor_interval < 1)
    params.fail("refactor_interval", "must be at least 1, got " + std::to_string(m.refactor_interval));
  m.refactor_growth = params.real("refactor_growth");
  if (!(m.refactor_growth >= 0.0)) params.fail("refactor_growth", "must be >= 0, got " + sci(m.refactor_growth));
}

EigenSolver::~EigenSolver() = default;

namespace {
MatrixView view_of(const SparseSystem& A) {
  const auto n = static_cast<Eigen::Index>(A.n);
  return MatrixView(n, n, static_cast<Eigen::Index>(A.val.size()), A.row_ptr.data(), A.col.data(), A.val.data());
}
}  // namespace

bool EigenSolver::Impl::refactorise(const SparseSystem& A, std::string& message) {
  bool ok = true;
  const bool analyse = !analysed || A.pattern_id != pattern_id || A.n != n || A.val.size() != nnz;
  const MatrixView view = view_of(A);
  std::visit(
      [&](auto& pc) {
        using P = std::decay_t<decltype(pc)>;
        if constexpr (std::is_same_v<P, Mic0>) {
          omega_used = relaxation;
          ok = pc.factorize(pruned, relaxation);
          if (!ok && relaxation > 0.0) {
            omega_used = 0.0;
            ok = pc.factorize(pruned, 0.0);
          }
        } else {
          if (analyse) pc.analyzePattern(view);
          pc.factorize(view);
          if constexpr (std::is_same_v<P, Ic>) ok = pc.info() == Eigen::Success;
        }
      },
      precond);
  if (!ok) message = "eigen: the " + preconditioner + " factorisation failed (matrix not positive definite?)";
  return ok;
}

bool EigenSolver::Impl::prepare(const SparseSystem& A, bool& fresh, std::string& message) {
  const bool new_pattern = !analysed || A.pattern_id != pattern_id || A.n != n || A.val.size() != nnz;
  const bool same_values = !new_pattern && A.values_id != 0 && A.values_id == values_id;
  // A factor built for earlier values, or an earlier pattern of the same particles (ordering_id), is a stale but SPD
  // preconditioner: kept while it serves, refactorised after refactor_interval solves or when CG slows down.
  const bool same_rows = analysed && A.n == n && A.ordering_id != 0 && A.ordering_id == ordering_id;
  const bool slowed = base_iterations >= 0 && last_iterations > (1.0 + refactor_growth) * base_iterations + 2.0;
  const bool lag = !std::holds_alternative<Diagonal>(precond) && pruned.blocks == 1 && same_rows && !slowed &&
                   solves_since_factor < refactor_interval && (!new_pattern || refactor_interval > 1);
  if (mic() && !same_values) pruned.build(A);  // the products always use the current matrix
  fresh = false;
  bool ok = true;
  if (!same_values && !lag) {
    ok = refactorise(A, message);
    fresh = true;
    solves_since_factor = 0;
    base_iterations = -1;
    analysed = ok;
  }
  pattern_id = A.pattern_id;
  values_id = A.values_id;
  ordering_id = A.ordering_id;
  n = A.n;
  nnz = A.val.size();
  return ok;
}

void EigenSolver::Impl::run(const SparseSystem& A, std::span<const Real> b, std::span<Real> x, Work& w,
                            SolveStats& stats) const {
  const auto nn = static_cast<Eigen::Index>(A.n);
  const Eigen::Map<const Eigen::VectorXd> rhs(b.data(), nn);
  Eigen::Map<Eigen::VectorXd> sol(x.data(), nn);
  if (mic()) {
    const Mic0& f = std::get<Mic0>(precond);
    const auto apply = [&](const Eigen::VectorXd& r, Eigen::VectorXd& z) { f.apply(r, z); };
    if (pruned.permuted()) {  // CG in the renumbered order
      w.b.resize(nn);
      w.x.resize(nn);
      for (Eigen::Index r = 0; r < nn; ++r) w.b[r] = rhs[pruned.perm[r]], w.x[r] = sol[pruned.perm[r]];
      const Eigen::Map<const Eigen::VectorXd> pb(w.b.data(), nn);
      Eigen::Map<Eigen::VectorXd> px(w.x.data(), nn);
      const auto mult = [&](const auto& v, Eigen::VectorXd& out) { pruned.multiply(v, out); };
      pcg(mult, pb, px, apply, tolerance, max_iterations, w, stats);
      for (Eigen::Index r = 0; r < nn; ++r) sol[pruned.perm[r]] = w.x[r];
      return;
    }
    const RowMatrixView P(nn, nn, static_cast<Eigen::Index>(pruned.val.size()), pruned.row_ptr.data(),
                          pruned.col.data(), pruned.val.data());
    const auto mult = [&](const auto& v, Eigen::VectorXd& out) { out.noalias() = P * v; };
    pcg(mult, rhs, sol, apply, tolerance, max_iterations, w, stats);
    return;
  }
  // A symmetric: A^T p (a row-major gather over the CSR arrays, threaded by Eigen) is A p
  const MatrixView view = view_of(A);
  const auto mult = [&](const auto& v, Eigen::VectorXd& out) { out.noalias() = view.transpose() * v; };
  std::visit(
      [&](const auto& pc) {
        using P = std::decay_t<decltype(pc)>;
        if constexpr (!std::is_same_v<P, Mic0>) {
          const auto apply = [&](const Eigen::VectorXd& r, Eigen::VectorXd& z) { z = pc.solve(r); };
          pcg(mult, rhs, sol, apply, tolerance, max_iterations, w, stats);
        }
      },
      precond);
}

std::vector<SolveStats> EigenSolver::solve_multiple(const SparseSystem& A, std::span<const std::span<const Real>> b,
                                                    std::span<const std::span<Real>> x) {
  Impl& m = *impl_;
  if (b.size() != x.size()) throw std::invalid_argument("eigen solver: as many right-hand sides as solutions needed");
  for (std::size_t k = 0; k < b.size(); ++k)
    if (b[k].size() != A.n || x[k].size() != A.n || A.row_ptr.size() != A.n + 1)
      throw std::invalid_argument("eigen solver: the sizes of A, b and x differ");
  std::vector<SolveStats> stats(b.size());
  if (A.n == 0 || b.empty()) {
    for (auto& s : stats) s.converged = true;
    return stats;
  }
  const auto t0 = std::chrono::steady_clock::now();
  bool fresh = false;
  std::string message;
  const bool ok = m.prepare(A, fresh, message);
  const double setup = seconds_since(t0);
  if (!ok) {
    for (auto& s : stats) s.message = message, s.setup_seconds = setup / static_cast<double>(b.size());
    return stats;
  }
  const auto t1 = std::chrono::steady_clock::now();
  if (m.work.size() < b.size()) m.work.resize(b.size());
  const int k = static_cast<int>(b.size());
  // several right-hand sides: one CG per thread (the factor is shared, read only; the serial triangular solves are
  // most of the cost, so this is where the second core pays); one right-hand side: the product on `threads`
  const int concurrent = std::min(k, omp_get_max_threads());
  {
    const EigenThreads threads(concurrent > 1 ? 1 : m.threads);
    // (not a parallel region with if(false) for one right-hand side: the preconditioner's own parallel regions would
    // be nested in it, which libgomp serves with a fresh team every time: 0.56 against 0.24 ms per CG iteration at
    // 10k rows with blocks = 2, measured)
    const auto solve_one = [&](int r) { m.run(A, b[r], x[r], m.work[static_cast<std::size_t>(r)], stats[r]); };
    if (concurrent > 1) {
#pragma omp parallel for num_threads(concurrent) schedule(static, 1)
      for (int r = 0; r < k; ++r) solve_one(r);
    } else {
      for (int r = 0; r < k; ++r) solve_one(r);
    }
  }
  // a stale factor that did not get there: refactorise for the current matrix and continue from where CG stopped
  bool any_failed = false;
  for (const auto& s : stats) any_failed = any_failed || !s.converged;
  if (any_failed && !fresh) {
    if (!m.refactorise(A, message)) {
      m.analysed = false;
      for (auto& s : stats) s.message = message;
      return stats;
    }
    m.solves_since_factor = 0;
    const EigenThreads threads(m.threads);
    for (int r = 0; r < k; ++r) {
      if (stats[r].converged) continue;
      const int before = stats[r].iterations;
      m.run(A, b[r], x[r], m.work[static_cast<std::size_t>(r)], stats[r]);
      stats[r].iterations += before;
    }
    m.base_iterations = -1;
  }
  ++m.solves_since_factor;
  int most = 0;
  for (const auto& s : stats) most = std::max(most, s.iterations);
  m.last_iterations = most;
  if (fresh || m.base_iterations < 0) m.base_iterations = most;
  const double total_solve = seconds_since(t1);
  for (auto& s : stats) {
    s.setup_seconds = setup / k;
    s.solve_seconds = total_solve / k;
    if (!s.converged)
      s.message = "eigen CG (" + m.preconditioner + "): not converged after " + std::to_string(s.iterations) +
                  " iterations, relative residual " + sci(s.residual) + " (tolerance " + sci(m.tolerance) + ")";
  }
  return stats;
}

SolveStats EigenSolver::solve(const SparseSystem& A, std::span<const Real> b, std::span<Real> x) {
  const std::span<const Real> bb[1] = {b};
  const std::span<Real> xx[1] = {x};
  return solve_multiple(A, bb, xx)[0];
}

}  // namespace talus::solver

#include "eigen_solver.hpp"

#include <Eigen/IterativeLinearSolvers>
#include <Eigen/SparseCore>
#include <chrono>
#include <cmath>
#include <type_traits>
#include <cstdint>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <variant>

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

namespace {
struct Work {
  Eigen::VectorXd r, z, p, Ap;
};
/// Preconditioned conjugate gradients (Hestenes & Stiefel 1952), the same stopping rule as Eigen's
/// ConjugateGradient: ||b - A x|| <= tol ||b|| on the recursively updated residual. A is symmetric, so A^T p (a
/// row-major gather over the CSR arrays, threaded by Eigen) is used for A p.
template <class Precond>
void pcg(const MatrixView& A, const Eigen::Map<const Eigen::VectorXd>& b, Eigen::Map<Eigen::VectorXd>& x,
         const Precond& M, double tol, long long max_iterations, Work& w, SolveStats& stats) {
  const double b2 = b.squaredNorm();
  if (b2 == 0.0) {
    x.setZero();
    stats.converged = true;
    return;
  }
  const double threshold = tol * tol * b2;
  w.r.noalias() = b - A.transpose() * x;
  double r2 = w.r.squaredNorm();
  long long k = 0;
  if (r2 > threshold) {
    w.z = M.solve(w.r);
    w.p = w.z;
    double rz = w.r.dot(w.z);
    while (k < max_iterations) {
      w.Ap.noalias() = A.transpose() * w.p;
      const double pAp = w.p.dot(w.Ap);
      if (!(pAp > 0.0)) break;  // not positive definite (or breakdown): reported as not converged
      const double alpha = rz / pAp;
      x.noalias() += alpha * w.p;
      w.r.noalias() -= alpha * w.Ap;
      ++k;
      r2 = w.r.squaredNorm();
      if (r2 <= threshold) break;
      w.z = M.solve(w.r);
      const double rz_new = w.r.dot(w.z);
      w.p = w.z + (rz_new / rz) * w.p;
      rz = rz_new;
    }
  }
  stats.iterations = static_cast<int>(k);
  stats.residual = std::sqrt(r2 / b2);
  stats.converged = r2 <= threshold;
}


}  // namespace

struct EigenSolver::Impl {
  std::variant<Ic, Diagonal> precond;
  std::string preconditioner;
  double tolerance = 0.0;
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
  Work work;  // CG vectors, kept between calls
};

void EigenSolver::declare(ParamDecl& decl) {
  decl.choice("preconditioner", "incomplete_cholesky", {"incomplete_cholesky", "diagonal"},
              "incomplete_cholesky (Lin-More IC, natural ordering) or diagonal (Jacobi)");
  decl.real("tolerance", 1e-8, "-", Range::open(0.0, 1.0),
            "relative residual ||b - A p|| / ||b|| at which CG stops");
  decl.integer("max_iterations", 2000, Range::closed(1, 1e9),
               "CG iterations after which the solve is reported as not converged");
  decl.integer("threads", 1, Range::closed(0, 1024),
               "OpenMP threads of the CG matrix-vector product during the solve (0: keep Eigen's setting)");
  decl.integer("refactor_interval", 1, Range::closed(1, 1e9),
               "incomplete_cholesky: largest number of solves one factorisation serves while the rows stand for "
               "the same particles (ordering_id); 1 (default) refactorises at every new matrix. Measured on the "
               "a = 2 collapse at 32 across: 20 halves the set-up but doubles the CG iterations, 20% slower overall");
  decl.real("refactor_growth", 0.5, "-", Range::closed(0.0, 100.0),
            "incomplete_cholesky: refactorise once a solve needs more than (1 + growth) x the iterations of the "
            "first solve after the last factorisation, plus 2");
}

EigenSolver::EigenSolver(const Params& params) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.preconditioner = params.string("preconditioner");
  if (m.preconditioner == "incomplete_cholesky")
    m.precond.emplace<Ic>();
  else if (m.preconditioner == "diagonal")
    m.precond.emplace<Diagonal>();
  else
    params.fail("preconditioner", "unknown preconditioner '" + m.preconditioner +
                                      "'; valid names: incomplete_cholesky, diagonal");
  m.tolerance = params.real("tolerance");
  if (!(m.tolerance > 0.0 && m.tolerance < 1.0))
    params.fail("tolerance", "must be in (0, 1), got " + sci(m.tolerance));
  m.max_iterations = params.integer("max_iterations");
  if (m.max_iterations < 1)
    params.fail("max_iterations", "must be at least 1, got " + std::to_string(m.max_iterations));
  const long long threads = params.integer("threads");
  if (threads < 0) params.fail("threads", "must be 0 or positive, got " + std::to_string(threads));
  m.threads = static_cast<int>(threads);
  m.refactor_interval = params.integer("refactor_interval");
  if (m.refactor_interval < 1)
    params.fail("refactor_interval", "must be at least 1, got " + std::to_string(m.refactor_interval));
  m.refactor_growth = params.real("refactor_growth");
  if (!(m.refactor_growth >= 0.0)) params.fail("refactor_growth", "must be >= 0, got " + sci(m.refactor_growth));
}

EigenSolver::~EigenSolver() = default;

SolveStats EigenSolver::solve(const SparseSystem& A, std::span<const Real> b, std::span<Real> x) {
  Impl& m = *impl_;
  if (b.size() != A.n || x.size() != A.n || A.row_ptr.size() != A.n + 1)
    throw std::invalid_argument("eigen solver: the sizes of A, b and x differ");
  SolveStats stats;
  if (A.n == 0) {
    stats.converged = true;
    return stats;
  }
  const auto t0 = std::chrono::steady_clock::now();
  const auto n = static_cast<Eigen::Index>(A.n);
  const MatrixView view(n, n, static_cast<Eigen::Index>(A.val.size()), A.row_ptr.data(), A.col.data(), A.val.data());
  const bool new_pattern = !m.analysed || A.pattern_id != m.pattern_id || A.n != m.n || A.val.size() != m.nnz;
  const bool same_values = !new_pattern && A.values_id != 0 && A.values_id == m.values_id;
  // A factor built for earlier values, or an earlier pattern of the same particles (ordering_id), is a stale but SPD
  // preconditioner: kept while it serves, refactorised after refactor_interval solves or when CG slows down.
  const bool same_rows = m.analysed && A.n == m.n && A.ordering_id != 0 && A.ordering_id == m.ordering_id;
  const bool slowed = m.base_iterations >= 0 &&
                      m.last_iterations > (1.0 + m.refactor_growth) * m.base_iterations + 2.0;
  const bool lag = std::holds_alternative<Ic>(m.precond) && same_rows && !slowed &&
                   m.solves_since_factor < m.refactor_interval && (!new_pattern || m.refactor_interval > 1);
  // (re)factorise the preconditioner for the current matrix; false if the IC factorisation failed
  const auto factorise = [&](bool analyse) {
    bool ok = true;
    std::visit(
        [&](auto& pc) {
          if (analyse) pc.analyzePattern(view);
          pc.factorize(view);
          if constexpr (std::is_same_v<std::decay_t<decltype(pc)>, Ic>) ok = pc.info() == Eigen::Success;
        },
        m.precond);
    return ok;
  };
  bool fresh = false, factorised = true;
  if (!same_values && !lag) {
    factorised = factorise(new_pattern || !m.analysed);
    fresh = true;
    m.solves_since_factor = 0;
    m.base_iterations = -1;
    m.analysed = true;
  }
  m.pattern_id = A.pattern_id;
  m.values_id = A.values_id;
  m.ordering_id = A.ordering_id;
  m.n = A.n;
  m.nnz = A.val.size();
  stats.setup_seconds = seconds_since(t0);
  if (!factorised) {
    m.analysed = false;
    stats.message = "eigen: the " + m.preconditioner + " factorisation failed (matrix not positive definite?)";
    return stats;
  }

  const auto t1 = std::chrono::steady_clock::now();
  const Eigen::Map<const Eigen::VectorXd> rhs(b.data(), n);
  Eigen::Map<Eigen::VectorXd> sol(x.data(), n);
  const EigenThreads threads(m.threads);
  const auto run_cg = [&] {
    std::visit([&](const auto& pc) { pcg(view, rhs, sol, pc, m.tolerance, m.max_iterations, m.work, stats); },
               m.precond);
  };
  run_cg();
  stats.solve_seconds = seconds_since(t1);
  ++m.solves_since_factor;
  m.last_iterations = stats.iterations;
  if (fresh || m.base_iterations < 0) m.base_iterations = stats.iterations;
  if (!stats.converged && !fresh) {
    // a stale factor that did not get there: refactorise for the current matrix and continue from where CG stopped
    if (!factorise(new_pattern)) {
      m.analysed = false;
      stats.message = "eigen: the " + m.preconditioner + " factorisation failed (matrix not positive definite?)";
      return stats;
    }
    m.solves_since_factor = 0;
    const int before = stats.iterations;
    const auto t2 = std::chrono::steady_clock::now();
    run_cg();
    stats.solve_seconds += seconds_since(t2);
    stats.iterations += before;
    m.base_iterations = stats.iterations - before;
    m.last_iterations = m.base_iterations;
  }
  if (!stats.converged)
    stats.message = "eigen CG (" + m.preconditioner + "): not converged after " + std::to_string(stats.iterations) +
                    " iterations, relative residual " + sci(stats.residual) + " (tolerance " + sci(m.tolerance) + ")";
  return stats;
}

}  // namespace talus::solver

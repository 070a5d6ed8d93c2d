#include "eigen_solver.hpp"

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

namespace {
/// Threads for `parts` independent parts: one each, at most the OpenMP limit.
int team(int parts) { return std::max(1, std::min(parts, omp_get_max_threads())); }

struct Work {
  Eigen::VectorXd r, z, p, Ap;
  Eigen::VectorXd b, x;  // right-hand side and solution in the renumbered order (modified_ic0 with blocks > 1)
};

/// The matrix with its explicit zeros dropped (the framework's pattern holds every Verlet pair, including the skin
/// pairs outside the kernel support, and identity rows written in full: ~30% of the entries of a collapse are zeros).
/// Diagonal always kept. Row-major CSR with sorted columns, as A.
///
/// With `blocks` > 1 the rows are renumbered for a parallel factorisation (a one-level nested-dissection order):
/// A's rows are cut into `blocks` contiguous ranges (the framework numbers particles in cell order, so a range is a
/// compact part of the domain); a row coupled to a row of an earlier range is a separator row. The interiors of the
/// ranges are numbered first, range by range, then the separator rows, each in A's order. Interiors of different
/// ranges are then uncoupled (a row coupled to a later range makes that later row a separator row), so their rows
/// factorise and solve independently; only the separator, about one cell layer per cut, is serial. This is an exact
/// reordering, not block Jacobi: no coupling is dropped (block Jacobi with the cuts dropped was measured at 35
/// instead of 22 CG iterations on the dam break at 10k rows; MIC(0) loses its advantage over IC(0) across the cuts).
/// perm[new] = old row.
struct Pruned {
  std::vector<int> row_ptr, col, diag;  // diag: position of the diagonal in each row
  std::vector<double> val;
  int blocks = 1;
  std::vector<int> perm, iperm;  // empty when blocks == 1
  std::vector<int> group;        // rows of group g: [group[g], group[g + 1]); the interiors, then the separator
  std::vector<std::uint8_t> sep;
  std::vector<int> range_start;  // range b of A's rows: [range_start[b], range_start[b + 1])
  std::vector<int> tail;         // separator entries of the current row, appended after its interior entries

  bool permuted() const { return !perm.empty(); }

  void build(const SparseSystem& A) {
    const std::size_t n = A.n;
    if (blocks > 1 && n >= 2 * static_cast<std::size_t>(blocks)) {
      build_permuted(A);
      return;
    }
    perm.clear();
    iperm.clear();
    group.assign({0, static_cast<int>(n), static_cast<int>(n)});  // one interior, an empty separator
    row_ptr.resize(n + 1);
    col.resize(A.val.size());
    val.resize(A.val.size());
    diag.resize(n);
    int k = 0;
    for (std::size_t i = 0; i < n; ++i) {
      row_ptr[i] = k;
      diag[i] = -1;
      for (int q = A.row_ptr[i]; q < A.row_ptr[i + 1]; ++q) {
        const bool d = A.col[q] == static_cast<int>(i);
        if (A.val[q] == 0.0 && !d) continue;
        if (d) diag[i] = k;
        col[k] = A.col[q];
        val[k++] = A.val[q];
      }
    }
    row_ptr[n] = k;
    col.resize(static_cast<std::size_t>(k));
    val.resize(static_cast<std::size_t>(k));
  }

  void build_permuted(const SparseSystem& A) {
    const int n = static_cast<int>(A.n);
    const int nb = blocks;
    std::vector<int>& start = range_start;
    start.resize(static_cast<std::size_t>(nb) + 1);
    for (int b = 0; b <= nb; ++b) start[b] = static_cast<int>(static_cast<long long>(n) * b / nb);
    sep.assign(static_cast<std::size_t>(n), 0);
    for (int b = 1; b < nb; ++b)
      for (int i = start[b]; i < start[b + 1]; ++i)
        for (int q = A.row_ptr[i]; q < A.row_ptr[i + 1] && A.col[q] < start[b]; ++q)  // columns sorted
          if (A.val[q] != 0.0) { sep[i] = 1; break; }
    // for a symmetric nonzero pattern the rule above leaves no interior row coupled to another range's interior;
    // should a value be an exact zero on one side only, the row that sees the coupling becomes a separator row too,
    // so that the ranges stay independent (no thread reads what another one writes)
    const auto range_of = [&](int i) {
      return static_cast<int>(std::upper_bound(start.begin(), start.end(), i) - start.begin()) - 1;
    };
    for (int i = 0; i < n; ++i) {
      if (sep[i]) continue;
      for (int q = A.row_ptr[i]; q < A.row_ptr[i + 1]; ++q)
        if (A.val[q] != 0.0 && !sep[A.col[q]] && range_of(A.col[q]) != range_of(i)) { sep[i] = 1; break; }
    }
    perm.resize(static_cast<std::size_t>(n));
    iperm.resize(static_cast<std::size_t>(n));
    group.resize(static_cast<std::size_t>(nb) + 2);
    int r = 0;
    for (int b = 0; b < nb; ++b) {
      group[b] = r;
      for (int i = start[b]; i < start[b + 1]; ++i)
        if (!sep[i]) perm[r] = i, iperm[i] = r++;
    }
    group[nb] = r;
    for (int i = 0; i < n; ++i)
      if (sep[i]) perm[r] = i, iperm[i] = r++;
    group[nb + 1] = n;
    // rows in the new order; in an old row the interior columns come in increasing new number already (ranges are
    // contiguous and numbered in order), the separator columns too, and every separator number is larger
    row_ptr.resize(static_cast<std::size_t>(n) + 1);
    col.resize(A.val.size());
    val.resize(A.val.size());
    diag.resize(static_cast<std::size_t>(n));
    int k = 0;
    for (int rr = 0; rr < n; ++rr) {
      const int i = perm[rr];
      row_ptr[rr] = k;
      diag[rr] = -1;
      tail.clear();
      for (int q = A.row_ptr[i]; q < A.row_ptr[i + 1]; ++q) {
        const int j = A.col[q];
        if (A.val[q] == 0.0 && j != i) continue;
        if (sep[j]) { tail.push_back(q); continue; }
        col[k] = iperm[j];
        val[k++] = A.val[q];
      }
      for (const int q : tail) {
        if (A.col[q] == i) diag[rr] = k;
        col[k] = iperm[A.col[q]];
        val[k++] = A.val[q];
      }
      if (!sep[i])  // an interior row's diagonal is among its interior entries
        for (int q = row_ptr[rr]; q < k; ++q)
          if (col[q] == rr) { diag[rr] = q; break; }
    }
    row_ptr[n] = k;
    col.resize(static_cast<std::size_t>(k));
    val.resize(static_cast<std::size_t>(k));
  }

  /// out = A v (in this matrix's numbering), rows shared between threads when blocks > 1.
  void multiply(const Eigen::VectorXd& v, Eigen::VectorXd& out) const {
    const int n = static_cast<int>(diag.size());
    out.resize(n);
#pragma omp parallel for num_threads(team(blocks)) schedule(static)
    for (int i = 0; i < n; ++i) {
      double s = 0.0;
      for (int q = row_ptr[i]; q < row_ptr[i + 1]; ++q) s += val[q] * v[col[q]];
      out[i] = s;
    }
  }
};

/// Modified incomplete Cholesky without fill, MIC(0) (Gustafsson 1978), computed as the incomplete LU of the
/// symmetric matrix on its own nonzero pattern (row-wise IKJ form, Saad 2003 §10.3): for a symmetric pattern and
/// values U = D L^T, so M = L U is the IC(0) factor L D L^T. The fill that IC(0) drops is added, times the
/// relaxation omega, to the diagonal of its row (omega = 1: row sums of M equal those of A, Gustafsson's MIC;
/// omega = 0: plain IC(0)). A pivot that is not positive (possible for omega near 1 or an indefinite matrix)
/// is reported as a failed factorisation; the caller retries with omega = 0.
/// On a renumbered matrix (Pruned with blocks > 1) the interiors factorise and solve one per OpenMP thread and
/// the separator after them (before them in the backward solve).
struct Mic0 {
  std::vector<int> row_ptr, col, diag, group;
  std::vector<double> lu, inv_diag;  // lu: L (unit, strictly lower) and U in A's slots, then the sink slots
  std::vector<std::vector<int>> marks;  // one per interior group: the separator columns are shared between groups

  int interiors() const { return static_cast<int>(group.size()) - 2; }
  int threads() const { return team(interiors()); }
  /// The sink slot of mark array g (see factorize_rows).
  int sink(int g) const { return static_cast<int>(lu.size()) - interiors() + g; }

  bool factorize(const Pruned& A, double omega) {
    row_ptr = A.row_ptr;
    col = A.col;
    diag = A.diag;
    group = A.group;
    const int n = static_cast<int>(diag.size());
    const int ng = interiors();
    // the factor's slots, then one sink slot of the dropped fill per interior group (concurrent rows)
    lu.resize(A.val.size() + static_cast<std::size_t>(ng));
    std::copy(A.val.begin(), A.val.end(), lu.begin());
    inv_diag.resize(static_cast<std::size_t>(n));
    marks.resize(static_cast<std::size_t>(ng));
    for (int g = 0; g < ng; ++g) marks[g].assign(static_cast<std::size_t>(n), sink(g));
    int failed = 0;
#pragma omp parallel for num_threads(threads()) schedule(static, 1) reduction(+ : failed) if (ng > 1)
    for (int g = 0; g < ng; ++g)
      if (!factorize_rows(group[g], group[g + 1], omega, A.val, marks[g], sink(g))) ++failed;
    if (failed) return false;
    return factorize_rows(group[ng], group[ng + 1], omega, A.val, marks[0], sink(0));
  }

  bool factorize_rows(int lo, int hi, double omega, const std::vector<double>& a, std::vector<int>& mark, int sink) {
    for (int i = lo; i < hi; ++i) {
      if (diag[i] < 0) return false;
      // mark[j]: the slot of column j in row i, or this mark array's sink slot for a column outside row i's
      // pattern, so that the update below needs no data-dependent branch (with one, the factorisation of the a = 2
      // collapse's matrices took 2.4x as long: 3.4 against 1.4 ms at 10k rows). The sink collects the dropped fill
      // with the opposite sign: 0 - t1 - t2 - ... rounds exactly as the negated sum t1 + t2 + ..., so the factor
      // is the same bit for bit.
      for (int q = row_ptr[i]; q < row_ptr[i + 1]; ++q) mark[col[q]] = q;
      double* const v = lu.data();
      v[sink] = 0.0;
      for (int q = row_ptr[i]; q < diag[i]; ++q) {  // L_ik for k < i, in increasing k
        const int k = col[q];
        const double lik = v[q] * inv_diag[k];
        v[q] = lik;
        for (int r = diag[k] + 1; r < row_ptr[k + 1]; ++r) v[mark[col[r]]] -= lik * v[r];  // row k of U: U_kj, j > k
      }
      const double dropped = -v[sink];
      v[diag[i]] -= omega * dropped;
      for (int q = row_ptr[i]; q < row_ptr[i + 1]; ++q) mark[col[q]] = sink;
      const double pivot = lu[diag[i]];
      if (!(pivot > 1e-14 * std::abs(a[diag[i]])) || !std::isfinite(pivot)) return false;
      inv_diag[i] = 1.0 / pivot;
    }
    return true;
  }

  void forward(int lo, int hi, const Eigen::VectorXd& r, Eigen::VectorXd& z) const {
    for (int i = lo; i < hi; ++i) {
      double s = r[i];
      for (int q = row_ptr[i]; q < diag[i]; ++q) s -= lu[q] * z[col[q]];
      z[i] = s;
    }
  }
  void backward(int lo, int hi, Eigen::VectorXd& z) const {
    for (int i = hi - 1; i >= lo; --i) {
      double s = z[i];
      for (int q = diag[i] + 1; q < row_ptr[i + 1]; ++q) s -= lu[q] * z[col[q]];
      z[i] = s * inv_diag[i];
    }
  }

  /// z = (L U)^-1 r: forward with the unit lower L, backward with U.
  void apply(const Eigen::VectorXd& r, Eigen::VectorXd& z) const {
    const int n = static_cast<int>(diag.size());
    z.resize(n);
    const int ng = interiors();
#pragma omp parallel for num_threads(threads()) schedule(static, 1) if (ng > 1)
    for (int g = 0; g < ng; ++g) forward(group[g], group[g + 1], r, z);
    forward(group[ng], group[ng + 1], r, z);
    backward(group[ng], group[ng + 1], z);
#pragma omp parallel for num_threads(threads()) schedule(static, 1) if (ng > 1)
    for (int g = 0; g < ng; ++g) backward(group[g], group[g + 1], z);
  }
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

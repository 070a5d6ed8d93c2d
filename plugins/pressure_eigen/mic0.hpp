#pragma once
/// MIC(0) for the eigen plug-in: the matrix without its explicit zeros (optionally renumbered in blocks for a
/// parallel factorisation) and the modified incomplete Cholesky factor on it. Internal to the plug-in (eigen_solver.cpp).
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include <omp.h>

#include "talus/pressure_solver.hpp"

namespace talus::solver::mic0 {

/// Threads for `parts` independent parts: one each, at most the OpenMP limit.
int team(int parts) { return std::max(1, std::min(parts, omp_get_max_threads())); }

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

}  // namespace talus::solver::mic0

#include "belos_solver.hpp"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <numeric>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "muelu_preconditioner.hpp"
#include "talus/input.hpp"
#include "trilinos.hpp"

namespace talus::solver {

namespace {

using Map = Tpetra::Map<>;
using LO = Map::local_ordinal_type;
using GO = Map::global_ordinal_type;
using Node = Map::node_type;
using CrsMatrix = Tpetra::CrsMatrix<double, LO, GO, Node>;
using RowMatrix = Tpetra::RowMatrix<double, LO, GO, Node>;
using MV = Tpetra::MultiVector<double, LO, GO, Node>;
using OP = Tpetra::Operator<double, LO, GO, Node>;
using Preconditioner = Ifpack2::Preconditioner<double, LO, GO, Node>;
using Problem = Belos::LinearProblem<double, MV, OP>;
using SolverManager = Belos::SolverManager<double, MV, OP>;
using SolverFactory = Belos::SolverFactory<double, MV, OP>;
using Teuchos::ParameterList;
using Teuchos::RCP;
using Teuchos::rcp;

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::string sci(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

std::string upper(std::string s) {
  for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

std::string join(const std::vector<std::string>& names) {
  std::string s;
  for (const std::string& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

/// Krylov methods that test the unpreconditioned residual and take a symmetric preconditioner on the left: the CG
/// family, MINRES and PCPG (recognised by their solver manager class, since aliases abound; BiCGStab, GMRES, TFQMR
/// need it on the right).
bool takes_left_preconditioner(const SolverManager& solver) {
  const std::string d = solver.description();
  return d.find("CGSolMgr") != std::string::npos || d.find("MinresSolMgr") != std::string::npos ||
         d.find("PCPGSolMgr") != std::string::npos;
}

/// Convert a talus table into `out` (on top of what is there). Where `valid` declares a key as a real, an integer is
/// stored as a real; other integers become int (the type Trilinos reads counts with). With `strict`, a key missing
/// from `valid` is an InputError.
void merge_table(const Table& table, const ParameterList* valid, bool strict, const Params& params,
                 const std::string& key, ParameterList& out) {
  for (const auto& [name, value] : table.entries) {
    const Teuchos::ParameterEntry* spec = valid ? valid->getEntryPtr(name) : nullptr;
    if (strict && valid && !spec) {
      std::vector<std::string> names;
      for (auto it = valid->begin(); it != valid->end(); ++it) names.push_back(valid->name(it));
      params.fail(key, "unknown parameter '" + name + "'" + suggestion(name, names) +
                           "; valid parameters: " + join(names));
    }
    if (const auto* t = std::get_if<std::shared_ptr<Table>>(&value)) {
      const ParameterList* valid_sub = spec && spec->isList() ? &Teuchos::getValue<ParameterList>(*spec) : nullptr;
      merge_table(**t, valid_sub, strict && valid_sub, params, key, out.sublist(name));
    } else if (const auto* d = std::get_if<double>(&value)) {
      out.set(name, *d);
    } else if (const auto* i = std::get_if<long long>(&value)) {
      if (spec && spec->isType<double>())
        out.set(name, static_cast<double>(*i));
      else if (*i >= std::numeric_limits<int>::min() && *i <= std::numeric_limits<int>::max())
        out.set(name, static_cast<int>(*i));
      else
        out.set(name, *i);
    } else if (const auto* b = std::get_if<bool>(&value)) {
      out.set(name, *b);
    } else if (const auto* s = std::get_if<std::string>(&value)) {
      out.set(name, *s);
    } else if (const auto* v = std::get_if<std::vector<double>>(&value)) {
      out.set(name, Teuchos::Array<double>(v->begin(), v->end()));
    }
  }
}

/// The first line of a Trilinos exception message that says something (they start with file:line and a blank line).
std::string trilinos_message(const std::exception& e) {
  std::string text = e.what(), best;
  std::size_t start = 0;
  while (start < text.size()) {
    const std::size_t end = std::min(text.find('\n', start), text.size());
    const std::string line = text.substr(start, end - start);
    start = end + 1;
    if (line.empty() || line.find(".hpp:") != std::string::npos || line.find(".cpp:") != std::string::npos ||
        line.rfind("Throw", 0) == 0)
      continue;
    best = line;
    break;
  }
  return best.empty() ? text : best;
}

/// `base` with the rows' positions as MueLu user data ("Coordinates", kDim columns on `map`): position(i, k) is
/// coordinate k of local row i.
template <class Position>
RCP<ParameterList> with_positions(const ParameterList& base, const RCP<const Map>& map, Position position) {
  const auto coordinates = rcp(new MV(map, kDim));
  const std::size_t rows = map->getNodeNumElements();
  for (int k = 0; k < kDim; ++k) {
    auto c = coordinates->getDataNonConst(static_cast<std::size_t>(k));
    for (std::size_t i = 0; i < rows; ++i) c[i] = position(i, k);
  }
  auto list = rcp(new ParameterList(base));
  list->sublist("user data").set("Coordinates", coordinates);
  return list;
}

}  // namespace

std::shared_ptr<void> tpetra_environment(int& argc, char**& argv) {
  if (Tpetra::isInitialized()) return {};
  return std::make_shared<Tpetra::ScopeGuard>(&argc, &argv);
}

struct BelosSolver::Impl {
  // Configuration.
  std::string solver_name, preconditioner_name;  // as given; preconditioner_name empty for none
  bool use_muelu = false;                         // preconditioner MueLu (else Ifpack2 or none)
  RCP<ParameterList> belos_params, ifpack2_params, muelu_params;
  // over several processes: the list for systems without positions, whose coarsest level is smoothed (null: none)
  RCP<ParameterList> muelu_smoothed_coarse;
  bool repartition = false;  // muelu_params repartitions the coarse levels by the rows' positions
  int coarse_max_size = 0;
  // the current pattern's list when its coarse levels are repartitioned: muelu_params with the rows' positions as
  // user data (made with the pattern; null otherwise)
  RCP<ParameterList> muelu_positioned;
  double tolerance = 0.0;

  // Tpetra objects for the current pattern (built on the first solve).
  RCP<const Teuchos::Comm<int>> comm;
  RCP<SolverManager> solver;
  RCP<const Map> row_map, full_map;
  RCP<const Tpetra::Import<LO, GO, Node>> gather;  // row_map -> full_map (only with several processes)
  RCP<CrsMatrix> matrix;
  RCP<Preconditioner> preconditioner;  // Ifpack2
  RCP<OP> multigrid;                   // MueLu
  RCP<MV> X, B, X_full;
  RCP<Problem> problem;
  std::size_t first_row = 0, value_offset = 0;
  std::vector<std::size_t> value_source;  // Tpetra value slot -> index in SparseSystem::val (empty: in order)

  bool has_pattern = false;
  std::uint64_t pattern_id = 0;
  std::uint64_t values_id = 0;
  std::size_t n = 0, nnz = 0;

  bool has_preconditioner() const { return preconditioner || multigrid; }
  void build(const SparseSystem& A);
  bool values_changed(const SparseSystem& A) const;
  void make_problem();
  void write_values(const SparseSystem& A);
  template <class HostValues>
  void copy_values(const SparseSystem& A, const HostValues& to) const;
};

void BelosSolver::declare(ParamDecl& decl) {
  decl.string("solver", "CG", "Belos solver (Belos::SolverFactory name, case-insensitive): CG, GMRES, MINRES, ...");
  decl.string("preconditioner", "RILUK",
              "Ifpack2 preconditioner (Ifpack2::Factory name): RILUK, ILUT, RELAXATION, CHEBYSHEV, ...; MueLu "
              "(algebraic multigrid); or none");
  decl.real("tolerance", 1e-8, "-", Range::open(0.0, 1.0), "relative residual ||b - A p|| / ||b|| at which Belos stops");
  decl.integer("max_iterations", 2000, Range::closed(1, std::numeric_limits<int>::max()),
               "iterations after which the solve is reported as not converged");
  decl.table("belos", "Belos parameters (Teuchos::ParameterList), on top of the plug-in's defaults");
  decl.table("ifpack2", "Ifpack2 parameters (Teuchos::ParameterList), on top of Ifpack2's defaults");
  decl.table("muelu", "MueLu parameters (Teuchos::ParameterList) for preconditioner MueLu, on top of MueLu's defaults and \"aggregation: drop tol\": 0.05 (fewer CG iterations on the SPH matrices; README)");
}

BelosSolver::BelosSolver(const Params& params) : impl_(std::make_unique<Impl>()) {
  if (!Tpetra::isInitialized())
    throw std::logic_error("belos: Tpetra is not initialised; create the 'tpetra' run environment first");
  Impl& m = *impl_;
  m.tolerance = params.real("tolerance");
  if (!(m.tolerance > 0.0 && m.tolerance < 1.0)) params.fail("tolerance", "must be in (0, 1), got " + sci(m.tolerance));
  const long long max_iterations = params.integer("max_iterations");
  if (max_iterations < 1 || max_iterations > std::numeric_limits<int>::max())
    params.fail("max_iterations", "must be in [1, 2^31), got " + std::to_string(max_iterations));

  // Belos solver: name, defaults, the user's table on top.
  m.solver_name = params.string("solver");
  SolverFactory factory;
  auto available = [&factory](const std::string& name) -> RCP<SolverManager> {
    try {
      if (factory.isSupported(name)) return factory.create(name, Teuchos::null);
    } catch (const std::exception&) {  // a known name whose solver this Trilinos build does not register
    }
    return Teuchos::null;
  };
  const RCP<SolverManager> prototype = available(m.solver_name);  // for the valid parameters
  if (!prototype) {
    std::set<std::string> names;
    for (const std::string& s : factory.supportedSolverNames())
      if (available(s)) names.insert(s);
    params.fail("solver", "unknown or unavailable Belos solver '" + m.solver_name +
                              "'; valid names (case-insensitive): " + join({names.begin(), names.end()}));
  }
  const RCP<const ParameterList> valid = prototype->getValidParameters();
  m.belos_params = rcp(new ParameterList("belos"));
  ParameterList& bp = *m.belos_params;
  bp.set("Convergence Tolerance", m.tolerance);
  bp.set("Maximum Iterations", static_cast<int>(max_iterations));
  for (const char* scaling : {"Implicit Residual Scaling", "Explicit Residual Scaling"})
    if (valid->isParameter(scaling)) bp.set(scaling, std::string("Norm of RHS"));
  if (valid->isParameter("Num Blocks")) bp.set("Num Blocks", 50);  // GMRES: the factory's 300 vectors are a lot
  const Table& belos_table = params.table("belos");
  for (const auto& [belos_key, own_key] : {std::pair{"Convergence Tolerance", "tolerance"},
                                           std::pair{"Maximum Iterations", "max_iterations"}})
    for (const auto& entry : belos_table.entries)
      if (entry.first == belos_key && params.given(own_key))
        params.fail("belos", "'" + entry.first + "' and '" + own_key + "' are both given; give one of them");
  merge_table(belos_table, valid.get(), true, params, "belos", bp);
  m.tolerance = bp.get<double>("Convergence Tolerance");
  if (!(m.tolerance > 0.0 && m.tolerance < 1.0))
    params.fail("belos", "'Convergence Tolerance' must be in (0, 1), got " + sci(m.tolerance));
  try {
    m.solver = factory.create(m.solver_name, m.belos_params);
  } catch (const std::exception& e) {
    params.fail("belos", "Belos rejects the parameters: " + trilinos_message(e));
  }

  // Ifpack2 preconditioner: name, then the user's table on a preconditioner without a matrix (the types are checked
  // now; Ifpack2 itself rejects unknown keys only for some preconditioners, e.g. RELAXATION).
  const std::string prec = params.string("preconditioner");
  if (upper(prec) != "MUELU" && !params.table("muelu").entries.empty())
    params.fail("muelu", "given, but the preconditioner is " + prec + ", not MueLu");
  m.comm = Tpetra::getDefaultComm();
  if (upper(prec) == "MUELU") {
    if (!params.table("ifpack2").entries.empty())
      params.fail("ifpack2", "given, but the preconditioner is MueLu (MueLu's smoothers take their Ifpack2 "
                             "parameters in the muelu table, e.g. \"smoother: params\")");
    m.preconditioner_name = prec;
    m.use_muelu = true;
    m.muelu_params = rcp(new ParameterList("muelu"));
    // Quiet unless the scene asks: MueLu's default verbosity prints the hierarchy at every set-up.
    m.muelu_params->set("verbosity", std::string("none"));
    // Aggregation drops the couplings weaker than 0.05 of the diagonal's scale (MueLu's default 0: none): on the dam
    // break's pressure matrices CG then needs 6.0 instead of 9.9 iterations at 8k particles and 7.8 instead of 15.0
    // at 524k, with the cheaper hierarchy (README, "MueLu vs RILUK").
    m.muelu_params->set("aggregation: drop tol", 0.05);
    merge_table(params.table("muelu"), &muelu::valid_parameters(), false, params, "muelu", *m.muelu_params);
    // Over several processes, Debian's 13.2 Amesos2 KLU2 returns a wrong solution for a matrix on a communicator of
    // more than one process, even when one process holds all the rows (with "max levels": 1 CG stalls at a relative
    // residual of 0.25 on 2 processes; docs/distributed.md). MueLu's repartitioning moves the coarse levels to fewer
    // processes and, below "coarse: max size" rows, to one process on a communicator of its own, where KLU2 solves
    // correctly: Zoltan2 partitions the rows' positions (SparseSystem::coordinates) at each level that has fewer than
    // "repartition: min rows per proc" rows per process, set to "coarse: max size" so that the coarsest level ends on
    // one process. A system without positions (a replicated system, or one no larger than a coarse level) smooths
    // its coarsest level instead, capped at 100 rows: with a smoothed coarse level of MueLu's default 2000 rows CG
    // needs 38 iterations per pressure solve on the flagship collapse over 2 processes (6 on one); with 100, 7.2.
    // Either way only when the scene names no coarse solver.
    if (m.comm->getSize() > 1 && !m.muelu_params->isParameter("coarse: type")) {
      m.muelu_smoothed_coarse = rcp(new ParameterList(*m.muelu_params));
      m.muelu_smoothed_coarse->set("coarse: type", std::string("RELAXATION"));
      if (!m.muelu_params->isParameter("coarse: max size")) m.muelu_smoothed_coarse->set("coarse: max size", 100);
      ParameterList& r = *m.muelu_params;
      m.coarse_max_size = r.isParameter("coarse: max size") ? r.get<int>("coarse: max size")
                                                           : muelu::valid_parameters().get<int>("coarse: max size");
      if (!r.isParameter("repartition: enable")) r.set("repartition: enable", true);
      if (!r.isParameter("repartition: partitioner")) r.set("repartition: partitioner", std::string("zoltan2"));
      if (!r.isParameter("repartition: start level")) r.set("repartition: start level", 1);
      if (!r.isParameter("repartition: min rows per proc")) r.set("repartition: min rows per proc", m.coarse_max_size);
      m.repartition = r.get<bool>("repartition: enable");
    }
    // MueLu checks its list (unknown keys, wrong types, with a did-you-mean) when it builds a hierarchy: build one on
    // a small 1D Laplacian now, so that a wrong table is an InputError of the scene and not a failed first solve.
    const LO probe_n = 16;
    const RCP<const Map> probe_map = rcp(new Map(static_cast<Tpetra::global_size_t>(probe_n * m.comm->getSize()),
                                                 GO(0), m.comm));
    const RCP<CrsMatrix> probe = rcp(new CrsMatrix(probe_map, 3));
    const GO g0 = probe_map->getMinGlobalIndex(), g1 = probe_map->getMaxGlobalIndex();
    const GO gmax = probe_map->getMaxAllGlobalIndex();
    for (GO g = g0; g <= g1; ++g) {
      std::vector<GO> cols{g};
      std::vector<double> vals{2.0};
      if (g > 0) cols.push_back(g - 1), vals.push_back(-1.0);
      if (g < gmax) cols.push_back(g + 1), vals.push_back(-1.0);
      probe->insertGlobalValues(g, Teuchos::ArrayView<const GO>(cols), Teuchos::ArrayView<const double>(vals));
    }
    probe->fillComplete();
    // with positions on a line where the list repartitions, as a distributed system passes them
    const RCP<ParameterList> probe_params =
        m.repartition ? with_positions(*m.muelu_params, probe_map,
                                       [&](std::size_t i, int k) { return k == 0 ? static_cast<double>(g0) + i : 0.0; })
                      : m.muelu_params;
    try {
      muelu::create(probe, *probe_params);
    } catch (const std::exception& e) {
      params.fail("muelu", "MueLu rejects the parameters: " + trilinos_message(e));
    }
  } else if (upper(prec) != "NONE") {
    if (!Ifpack2::Factory::isSupported<CrsMatrix>(prec)) {
      std::vector<std::string> names;
      for (const char* s : {"RILUK", "ILUT", "RELAXATION", "CHEBYSHEV", "DIAGONAL", "RBILUK", "FAST_IC", "FAST_ILU",
                            "BLOCK_RELAXATION", "TRIDI_RELAXATION", "BANDED_RELAXATION", "SCHWARZ", "DENSE",
                            "IDENTITY"})
        if (Ifpack2::Factory::isSupported<CrsMatrix>(s)) names.emplace_back(s);
      names.emplace_back("MueLu");
      names.emplace_back("none");
      params.fail("preconditioner", "unknown Ifpack2 preconditioner '" + prec +
                                        "'; valid names (case-insensitive): " + join(names));
    }
    m.preconditioner_name = prec;
    ParameterList all_ifpack2;
    Ifpack2::getValidParameters(all_ifpack2);
    m.ifpack2_params = rcp(new ParameterList("ifpack2"));
    merge_table(params.table("ifpack2"), &all_ifpack2, false, params, "ifpack2", *m.ifpack2_params);
    // RILUK: Kokkos Kernels' spiluk unless the scene says otherwise. Same factors (the dam break's diagnostics are
    // bit for bit those of "Serial"), a third of the set-up time (36 -> 12 ms per step at 8k particles on two
    // threads, docs/performance.md).
    if (upper(prec) == "RILUK" && !m.ifpack2_params->isParameter("fact: type"))
      m.ifpack2_params->set("fact: type", std::string("KSPILUK"));
    try {
      Ifpack2::Factory::create<RowMatrix>(prec, Teuchos::null)->setParameters(*m.ifpack2_params);
    } catch (const std::exception& e) {
      params.fail("ifpack2", "Ifpack2 " + prec + " rejects the parameters: " + trilinos_message(e));
    }
  } else if (!params.table("ifpack2").entries.empty()) {
    params.fail("ifpack2", "given, but the preconditioner is none");
  }
}

BelosSolver::~BelosSolver() = default;

// A new pattern: the Tpetra matrix of this process's rows, built from local arrays (column indices sorted by local
// index, as Tpetra requires), a new preconditioner and linear problem. This process's rows are a contiguous block of
// global rows in both multi-process cases: a replicated system (every process has all of it, rows split in blocks;
// a column's global index is its index) and a distributed one (SparseSystem::global: the rows are the owned
// particles, numbered process by process; a column's global index is global[c]). Its columns are those rows, in
// order, then the other columns they touch, sorted.
void BelosSolver::Impl::build(const SparseSystem& A) {
  const bool distributed = A.distributed();
  if (distributed) {
    row_map = rcp(new Map(Teuchos::OrdinalTraits<Tpetra::global_size_t>::invalid(), A.owned, GO(0), comm));
    X = rcp(new MV(row_map, 1));
    B = rcp(new MV(row_map, 1));
    gather = Teuchos::null;
    X_full = Teuchos::null;
  } else if (const auto global_n = static_cast<Tpetra::global_size_t>(A.n);
             !row_map || row_map->getGlobalNumElements() != global_n) {
    row_map = rcp(new Map(global_n, GO(0), comm));  // contiguous blocks of rows
    X = rcp(new MV(row_map, 1));
    B = rcp(new MV(row_map, 1));
    if (comm->getSize() > 1) {
      full_map = rcp(new Map(global_n, GO(0), comm, Tpetra::LocallyReplicated));
      gather = rcp(new Tpetra::Import<LO, GO, Node>(row_map, full_map));
      X_full = rcp(new MV(full_map, 1));
    }
  }
  const auto rows = static_cast<std::size_t>(row_map->getNodeNumElements());
  first_row = rows && !distributed ? static_cast<std::size_t>(row_map->getMinGlobalIndex()) : 0;  // local row 0
  const GO first_gid = rows ? row_map->getMinGlobalIndex() : GO(0);
  value_offset = static_cast<std::size_t>(A.row_ptr[first_row]);
  const std::size_t local_nnz = static_cast<std::size_t>(A.row_ptr[first_row + rows]) - value_offset;

  using RowPtr = CrsMatrix::local_graph_device_type::row_map_type::non_const_type;
  using Entries = CrsMatrix::local_graph_device_type::entries_type::non_const_type;
  using Values = CrsMatrix::local_matrix_device_type::values_type;
  RowPtr row_ptr(Kokkos::ViewAllocateWithoutInitializing("row_ptr"), rows + 1);
  Entries entries(Kokkos::ViewAllocateWithoutInitializing("entries"), local_nnz);
  Values values(Kokkos::ViewAllocateWithoutInitializing("values"), local_nnz);
  auto h_row_ptr = Kokkos::create_mirror_view(row_ptr);
  auto h_entries = Kokkos::create_mirror_view(entries);
  for (std::size_t i = 0; i <= rows; ++i) h_row_ptr(i) = static_cast<std::size_t>(A.row_ptr[first_row + i]) - value_offset;

  RCP<const Map> col_map;
  value_source.clear();
  if (comm->getSize() == 1) {
    col_map = row_map;  // local column index = global index, already sorted
    for (std::size_t k = 0; k < local_nnz; ++k) h_entries(k) = static_cast<LO>(A.col[value_offset + k]);
  } else {
    auto gid = [&](std::size_t k) -> GO {  // the global column of value slot k
      const auto c = static_cast<std::size_t>(A.col[k]);
      return distributed ? static_cast<GO>(A.global[c]) : static_cast<GO>(c);
    };
    const GO end_gid = first_gid + static_cast<GO>(rows);
    std::vector<GO> remote;
    for (std::size_t k = value_offset; k < value_offset + local_nnz; ++k)
      if (const GO g = gid(k); g < first_gid || g >= end_gid) remote.push_back(g);
    std::sort(remote.begin(), remote.end());
    remote.erase(std::unique(remote.begin(), remote.end()), remote.end());
    std::vector<GO> gids(rows);
    std::iota(gids.begin(), gids.end(), first_gid);
    gids.insert(gids.end(), remote.begin(), remote.end());
    col_map = rcp(new Map(Teuchos::OrdinalTraits<Tpetra::global_size_t>::invalid(), Teuchos::ArrayView<const GO>(gids),
                          GO(0), comm));
    auto local_index = [&](GO g) -> LO {
      if (g >= first_gid && g < end_gid) return static_cast<LO>(g - first_gid);
      const auto it = std::lower_bound(remote.begin(), remote.end(), g);
      return static_cast<LO>(rows + static_cast<std::size_t>(it - remote.begin()));
    };
    value_source.resize(local_nnz);
    std::vector<std::pair<LO, std::size_t>> row;
    for (std::size_t i = 0; i < rows; ++i) {
      row.clear();
      for (std::size_t k = h_row_ptr(i); k < h_row_ptr(i + 1); ++k)
        row.emplace_back(local_index(gid(value_offset + k)), value_offset + k);
      std::sort(row.begin(), row.end());
      for (std::size_t k = 0; k < row.size(); ++k) {
        h_entries(h_row_ptr(i) + k) = row[k].first;
        value_source[h_row_ptr(i) + k] = row[k].second;
      }
    }
  }
  auto h_values = Kokkos::create_mirror_view(values);
  copy_values(A, h_values);
  Kokkos::deep_copy(row_ptr, h_row_ptr);
  Kokkos::deep_copy(entries, h_entries);
  Kokkos::deep_copy(values, h_values);
  matrix = rcp(new CrsMatrix(row_map, col_map, row_ptr, entries, values));
  matrix->expertStaticFillComplete(row_map, row_map);
  muelu_positioned = Teuchos::null;
  if (repartition && A.coordinates.size() == A.n * kDim &&
      row_map->getGlobalNumElements() > static_cast<Tpetra::global_size_t>(coarse_max_size))
    muelu_positioned = with_positions(*muelu_params, row_map, [&](std::size_t i, int k) {
      return A.coordinates[(first_row + i) * kDim + static_cast<std::size_t>(k)];
    });
  make_problem();
}

// The linear problem of the new matrix and its preconditioner (MueLu: symbolic and numeric set-up in one; Ifpack2:
// initialize, compute() follows).
void BelosSolver::Impl::make_problem() {
  problem = rcp(new Problem(matrix, X, B));
  preconditioner = Teuchos::null;
  multigrid = Teuchos::null;
  RCP<OP> prec;
  if (use_muelu) {
    const ParameterList& list = muelu_positioned ? *muelu_positioned
                                : muelu_smoothed_coarse ? *muelu_smoothed_coarse
                                                        : *muelu_params;
    multigrid = muelu::create(matrix, list);
    prec = multigrid;
  } else if (!preconditioner_name.empty()) {
    preconditioner = Ifpack2::Factory::create<RowMatrix>(preconditioner_name, matrix);
    preconditioner->setParameters(*ifpack2_params);
    preconditioner->initialize();
    prec = preconditioner;
  }
  if (prec) {
    if (takes_left_preconditioner(*solver))
      problem->setLeftPrec(prec);
    else
      problem->setRightPrec(prec);
  }
  solver->setProblem(problem);
}

template <class HostValues>
void BelosSolver::Impl::copy_values(const SparseSystem& A, const HostValues& to) const {
  const std::size_t count = to.extent(0);
  if (value_source.empty())
    for (std::size_t k = 0; k < count; ++k) to(k) = A.val[value_offset + k];
  else
    for (std::size_t k = 0; k < count; ++k) to(k) = A.val[value_source[k]];
}

// Same pattern: write the values of this process's rows into the fill-complete local matrix, in place (0.1 ms at
// N = 8192, ~10x cheaper than resumeFill + replaceLocalValues + fillComplete). On the Serial node the host mirror is
// the matrix's own memory; on a GPU node the deep_copy would move it, but the matrix's host copy would go stale.
void BelosSolver::Impl::write_values(const SparseSystem& A) {
  auto values = matrix->getLocalMatrixDevice().values;
  auto h_values = Kokkos::create_mirror_view(values);
  copy_values(A, h_values);
  Kokkos::deep_copy(values, h_values);
}

/// New values for the current pattern; a distributed system asks every process (the preconditioner's update is
/// collective, and a process whose rows did not change would otherwise skip it alone).
bool BelosSolver::Impl::values_changed(const SparseSystem& A) const {
  bool changed = A.values_id == 0 || A.values_id != values_id;
  if (A.distributed()) {
    const int local = changed ? 1 : 0;
    int any = 0;
    Teuchos::reduceAll(*comm, Teuchos::REDUCE_MAX, 1, &local, &any);
    changed = any != 0;
  }
  return changed;
}

SolveStats BelosSolver::solve(const SparseSystem& A, std::span<const Real> b, std::span<Real> x) {
  Impl& m = *impl_;
  if (b.size() != A.n || x.size() != A.n || A.row_ptr.size() != A.n + 1)
    throw std::invalid_argument("belos solver: the sizes of A, b and x differ");
  SolveStats stats;
  // the norm of this process's rows (all of b on one process or with a replicated system), summed over processes for
  // a distributed one, so that every process takes the same branch
  const std::size_t own = A.distributed() ? A.owned : A.n;
  double b_norm2 = std::inner_product(b.begin(), b.begin() + static_cast<std::ptrdiff_t>(own), b.begin(), 0.0);
  if (A.distributed()) {
    const double local = b_norm2;
    Teuchos::reduceAll(*m.comm, Teuchos::REDUCE_SUM, 1, &local, &b_norm2);
  }
  const double b_norm = std::sqrt(b_norm2);
  if ((A.n == 0 && !A.distributed()) || b_norm == 0.0) {
    std::fill(x.begin(), x.end(), 0.0);
    stats.converged = true;
    return stats;
  }

  const auto t0 = std::chrono::steady_clock::now();
  bool new_pattern = !m.has_pattern || A.pattern_id != m.pattern_id || A.n != m.n || A.val.size() != m.nnz;
  if (A.distributed()) {  // every process builds (collectively) or none does
    const int local = new_pattern ? 1 : 0;
    int any = 0;
    Teuchos::reduceAll(*m.comm, Teuchos::REDUCE_MAX, 1, &local, &any);
    new_pattern = any != 0;
  }
  try {
    if (new_pattern) {
      m.has_pattern = false;
      m.build(A);
      m.has_pattern = true;
      m.pattern_id = A.pattern_id;
      m.n = A.n;
      m.nnz = A.val.size();
      if (m.preconditioner) m.preconditioner->compute();
    } else if (m.values_changed(A)) {
      m.write_values(A);
      if (m.preconditioner) m.preconditioner->compute();
      // MueLu's update keeps what the muelu table's "reuse: type" says. A hierarchy whose coarse levels were moved to
      // fewer processes is built anew instead: Debian's 13.2 update of it deadlocks after some steps (one process
      // has left the update while another still builds a repartitioned level; docs/distributed.md).
      if (m.multigrid && m.muelu_positioned)
        m.make_problem();
      else if (m.multigrid)
        muelu::reuse(m.matrix, *m.multigrid);
    }  // else: same pattern and values, matrix and preconditioner are current
    m.values_id = A.values_id;
  } catch (const std::runtime_error& e) {  // Ifpack2 reports a failed factorisation (zero pivot, ...) this way
    stats.setup_seconds = seconds_since(t0);
    stats.message = "belos: set-up failed (" +
                    (m.preconditioner_name.empty() ? "matrix" : m.preconditioner_name + " preconditioner") +
                    "): " + trilinos_message(e);
    return stats;
  }
  stats.setup_seconds = seconds_since(t0);

  const auto t1 = std::chrono::steady_clock::now();
  const std::size_t rows = m.row_map->getNodeNumElements();
  {
    auto xv = m.X->getDataNonConst(0);
    auto bv = m.B->getDataNonConst(0);
    for (std::size_t i = 0; i < rows; ++i) {
      xv[i] = x[m.first_row + i];
      bv[i] = b[m.first_row + i];
    }
  }
  Belos::ReturnType result = Belos::Unconverged;
  try {
    m.problem->setProblem();  // new initial guess and right-hand side
    result = m.solver->solve();
    stats.iterations = m.solver->getNumIters();
    stats.residual = m.solver->achievedTol();
  } catch (const Belos::BelosError& e) {  // a breakdown, e.g. CG on an indefinite matrix
    stats.message = "belos " + m.solver_name + ": " + trilinos_message(e);
  }
  if (A.distributed()) {
    auto xv = m.X->getData(0);
    std::copy(xv.begin(), xv.end(), x.begin());
  } else if (m.gather) {
    m.X_full->doImport(*m.X, *m.gather, Tpetra::INSERT);
    auto xv = m.X_full->getData(0);
    std::copy(xv.begin(), xv.end(), x.begin());
  } else {
    auto xv = m.X->getData(0);
    std::copy(xv.begin(), xv.end(), x.begin());
  }
  stats.solve_seconds = seconds_since(t1);
  stats.converged = result == Belos::Converged && stats.message.empty();
  if (!stats.converged && stats.message.empty())
    stats.message = "belos " + m.solver_name + " (" + (m.has_preconditioner() ? m.preconditioner_name : "none") +
                    "): not converged after " + std::to_string(stats.iterations) + " iterations, relative residual " +
                    sci(stats.residual) + " (tolerance " + sci(m.tolerance) + ")";
  return stats;
}

}  // namespace talus::solver

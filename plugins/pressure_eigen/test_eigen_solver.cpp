#include <gtest/gtest.h>

#include "eigen_solver.hpp"
#include "sph_test_system.hpp"
#include "talus/plugin.hpp"

#include <omp.h>

extern "C" const talus::PluginInfo* talus_plugin_info();

namespace talus::solver {
namespace {

using ppe_test::Lattice;
using ppe_test::make_params;
using ppe_test::relative_residual;

class EigenSolverTest : public ::testing::TestWithParam<std::string> {
 protected:
  // "modified_ic0_blocks3": MIC(0) in the renumbered three-block order
  Params params(std::vector<std::pair<std::string, Value>> overrides = {}) const {
    const std::string name = GetParam();
    const auto cut = name.find("_blocks");
    overrides.emplace_back("preconditioner", name.substr(0, cut));
    if (cut != std::string::npos) overrides.emplace_back("blocks", std::stoll(name.substr(cut + 7)));
    return make_params<EigenSolver>(overrides);
  }
};

TEST_P(EigenSolverTest, ReachesTheToleranceInTheTrueResidual) {
  const SparseSystem A = ppe_test::sph_pressure_system({});
  const std::vector<double> b = ppe_test::random_rhs(A);
  std::vector<double> x(A.n, 0.0);
  EigenSolver solver(params());
  const SolveStats s = solver.solve(A, b, x);
  EXPECT_TRUE(s.converged) << s.message;
  EXPECT_GT(s.iterations, 1);
  EXPECT_LE(s.residual, 1e-8);
  EXPECT_LE(relative_residual(A, b, x), 1e-8);
  EXPECT_TRUE(s.message.empty());
}

TEST_P(EigenSolverTest, WarmStartFromTheExactSolutionNeedsAtMostOneIteration) {
  const SparseSystem A = ppe_test::sph_pressure_system({});
  const std::vector<double> b = ppe_test::random_rhs(A);
  std::vector<double> x = ppe_test::direct_solution(A, b);
  ASSERT_LT(relative_residual(A, b, x), 1e-12);
  EigenSolver solver(params());
  const SolveStats s = solver.solve(A, b, x);
  EXPECT_TRUE(s.converged) << s.message;
  EXPECT_LE(s.iterations, 1);
  EXPECT_LE(relative_residual(A, b, x), 1e-8);
}

TEST_P(EigenSolverTest, ValuesOnlyChangeWithTheSamePatternIsSolvedForTheNewValues) {
  const SparseSystem A1 = ppe_test::sph_pressure_system({});
  const SparseSystem A2 = ppe_test::sph_pressure_system({.jitter = 0.05});
  ASSERT_EQ(A1.row_ptr, A2.row_ptr);
  ASSERT_EQ(A1.col, A2.col);
  ASSERT_NE(A1.val, A2.val);
  const std::vector<double> b = ppe_test::random_rhs(A1);
  EigenSolver solver(params());
  std::vector<double> x1(A1.n, 0.0);
  ASSERT_TRUE(solver.solve(A1, b, x1).converged);
  std::vector<double> x2 = x1;  // warm start, as in a time step
  const SolveStats s = solver.solve(A2, b, x2);
  EXPECT_TRUE(s.converged) << s.message;
  EXPECT_LE(relative_residual(A2, b, x2), 1e-8);
  EXPECT_GT(relative_residual(A1, b, x2), 1e-6) << "the solve used the old values";
}

TEST_P(EigenSolverTest, PatternChangeIsSolvedForTheNewPattern) {
  EigenSolver solver(params());
  const SparseSystem A1 = ppe_test::sph_pressure_system({.pattern_id = 1});
  const std::vector<double> b1 = ppe_test::random_rhs(A1);
  std::vector<double> x(A1.n, 0.0);
  ASSERT_TRUE(solver.solve(A1, b1, x).converged);

  // Same size, more neighbours (h = 1.5 dx reaches the (2, 2) and (3, 0) lattice neighbours).
  const SparseSystem A2 = ppe_test::sph_pressure_system({.h_over_dx = 1.5, .pattern_id = 2});
  ASSERT_EQ(A2.n, A1.n);
  ASSERT_GT(A2.col.size(), A1.col.size());
  SolveStats s = solver.solve(A2, b1, x);
  EXPECT_TRUE(s.converged) << s.message;
  EXPECT_LE(relative_residual(A2, b1, x), 1e-8);

  // Different size.
  const SparseSystem A3 = ppe_test::sph_pressure_system({.ny = 24, .pattern_id = 3});
  const std::vector<double> b3 = ppe_test::random_rhs(A3);
  std::vector<double> x3(A3.n, 0.0);
  s = solver.solve(A3, b3, x3);
  EXPECT_TRUE(s.converged) << s.message;
  EXPECT_LE(relative_residual(A3, b3, x3), 1e-8);
}

TEST_P(EigenSolverTest, StaleFactorOfTheSameRowsStillReachesTheToleranceForNewValuesAndPattern) {
  EigenSolver solver(params({{"refactor_interval", 10LL}}));
  SparseSystem A1 = ppe_test::sph_pressure_system({.pattern_id = 1});
  A1.ordering_id = 7;
  const std::vector<double> b = ppe_test::random_rhs(A1);
  std::vector<double> x(A1.n, 0.0);
  ASSERT_TRUE(solver.solve(A1, b, x).converged);
  // new values, then a new pattern of the same rows (ordering_id unchanged): the factor of A1 may be kept, the
  // answer must be the solution of the new matrix all the same
  SparseSystem A2 = ppe_test::sph_pressure_system({.jitter = 0.05, .pattern_id = 1});
  A2.ordering_id = 7;
  A2.values_id = 2;
  std::vector<double> x2 = x;
  SolveStats s = solver.solve(A2, b, x2);
  EXPECT_TRUE(s.converged) << s.message;
  EXPECT_LE(relative_residual(A2, b, x2), 1e-8);
  EXPECT_GT(relative_residual(A1, b, x2), 1e-6) << "the solve used the old values";
  SparseSystem A3 = ppe_test::sph_pressure_system({.h_over_dx = 1.5, .pattern_id = 2});
  A3.ordering_id = 7;
  std::vector<double> x3 = x2;
  s = solver.solve(A3, b, x3);
  EXPECT_TRUE(s.converged) << s.message;
  EXPECT_LE(relative_residual(A3, b, x3), 1e-8);
}

TEST_P(EigenSolverTest, TooFewIterationsReportNonConvergence) {
  const SparseSystem A = ppe_test::sph_pressure_system({});
  const std::vector<double> b = ppe_test::random_rhs(A);
  std::vector<double> x(A.n, 0.0);
  EigenSolver solver(params({{"max_iterations", 2LL}}));
  SolveStats s;
  ASSERT_NO_THROW(s = solver.solve(A, b, x));
  EXPECT_FALSE(s.converged);
  EXPECT_EQ(s.iterations, 2);
  EXPECT_GT(s.residual, 1e-8);
  EXPECT_NE(s.message.find("tolerance"), std::string::npos) << s.message;
}

TEST_P(EigenSolverTest, ZeroRightHandSideGivesZero) {
  const SparseSystem A = ppe_test::sph_pressure_system({.ny = 8});
  const std::vector<double> b(A.n, 0.0);
  std::vector<double> x(A.n, 1.0);
  EigenSolver solver(params());
  const SolveStats s = solver.solve(A, b, x);
  EXPECT_TRUE(s.converged);
  for (double v : x) EXPECT_EQ(v, 0.0);
}

TEST_P(EigenSolverTest, SeveralRightHandSidesAreEachSolvedToTheTolerance) {
  const SparseSystem A = ppe_test::sph_pressure_system({});
  const std::vector<double> b1 = ppe_test::random_rhs(A);
  std::vector<double> b2(b1.rbegin(), b1.rend());
  std::vector<double> x1(A.n, 0.0), x2(A.n, 0.0);
  EigenSolver solver(params());
  const std::span<const Real> bs[2] = {b1, b2};
  const std::span<Real> xs[2] = {x1, x2};
  const std::vector<SolveStats> s = solver.solve_multiple(A, bs, xs);
  ASSERT_EQ(s.size(), 2u);
  for (const SolveStats& one : s) EXPECT_TRUE(one.converged) << one.message;
  EXPECT_LE(relative_residual(A, b1, x1), 1e-8);
  EXPECT_LE(relative_residual(A, b2, x2), 1e-8);
  // the same answer as one solve at a time (same preconditioner, same start): to the tolerance
  std::vector<double> y2(A.n, 0.0);
  EigenSolver single(params());
  ASSERT_TRUE(single.solve(A, b2, y2).converged);
  double diff = 0.0, norm = 0.0;
  for (std::size_t i = 0; i < A.n; ++i) diff = std::max(diff, std::abs(y2[i] - x2[i])), norm = std::max(norm, std::abs(y2[i]));
  EXPECT_LE(diff, 1e-6 * norm);
}

INSTANTIATE_TEST_SUITE_P(Preconditioners, EigenSolverTest,
                         ::testing::Values("incomplete_cholesky", "modified_ic0", "modified_ic0_blocks3", "diagonal"));

TEST(EigenSolver, BlockOrderKeepsTheModifiedFactorsAdvantageOverIc0) {
  // The block order renumbers the rows and drops nothing. Dropping the couplings across the cuts instead (block
  // Jacobi) costs MIC(0) its low-frequency property (measured on the dam break: 35 iterations, those of IC(0),
  // against 22); the renumbered factor must stay clearly below plain IC(0) in natural order.
  const SparseSystem A = ppe_test::sph_pressure_system({.ny = 48});
  const std::vector<double> b = ppe_test::random_rhs(A);
  const auto iterations = [&](double omega, long long blocks) {
    std::vector<double> x(A.n, 0.0);
    EigenSolver solver(make_params<EigenSolver>(
        {{"preconditioner", std::string("modified_ic0")}, {"relaxation", omega}, {"blocks", blocks}}));
    const SolveStats s = solver.solve(A, b, x);
    EXPECT_TRUE(s.converged) << s.message;
    EXPECT_LE(relative_residual(A, b, x), 1e-8);
    return s.iterations;
  };
  const int ic0 = iterations(0.0, 1), mic = iterations(0.95, 1);
  // (on this 48-row lattice: IC(0) 44, MIC(0) 27, two blocks 37, three 40, four 44 -- the separators are a large
  // share of so small a system, and orderings away from the natural one cost IC-type factors iterations; Duff &
  // Meurant, BIT 29 (1989) 635-657)
  for (long long blocks : {2LL, 3LL}) {
    const int its = iterations(0.95, blocks);
    EXPECT_LT(its, ic0) << blocks << " blocks: " << its << " iterations; IC(0) " << ic0 << ", MIC(0) " << mic;
  }
}

TEST(EigenSolver, BlockOrderGivesTheSameBitsOnAnyNumberOfThreads) {
  // blocks fixes the preconditioner; the threads only share its independent parts out
  const SparseSystem A = ppe_test::sph_pressure_system({.ny = 32, .jitter = 0.05});
  const std::vector<double> b = ppe_test::random_rhs(A);
  const int saved = omp_get_max_threads();
  std::vector<double> x[2];
  for (int t = 0; t < 2; ++t) {
    omp_set_num_threads(t + 1);
    x[t].assign(A.n, 0.0);
    EigenSolver solver(make_params<EigenSolver>({{"blocks", 2LL}}));
    ASSERT_TRUE(solver.solve(A, b, x[t]).converged);
  }
  omp_set_num_threads(saved);
  EXPECT_EQ(x[0], x[1]);
}

TEST(EigenSolver, BlocksNeedTheModifiedFactor) {
  try {
    EigenSolver solver(make_params<EigenSolver>({{"preconditioner", std::string("diagonal")}, {"blocks", 2LL}}));
    FAIL() << "no error for blocks with the diagonal preconditioner";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("blocks"), std::string::npos) << e.what();
  }
}

TEST(EigenSolver, DefaultsAreModifiedIc0At1e8) {
  ParamDecl decl;
  EigenSolver::declare(decl);
  ASSERT_NE(decl.find("preconditioner"), nullptr);
  EXPECT_EQ(std::get<std::string>(decl.find("preconditioner")->default_value), "modified_ic0");
  EXPECT_EQ(std::get<double>(decl.find("tolerance")->default_value), 1e-8);
}

TEST(EigenSolver, InvalidParametersAreInputErrors) {
  EXPECT_THROW(EigenSolver(make_params<EigenSolver>({{"tolerance", -1e-8}})), InputError);
  EXPECT_THROW(EigenSolver(make_params<EigenSolver>({{"max_iterations", 0LL}})), InputError);
  EXPECT_THROW(EigenSolver(make_params<EigenSolver>({{"relaxation", 1.5}})), InputError);
  try {
    EigenSolver solver(make_params<EigenSolver>({{"preconditioner", std::string("amd")}}));
    FAIL() << "no error for an unknown preconditioner";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("modified_ic0, incomplete_cholesky, diagonal"), std::string::npos) << e.what();
  }
}

TEST(EigenSolver, ModifiedIc0WithFullRelaxationStillConverges) {
  // omega = 1 (row sums preserved) can meet a non-positive pivot; then the factorisation falls back to IC(0)
  const SparseSystem A = ppe_test::sph_pressure_system({.jitter = 0.05});
  const std::vector<double> b = ppe_test::random_rhs(A);
  std::vector<double> x(A.n, 0.0);
  EigenSolver solver(make_params<EigenSolver>({{"preconditioner", std::string("modified_ic0")}, {"relaxation", 1.0}}));
  const SolveStats s = solver.solve(A, b, x);
  EXPECT_TRUE(s.converged) << s.message;
  EXPECT_LE(relative_residual(A, b, x), 1e-8);
}

TEST(EigenSolver, ModifiedIc0NeedsFewerIterationsThanIc0OnAnSphPressureMatrix) {
  // Gustafsson's argument: for a Laplacian-like M-matrix the relaxed factor removes the low-frequency error IC(0)
  // leaves, so omega = 0.95 must need fewer CG iterations than omega = 0 (plain IC(0)) on the same system
  const SparseSystem A = ppe_test::sph_pressure_system({.ny = 48});
  const std::vector<double> b = ppe_test::random_rhs(A);
  int its[2] = {0, 0};
  for (int k = 0; k < 2; ++k) {
    std::vector<double> x(A.n, 0.0);
    EigenSolver solver(make_params<EigenSolver>(
        {{"preconditioner", std::string("modified_ic0")}, {"relaxation", k == 0 ? 0.0 : 0.95}}));
    const SolveStats s = solver.solve(A, b, x);
    ASSERT_TRUE(s.converged) << s.message;
    its[k] = s.iterations;
  }
  EXPECT_LT(its[1], its[0]) << "IC(0) " << its[0] << " iterations, MIC(0.95) " << its[1];
}

TEST(EigenSolver, PluginRegistersTheModule) {
  const PluginInfo* info = talus_plugin_info();
  ASSERT_NE(info, nullptr);
  EXPECT_STREQ(info->name, "eigen");
  Registry registry;
  info->register_modules(registry);
  auto solver = registry.create<PressureSolver>("eigen", make_params<EigenSolver>());
  ASSERT_NE(solver, nullptr);
  EXPECT_EQ(solver->name(), "eigen");
  const SparseSystem A = ppe_test::sph_pressure_system({.ny = 16});
  const std::vector<double> b = ppe_test::random_rhs(A);
  std::vector<double> x(A.n, 0.0);
  EXPECT_TRUE(solver->solve(A, b, x).converged);
}

}  // namespace
}  // namespace talus::solver

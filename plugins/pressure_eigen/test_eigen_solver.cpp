#include <gtest/gtest.h>

#include "eigen_solver.hpp"
#include "sph_test_system.hpp"
#include "talus/plugin.hpp"

extern "C" const talus::PluginInfo* talus_plugin_info();

namespace talus::solver {
namespace {

using ppe_test::Lattice;
using ppe_test::make_params;
using ppe_test::relative_residual;

class EigenSolverTest : public ::testing::TestWithParam<std::string> {
 protected:
  Params params(std::vector<std::pair<std::string, Value>> overrides = {}) const {
    overrides.emplace_back("preconditioner", GetParam());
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

INSTANTIATE_TEST_SUITE_P(Preconditioners, EigenSolverTest, ::testing::Values("incomplete_cholesky", "diagonal"));

TEST(EigenSolver, DefaultsAreIncompleteCholeskyAt1e8) {
  ParamDecl decl;
  EigenSolver::declare(decl);
  ASSERT_NE(decl.find("preconditioner"), nullptr);
  EXPECT_EQ(std::get<std::string>(decl.find("preconditioner")->default_value), "incomplete_cholesky");
  EXPECT_EQ(std::get<double>(decl.find("tolerance")->default_value), 1e-8);
}

TEST(EigenSolver, InvalidParametersAreInputErrors) {
  EXPECT_THROW(EigenSolver(make_params<EigenSolver>({{"tolerance", -1e-8}})), InputError);
  EXPECT_THROW(EigenSolver(make_params<EigenSolver>({{"max_iterations", 0LL}})), InputError);
  try {
    EigenSolver solver(make_params<EigenSolver>({{"preconditioner", std::string("amd")}}));
    FAIL() << "no error for an unknown preconditioner";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("incomplete_cholesky, diagonal"), std::string::npos) << e.what();
  }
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

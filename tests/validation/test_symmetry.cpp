// Symmetric collapse run as a half domain (column_collapse, release: symmetric, symmetric_domain: half): He & Liang
// Fig. 4, a = 3, Mohr-Coulomb 31 deg, coarse (16 particles across the half-width d_i). The half run and the full-width
// run at the same resolution are compared. Exact checks: mass and particle counts (the half run holds exactly one side
// of the full run's lattice, and loses nothing), and no material particle ever reaches x < 0 (checked every step by
// the scene, result min_material_x). Physics checks: the runout and the final height of the half run match the full
// run's (its right side). Measured (session 9, wall-line bed friction): runout/d_i 4.922 (half) against 4.961 (full,
// right; left 5.398), tolerance 0.562; h_inf/d_i 1.171 against 1.201, tolerance 0.125. At 20 and 24 across: 4.720
// against 4.843 (left 4.906) and 5.148 against 5.061 (left 4.994). At 12 across (this test's resolution up to session
// 8, with the extrapolated bed friction: 4.157 against 4.320) the half run's front ends in a one-particle tongue with
// two lone particles ahead of it, 5.328 against 4.567 (left 4.763): a front one particle deep is not resolved, so the
// comparison is made where the front is at least two deep. A no-slip wall at the centre line instead (release:
// unidirectional, same column, 12 across) gives 3.512 and 1.651, and a particle centre 1.2 mm behind the wall.
#include <cmath>
#include <cstdio>

#include "validation_run.hpp"

using talus::validation::run_example;

TEST(SymmetricCollapse, HalfDomainConservesMassStaysOnItsSideAndRunsOutAsTheFullWidth) {
  constexpr int n = 16;  // particles across the half-width d_i
  const std::vector<std::string> common{"scene.resolution=" + std::to_string(n), "output.interval=0"};
  auto half_sets = common, full_sets = common;
  full_sets.push_back("scene.symmetric_domain=full");
  const auto half = run_example("examples/collapse/symmetric.yaml", half_sets, "symmetric_half");
  const auto full = run_example("examples/collapse/symmetric.yaml", full_sets, "symmetric_full");
  for (const auto* r : {&half, &full}) {
    ASSERT_EQ(r->exit_code, 0) << "see " << r->dir;
    ASSERT_EQ(r->summary["status"], "finished") << r->summary["reason"] << " (expected: at rest)";
    EXPECT_EQ(r->summary["mass"]["final"].get<double>(), r->summary["mass"]["initial"].get<double>());
    EXPECT_EQ(r->summary["particles"]["material"].get<double>(),
              r->summary["particles"]["initial_material"].get<double>());
  }
  EXPECT_EQ(half.result("half_domain"), 1.0);
  EXPECT_EQ(full.result("half_domain"), 0.0);
  // lattice: n columns (one side) x round(3 n) rows of rho dx^2
  const double dx = half.summary["discretisation"]["dx"].get<double>();
  EXPECT_NEAR(dx, 0.05 / n, 1e-15);
  EXPECT_EQ(full.summary["discretisation"]["dx"].get<double>(), dx);
  EXPECT_EQ(half.summary["particles"]["material"].get<double>(), n * 3.0 * n);
  EXPECT_EQ(full.summary["particles"]["material"].get<double>(), 2.0 * n * 3.0 * n);
  const double m_half = half.summary["mass"]["initial"].get<double>(), m_full = full.summary["mass"]["initial"].get<double>();
  EXPECT_NEAR(m_half, 1600.0 * dx * dx * n * 3 * n, 1e-12 * m_half);
  EXPECT_NEAR(2.0 * m_half, m_full, 1e-12 * m_full);
  // the symmetry plane is impermeable: nothing crosses x = 0 at any step (a particle centre stays at least a fraction
  // of dx inside; 0 is the plane itself)
  EXPECT_GT(half.result("min_material_x"), 0.0) << "a material particle crossed the symmetry plane";
  // Runout. The half run replaces the mirrored material by free-slip dummy particles (left out of the shear sums), so
  // it is not the full run bit for bit; what it must reproduce is the physics of one side. Tolerance: the front is a
  // particle-scale quantity (the 4th outermost particle + dx/2, on a lattice of spacing dx), so two correct runs differ
  // by up to about dx each: 2 dx; plus the full run's own left-right asymmetry S = |runout - runout_left|, the scatter
  // the discretisation itself produces for one and the same physical problem.
  const double right = full.result("runout"), left = full.result("runout_left");
  const double spread = std::abs(right - left);
  const double tol = 2.0 * dx + spread;
  EXPECT_NEAR(half.result("runout"), right, tol)
      << "half-domain runout " << half.result("runout") << " m against the full width's " << right << " m";
  // Final height: the deposit's top is at the centre line, exactly where the symmetry plane replaces the other half,
  // so it tests the plane's free slip (a no-slip plane holds the centre up). The height is the top particle + dx/2 of
  // a bin dx wide, on the symmetry axis of the full run (no left/right scatter there): two correct runs differ by
  // particle-scale quantisation, about a spacing each: 2 dx.
  EXPECT_NEAR(half.result("final_height"), full.result("final_height"), 2.0 * dx)
      << "half-domain final height " << half.result("final_height") << " m against the full width's "
      << full.result("final_height") << " m";
  std::printf("[ info ] runout/d_i: half %.3f, full right %.3f, left %.3f (tolerance %.3f = 2 dx + spread); "
              "h_inf/d_i half %.3f full %.3f; slope half %.1f full %.1f deg; t_rest half %.3f full %.3f s; "
              "wall half %.1f full %.1f s\n",
              half.result("runout_normalised"), right / 0.05, left / 0.05, tol / 0.05,
              half.result("final_height_normalised"), full.result("final_height_normalised"),
              half.result("slope_angle"), full.result("slope_angle"), half.result("time_to_rest"),
              full.result("time_to_rest"), half.summary["wall_time"]["total"].get<double>(),
              full.summary["wall_time"]["total"].get<double>());
  talus::validation::remove_run(half);
  talus::validation::remove_run(full);
}

// Granular validation, coarse (CI): column collapses with both rheologies and a layer on a sub-critical slope.
// Tolerances come from the references (Lube, Huppert, Sparks & Freundt 2005, Phys. Rev. E 72:041301: the runout laws as a band of
// about ±15%) and from the physics (mass conservation; mu(I) >= mu_s, so the rate-dependent law cannot run further
// than Mohr-Coulomb at phi = phi_s; a layer with tan(theta) < mu_s has no steady flowing state).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "validation_run.hpp"

using talus::validation::run_example;

namespace {
/// Least-squares deceleration -du/dt of the rows with lo < u < hi (NaN with fewer than 6 rows).
double deceleration(const std::vector<double>& t, const std::vector<double>& u, double lo, double hi) {
  double st = 0, su = 0, stt = 0, stu = 0;
  int n = 0;
  for (std::size_t k = 0; k < t.size(); ++k)
    if (u[k] < hi && u[k] > lo) st += t[k], su += u[k], stt += t[k] * t[k], stu += t[k] * u[k], ++n;
  return n < 6 ? std::nan("") : -(n * stu - st * su) / (n * stt - st * st);
}

void expect_conserved(const talus::validation::Run& r) {
  EXPECT_EQ(r.summary["mass"]["final"].get<double>(), r.summary["mass"]["initial"].get<double>());
  EXPECT_EQ(r.summary["particles"]["material"].get<double>(), r.summary["particles"]["initial_material"].get<double>());
}
}  // namespace

// a = 2 (d_i = 0.083 m, h_i = 0.1663 m). For a = 1.999 the issue fixes the band 0.85 x 1.2a to 1.15 x 1.9a^(2/3),
// the two Lube fits that bracket the transition, at the paper's resolution (64 particles across d_i, 8192
// particles): that is this first test, the issue's own criterion (about 40 s on one thread).
TEST(Collapse, MuIAtThePaperResolutionRunsOutInsideTheLubeBand) {
  const auto mu = run_example("examples/collapse/column_collapse.yaml", {"output.interval=0"}, "collapse_mu_i_64");
  ASSERT_EQ(mu.exit_code, 0) << "see " << mu.dir;
  ASSERT_EQ(mu.summary["status"], "finished") << mu.summary["reason"] << " (expected: at rest)";
  expect_conserved(mu);
  EXPECT_EQ(mu.summary["particles"]["material"].get<double>(), 8192.0);
  const double a = mu.result("aspect_ratio");
  const double lo = 0.85 * 1.2 * a, hi = 1.15 * 1.9 * std::cbrt(a * a);
  EXPECT_GT(mu.result("runout_normalised"), lo) << mu.dir;
  EXPECT_LT(mu.result("runout_normalised"), hi) << mu.dir;
  EXPECT_NEAR(mu.result("lube_band_low_normalised"), lo, 1e-12);  // the band summary.json reports is this one
  EXPECT_NEAR(mu.result("lube_band_high_normalised"), hi, 1e-12);
  EXPECT_LT(mu.result("final_height_normalised"), a);  // a = 2 is past the break: the deposit is lower than the column
  std::printf("[ info ] mu_i, 64 across: runout/d_i = %.3f (band %.3f-%.3f), h_inf/d_i = %.3f, t_rest = %.3f s, "
              "%d steps, wall %.1f s\n",
              mu.result("runout_normalised"), lo, hi, mu.result("final_height_normalised"), mu.result("time_to_rest"),
              mu.summary["steps"].get<int>(), mu.summary["wall_time"]["total"].get<double>());
  talus::validation::remove_run(mu);
}

// The same column at 16 across (512 particles), both rheologies. mu(I) >= mu_s everywhere, so the rate-dependent law
// cannot run further than Mohr-Coulomb at phi = phi_s (a physical ordering that holds at any resolution), and both
// must come to rest with mass conserved. Mohr-Coulomb 31 deg must lie in the band as well (measured 2.737 at 16
// across, 3.355 at 64). The coarse mu(I) run is not held to the band: with the full stress divergence (the default
// stress.remainder = transpose) its runout grows with resolution, 1.936 / 1.989 / 2.075 / 2.210 / 2.284 at 16 / 26 /
// 32 / 45 / 64 across, and at 16 across it lies 5% below the band's lower edge 2.04 (docs/validation.md).
TEST(Collapse, CoarseRunsComeToRestAndMuIRunsShorterThanMohrCoulomb) {
  const auto mu = run_example("examples/collapse/column_collapse.yaml", {"scene.resolution=16"}, "collapse_mu_i");
  const auto mc = run_example("examples/collapse/column_collapse.yaml",
                              {"scene.resolution=16", "rheology.type=mohr_coulomb", "rheology.friction_angle=31"},
                              "collapse_mc31");
  for (const auto* r : {&mu, &mc}) {
    ASSERT_EQ(r->exit_code, 0) << "see " << r->dir;
    ASSERT_EQ(r->summary["status"], "finished") << r->summary["reason"] << " (expected: at rest)";
    expect_conserved(*r);
    EXPECT_LT(r->result("final_height_normalised"), r->result("aspect_ratio"));
  }
  const double a = mc.result("aspect_ratio");
  const double lo = 0.85 * 1.2 * a, hi = 1.15 * 1.9 * std::cbrt(a * a);
  EXPECT_GT(mc.result("runout_normalised"), lo) << mc.dir;
  EXPECT_LT(mc.result("runout_normalised"), hi) << mc.dir;
  EXPECT_LT(mu.result("runout_normalised"), mc.result("runout_normalised"))
      << "mu(I) >= mu_s everywhere: it must not run further than Mohr-Coulomb at phi = phi_s";
  for (const auto* r : {&mu, &mc})
    std::printf("[ info ] %s, 16 across: runout/d_i = %.3f (band %.3f-%.3f), h_inf/d_i = %.3f, t_rest = %.3f s\n",
                r->summary["modules"]["rheology"]["name"].get<std::string>().c_str(), r->result("runout_normalised"),
                lo, hi, r->result("final_height_normalised"), r->result("time_to_rest"));
  talus::validation::remove_run(mu);
  talus::validation::remove_run(mc);
}

// scene.gate_lift_speed: the gate is lifted at 1 m/s instead of removed at t = 0. A smooth gate (the default
// gate_surface) exerts no shear stress, so it cannot raise the material: the column's top (top_height, the highest
// particle + dx/2) never rises above its initial height (a quarter spacing allowed for the lattice's settling); the
// run is never at rest while the gate stands, and nothing is lost. A fully rough gate (gate_surface: as_walls with
// boundary.walls.gate: no_slip) drags the column's edge up with it, by more than a spacing.
TEST(Collapse, ASmoothLiftedGateDoesNotRaiseTheColumnAndARoughOneDoes) {
  const std::vector<std::string> base = {"scene.resolution=16", "scene.gate_lift_speed=1", "output.vtk=false"};
  auto rough_sets = base;
  rough_sets.push_back("scene.gate_surface=as_walls");  // the gate takes the boundary's condition for it:
  rough_sets.push_back("boundary.walls.gate=no_slip");   // rough (a Coulomb gate drags by mu_w p, ~0 at the top)
  const auto smooth = run_example("examples/collapse/column_collapse.yaml", base, "gate_smooth");
  const auto rough = run_example("examples/collapse/column_collapse.yaml", rough_sets, "gate_rough");
  const double dx = 0.083 / 16;
  double top_max[2] = {0, 0}, top0[2] = {0, 0};
  int k = 0;
  for (const auto* r : {&smooth, &rough}) {
    ASSERT_EQ(r->exit_code, 0) << "see " << r->dir;
    ASSERT_EQ(r->summary["status"], "finished") << r->summary["reason"] << " (expected: at rest)";
    expect_conserved(*r);
    EXPECT_GT(r->result("time_to_rest"), (0.166 + dx) / 1.0) << "at rest before the gate was gone";
    const auto& top = r->diagnostics.at("top_height");
    ASSERT_GT(top.size(), 3u);
    top0[k] = top.front();
    for (double h : top) top_max[k] = std::max(top_max[k], h);
    ++k;
  }
  EXPECT_LE(top_max[0], top0[0] + 0.25 * dx) << "a smooth gate raised the column";
  EXPECT_GT(top_max[1], top0[1] + dx) << "a rough gate moving at 1 m/s along the column's edge did not drag it up";
  std::printf("[ info ] lifted gate 1 m/s, 16 across: runout/d_i smooth %.3f, rough %.3f; top rose by %.2f / %.2f dx\n",
              smooth.result("runout_normalised"), rough.result("runout_normalised"), (top_max[0] - top0[0]) / dx,
              (top_max[1] - top0[1]) / dx);
  talus::validation::remove_run(smooth);
  talus::validation::remove_run(rough);
}

// The OpenMP loops write per particle (no reductions) and the implicit stress solves its two velocity components
// concurrently with one CG each, so the thread count must not change a single bit of the result.
TEST(Collapse, TwoThreadsGiveBitForBitTheRunoutOfOne) {
  const auto one = run_example("examples/collapse/column_collapse.yaml", {"scene.resolution=16"}, "threads_1", 1);
  const auto two = run_example("examples/collapse/column_collapse.yaml", {"scene.resolution=16"}, "threads_2", 2);
  for (const auto* r : {&one, &two}) {
    ASSERT_EQ(r->exit_code, 0) << "see " << r->dir;
    ASSERT_EQ(r->summary["status"], "finished") << r->summary["reason"];
  }
  EXPECT_EQ(one.summary["steps"], two.summary["steps"]);
  EXPECT_EQ(one.result("runout_normalised"), two.result("runout_normalised"));
  EXPECT_EQ(one.result("final_height_normalised"), two.result("final_height_normalised"));
  talus::validation::remove_run(one);
  talus::validation::remove_run(two);
}

// tan(15°) = 0.268 < mu_s = tan(20.9°): no steady flow exists, the layer must not accelerate, and it may only creep
// as the regularised law allows. With Bercovier-Engelman, |tau|/(mu_s p) = g/sqrt(g^2 + lambda^2) and the stress
// balance |tau|/p = tan(theta) give a uniform creep rate g_c = lambda tan(theta)/sqrt(mu_s^2 - tan^2(theta)), i.e. a
// linear profile with surface speed u_c = g_c h = 1.0e-3 m/s (lambda = 0.1 1/s, h = 1 cm): that is the exact steady
// state of the regularised equations, so a layer "at rest" up to the regularisation has max speed <= u_c. The bound
// allows 25% for the discretisation (measured 0.94e-3 m/s with stress.implicit_forcing=pressure_balanced; 5.2e-3 m/s
// with the gravity-forced implicit solve, whose stiff no-slip viscous operator carried 35% of the weight, so that the
// pressure and the friction were 35% low at the bed; 1.5e-2 m/s before the surface overburden and mirrored-bed fixes).
TEST(InclinedLayer, SubCriticalSlopeStaysAtRestUpToTheRegularisation) {
  const auto r = run_example("examples/validation/bagnold_layer.yaml",
                             {"scene.angle=15", "scene.resolution=10", "scene.end_time=0.4",
                              "stress.implicit_forcing=pressure_balanced"},
                             "static_layer");
  ASSERT_EQ(r.exit_code, 0) << "see " << r.dir;
  ASSERT_EQ(r.summary["status"], "completed") << r.summary["reason"];
  expect_conserved(r);
  const auto& t = r.diagnostics.at("time");
  const auto& v = r.diagnostics.at("surface_velocity");
  ASSERT_GT(t.size(), 4u);
  // value at half time and at the end: a flowing layer accelerates (g (sin - mu cos) > 0 would be needed)
  std::size_t half = 0;
  while (half + 1 < t.size() && t[half] < 0.5 * t.back()) ++half;
  EXPECT_LT(v.back(), 1.25 * v[half] + 1e-4) << "the layer accelerates on a slope below its friction angle";
  const auto& rh = r.summary["modules"]["rheology"]["parameters"];
  const double h = 0.01, lambda = rh["regularisation_rate"].get<double>(), tt = std::tan(15 * M_PI / 180),
               ms = std::tan(rh["friction_angle_static"].get<double>() * M_PI / 180);
  const double u_c = lambda * h * tt / std::sqrt(ms * ms - tt * tt);
  // Over the second half of the run: the start-up transient (tau = 0 at rest, so the first steps accelerate at up to
  // g sin(theta) until the shear rate has mobilised the friction; measured 2.7e-3 m/s at t = 0.01 s, decayed to the
  // creep speed by 0.03 s) is not the creep.
  const auto& vmax = r.diagnostics.at("max_speed");
  double late = 0;
  for (std::size_t k = half; k < vmax.size(); ++k) late = std::max(late, vmax[k]);
  EXPECT_LT(late, 1.25 * u_c) << "creeps faster than the regularised law's steady creep";
  std::printf("[ info ] max speed %.3e m/s over the second half of the run; Bercovier-Engelman creep bound u_c = "
              "%.3e m/s\n", late, u_c);
  talus::validation::remove_run(r);
}

// Steady mu(I) flow down a periodic rough incline (Jop, Forterre & Pouliquen 2006, Nature 441:727): from rest,
// 20 particles over the depth, the profile after 3.5 s (the slowest mode of the linearised mu(I) flow relaxes in
// about h^2 / (mu'(I) d sqrt(g h cos) pi^2/4) ~ 0.9 s; measured: relL2 0.038 at 2 s, 0.015 at 3 s, 0.02 at 3.5-4 s,
// steady to 0.3% in the mean after 3 s) against u(z) = (2/3)(I_theta/d) sqrt(g cos) [h^1.5 - (h - z)^1.5]. The issue's
// target: relative L2 error within 3% over the bins z = (k + 1/2) dx, k < resolution. The scene has no gate, so its
// first step is time.dt_max (1 ms): the layer's speed at 3.5 s depends on its start through the compaction the
// divergence source leaves (first step 10 us: -6.4% in the mean; docs/notes/2026-12-startup-step.md).
TEST(InclinedLayer, SteadyMuIFlowMatchesTheBagnoldProfile) {
  const auto r = run_example("examples/validation/bagnold_layer.yaml", {"scene.end_time=3.5", "output.vtk=false"},
                             "bagnold_layer");
  ASSERT_EQ(r.exit_code, 0) << "see " << r.dir;
  ASSERT_EQ(r.summary["status"], "completed") << r.summary["reason"];
  expect_conserved(r);
  const auto& sc = r.summary["modules"]["scene"]["parameters"];
  const auto& rh = r.summary["modules"]["rheology"]["parameters"];
  const double deg = M_PI / 180, h = sc["depth"].get<double>(), th = sc["angle"].get<double>() * deg,
               g = sc["gravity"].get<double>(), ms = std::tan(rh["friction_angle_static"].get<double>() * deg),
               m2 = std::tan(rh["friction_angle_limit"].get<double>() * deg), I0 = rh["I0"].get<double>(),
               d = rh["grain_diameter"].get<double>();
  ASSERT_EQ(rh["grain_density"].get<double>(), sc["density"].get<double>()) << "else the sqrt(phi) factor applies";
  const long N = sc["resolution"].get<long>();
  const double I = I0 * (std::tan(th) - ms) / (m2 - std::tan(th));
  auto bagnold = [&](double z) {
    return 2.0 / 3.0 * I / d * std::sqrt(g * std::cos(th)) * (std::pow(h, 1.5) - std::pow(std::max(h - z, 0.0), 1.5));
  };
  std::ifstream in(r.dir / "velocity_profile.csv");
  ASSERT_TRUE(in) << "no velocity_profile.csv in " << r.dir;
  std::string line;
  std::getline(in, line);  // z,u,count
  double num = 0, den = 0;
  long bins = 0;
  while (std::getline(in, line)) {
    double z, u, c;
    ASSERT_EQ(std::sscanf(line.c_str(), "%lf,%lf,%lf", &z, &u, &c), 3) << line;
    if (z >= h) continue;  // particles above the layer (dilation) are not part of the profile
    num += (u - bagnold(z)) * (u - bagnold(z)), den += bagnold(z) * bagnold(z), ++bins;
  }
  EXPECT_EQ(bins, N) << "every bin of the layer must hold particles";
  const double err = std::sqrt(num / den);
  EXPECT_LT(err, 0.03) << "relative L2 error of the profile against Bagnold";
  const double mean_ref = 0.6 * bagnold(h);
  EXPECT_NEAR(r.result("mean_velocity"), mean_ref, 0.03 * mean_ref);
  std::printf("[ info ] Bagnold layer, %ld over the depth: relL2 = %.4f, mean %.4f m/s (ref %.4f), top bin %.4f m/s "
              "(ref %.4f)\n", N, err, r.result("mean_velocity"), mean_ref, r.result("surface_velocity"),
              bagnold((N - 0.5) * h / N));
  talus::validation::remove_run(r);
}

// The sliding-block law (examples/validation/sliding_layer.yaml): a plug of Mohr-Coulomb material, phi = 31 deg,
// sliding over the collapses' rough bed with their numerical settings, 8 particles deep at the paper's spacing. While
// the base shears, the basal stress is mu p_b = mu rho g cos(theta) h, so the mean velocity falls linearly at
// a = g (mu cos(theta) - sin(theta)), independently of how the layer shears inside (the stress is at yield
// everywhere in a decelerating plug). The friction coefficient the bed actually exerts, mu_b = (a/g + sin(theta)) /
// cos(theta), from a straight-line fit of the mean velocity between 0.8 U and 0.2 U, must be within 8% of tan(phi):
// 8% is the step between two of the paper's friction angles, tan(33 deg) / tan(31 deg) = 1.081, the resolution the
// model comparison of Fig. 5 needs. (Measured: +2.9% on the horizontal bed, -0.7% at 10 deg; with cfl 0.1 and 0.05,
// +5.0% and +6.0% horizontal; a layer 2 particles deep +44%: docs/boundaries.md, the friction of the bed.) A missing basal
// friction, a stiff viscous operator carrying the weight (35% low pressure, seen on the static layer) or a stress
// normalised by |gamma_dot| without the 1/2 of the second invariant (would give -29%) each fail it.
// The sliding block at angle theta [deg], with extra --set overrides: the mean velocity must fall at the Coulomb rate.
static void expect_coulomb_deceleration(double theta, const std::vector<std::string>& extra, const std::string& name) {
  const std::string end_time = theta > 0 ? "0.45" : "0.3";  // the slope's longer stop, U / (g (mu cos - sin))
  std::vector<std::string> sets = {"scene.angle=" + std::to_string(theta), "scene.end_time=" + end_time,
                                   "output.vtk=false"};
  sets.insert(sets.end(), extra.begin(), extra.end());
  const auto r = run_example("examples/validation/sliding_layer.yaml", sets, name);
  ASSERT_EQ(r.exit_code, 0) << "see " << r.dir;
  ASSERT_EQ(r.summary["status"], "completed") << r.summary["reason"];
  expect_conserved(r);
  const auto& sc = r.summary["modules"]["scene"]["parameters"];
  const double deg = M_PI / 180, th = theta * deg, g = sc["gravity"].get<double>(),
               U = sc["initial_surface_velocity"].get<double>(),
               mu = std::tan(r.summary["modules"]["rheology"]["parameters"]["friction_angle"].get<double>() * deg);
  const double a = deceleration(r.diagnostics.at("time"), r.diagnostics.at("mean_velocity"), 0.2 * U, 0.8 * U);
  ASSERT_FALSE(std::isnan(a)) << "too few output rows inside 0.8 U > u > 0.2 U to fit a slope";
  const double mu_b = (a / g + std::sin(th)) / std::cos(th);
  EXPECT_NEAR(mu_b / mu, 1.0, 0.08) << "basal friction coefficient " << mu_b << " against tan(phi) = " << mu;
  // once stopped it stays stopped (a slope below the friction angle): no creep beyond a few mm/s
  EXPECT_LT(r.result("max_speed"), 0.01 * U);
  std::printf("[ info ] sliding block at %.0f deg%s: deceleration %.3f m/s^2 (Coulomb %.3f), basal friction %.4f "
              "against tan(phi) %.4f (%+.1f%%)\n", theta, extra.empty() ? "" : (" (" + extra[0] + ")").c_str(), a,
              g * (mu * std::cos(th) - std::sin(th)), mu_b, mu, 100 * (mu_b / mu - 1));
  talus::validation::remove_run(r);
}

class SlidingBlock : public ::testing::TestWithParam<double> {};

TEST_P(SlidingBlock, MeanVelocityFallsAtTheCoulombRate) {
  const double theta = GetParam();
  expect_coulomb_deceleration(theta, {}, "sliding_block_" + std::to_string(static_cast<int>(theta)));
}

// stress.remainder = transpose (the default) adds div(eta (grad v)^T), which vanishes in plug flow and simple shear
// u(z): the block must decelerate at the same Coulomb rate with it as without it (the term is not a hidden extra
// friction); this runs the generalised-Newtonian step alone (remainder = none) against the same law.
TEST(SlidingBlockWithoutTranspose, TheGeneralisedNewtonianStepGivesTheSameCoulombRate) {
  expect_coulomb_deceleration(0.0, {"stress.remainder=none"}, "sliding_block_no_transpose");
}

INSTANTIATE_TEST_SUITE_P(Slopes, SlidingBlock, ::testing::Values(0.0, 10.0),
                         [](const auto& p) { return p.param == 0.0 ? "Horizontal" : "TenDegrees"; });

// Side walls of a quasi-2D channel (body_force: side_wall_friction, Jop, Forterre & Pouliquen 2005): a nearly inviscid layer
// sliding over a free-slip bed between walls W apart with friction mu_w loses the momentum 2 mu_w p / W per unit
// volume, so with hydrostatic pressure its mean velocity falls at mu_w g h / W as long as every particle moves
// forward (the bed particles, braked twice as hard as the mean, stop after U / (2 mu_w g h / W) = 0.67 s; the fit
// stops at u = 0.55 U, before that). The deceleration is proportional to the mean pressure, so the tolerance is the
// hydrostatic target of the pressure solve, 2% (issue 3; measured -1.1%). One wall instead of two, or the pressure's
// weight missing, is off by 50%.
TEST(SideWalls, CoulombSideWallFrictionSlowsAPlugAtMuWGhOverW) {
  const auto r = run_example("examples/validation/side_wall_plug.yaml", {"scene.end_time=0.5"}, "side_wall_plug", 2);
  ASSERT_EQ(r.exit_code, 0) << "see " << r.dir;
  ASSERT_EQ(r.summary["status"], "completed") << r.summary["reason"];
  expect_conserved(r);
  const auto& sc = r.summary["modules"]["scene"]["parameters"];
  const auto& st = r.summary["modules"]["body_force"]["parameters"];
  const double g = sc["gravity"].get<double>(), h = sc["depth"].get<double>(),
               U = sc["initial_surface_velocity"].get<double>(), W = st["width"].get<double>(),
               mu_w = std::tan(st["friction_angle"].get<double>() * M_PI / 180);
  const double a = deceleration(r.diagnostics.at("time"), r.diagnostics.at("mean_velocity"), 0.55 * U, 0.95 * U);
  ASSERT_FALSE(std::isnan(a)) << "too few output rows inside 0.95 U > u > 0.55 U to fit a slope";
  const double expected = mu_w * g * h / W;
  EXPECT_NEAR(a / expected, 1.0, 0.02) << "deceleration " << a << " m/s^2 against mu_w g h / W = " << expected;
  std::printf("[ info ] side walls: deceleration %.4f m/s^2 against mu_w g h / W = %.4f (%+.2f%%)\n", a, expected,
              100 * (a / expected - 1));
  talus::validation::remove_run(r);
}

TEST(SideWalls, AZeroFrictionAngleIsRefused) {
  const auto r = run_example("examples/validation/side_wall_plug.yaml", {"body_force.friction_angle=0"},
                             "side_wall_no_angle");
  EXPECT_NE(r.exit_code, 0);
  const std::string text = talus::validation::log_text(r);
  EXPECT_NE(text.find("body_force.friction_angle"), std::string::npos) << text;
  talus::validation::remove_run(r);
}

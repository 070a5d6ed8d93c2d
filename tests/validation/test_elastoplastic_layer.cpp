// The elasto-plastic rheology (rheology: elastoplastic) on an infinite layer, periodic in x, 10 particles deep, where
// statics fixes the answer (examples/validation/elastoplastic_layer.yaml):
//  - below the friction angle (25 < 31 deg) the layer at rest carries tau_xy = rho g sin(theta) (h - y) and, strained
//    in simple shear only, p = rho g cos(theta) (h - y): the interior median of p / rho g cos(theta) (h - y) within 2%
//    of 1 (the hydrostatic water column's tolerance, docs/verification.md) -- the split viscoplastic step holds 44%
//    (CoupledStep test) -- nothing yields, and it does not creep: over 0.25-0.5 s its mean displacement stays below
//    the static elastic one, rho g sin(theta) h^2 / (3 G) (1.1 um; the regularised mohr_coulomb creeps 300 um then);
//  - above it (35 deg) the layer slides as a Coulomb block: the mean acceleration over 0.2 s gives a bed friction
//    mu_b = tan(theta) - a / (g cos(theta)) within 8% of tan(31 deg) (the SlidingBlock test's tolerance);
//  - the law's stress state is refused where the implicit step would replace it by a viscosity.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "validation_run.hpp"

using talus::validation::run_example;

namespace {
constexpr double kRho = 1600.0, kG = 9.81, kDepth = 0.01, kShearModulus = 2.0e5, kDeg = M_PI / 180.0;
}

TEST(ElastoPlasticLayer, BelowTheFrictionAngleItStandsStillWithItsWeightInThePressure) {
  const auto r = run_example("examples/validation/elastoplastic_layer.yaml", {"scene.angle=25"}, "ep_layer_25");
  ASSERT_EQ(r.exit_code, 0) << "see " << r.dir;
  ASSERT_EQ(r.summary["status"], "completed") << r.summary["reason"];
  // pressure over the interior of the last frame
  const auto f = talus::validation::last_csv_frame(r);
  ASSERT_TRUE(f.count("p") && f.count("free_surface")) << "no CSV frame in " << r.dir;
  const auto &kind = f.at("kind"), &y = f.at("y"), &p = f.at("p"), &fs = f.at("free_surface");
  std::vector<double> ratio;
  const double theta = 25.0 * kDeg;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (kind[i] == 0 && fs[i] == 0) ratio.push_back(p[i] / (kRho * kG * std::cos(theta) * (kDepth - y[i])));
  ASSERT_GT(ratio.size(), 50u);
  std::nth_element(ratio.begin(), ratio.begin() + ratio.size() / 2, ratio.end());
  const double median = ratio[ratio.size() / 2];
  EXPECT_NEAR(median, 1.0, 0.02) << "the layer's pressure is not its overburden";
  RecordProperty("overburden_ratio", std::to_string(median));
  // no creep after the elastic adjustment
  const auto& t = r.diagnostics.at("time");
  const auto& u = r.diagnostics.at("mean_velocity");
  double late = 0.0;
  for (std::size_t k = 1; k < t.size(); ++k)
    if (t[k - 1] >= 0.25) late += 0.5 * (u[k] + u[k - 1]) * (t[k] - t[k - 1]);
  const double elastic = kRho * kG * std::sin(theta) * kDepth * kDepth / (3.0 * kShearModulus);
  EXPECT_LT(std::abs(late), elastic) << "the layer creeps below its friction angle";
  std::printf("[ info ] p / overburden %.4f, displacement over 0.25-0.5 s %.2e m (elastic %.2e m)\n", median, late,
              elastic);
  talus::validation::remove_run(r);
}

TEST(ElastoPlasticLayer, AboveTheFrictionAngleItSlidesAsACoulombBlock) {
  const auto r = run_example("examples/validation/elastoplastic_layer.yaml", {"scene.angle=35", "scene.end_time=0.2"},
                             "ep_layer_35");
  ASSERT_EQ(r.exit_code, 0) << "see " << r.dir;
  const auto& t = r.diagnostics.at("time");
  const auto& u = r.diagnostics.at("mean_velocity");
  ASSERT_GT(t.back(), 0.19);
  const double theta = 35.0 * kDeg, a = u.back() / t.back();
  const double mu_b = std::tan(theta) - a / (kG * std::cos(theta)), mu = std::tan(31.0 * kDeg);
  EXPECT_NEAR(mu_b / mu - 1.0, 0.0, 0.08) << "acceleration " << a << " m/s^2";
  std::printf("[ info ] acceleration %.3f m/s^2, bed friction mu_b / tan 31 - 1 = %+.3f\n", a, mu_b / mu - 1.0);
  talus::validation::remove_run(r);
}

TEST(ElastoPlasticLayer, TheImplicitViscousStepIsRefusedWithTheFix) {
  const auto r = run_example("examples/validation/elastoplastic_layer.yaml",
                             {"stress.integration=implicit", "scene.end_time=0.01"}, "ep_layer_implicit");
  EXPECT_NE(r.exit_code, 0);
  const std::string text = talus::validation::log_text(r);
  EXPECT_NE(text.find("carries a stress state"), std::string::npos) << text;
  EXPECT_NE(text.find("stress.integration = explicit"), std::string::npos) << text;
  talus::validation::remove_run(r);
}

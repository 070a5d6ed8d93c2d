// Tests of the elasto-plastic rheology against closed-form solutions of its rate equation: the Jaumann simple-shear
// solution s_xy = G sin(gamma), s_xx = G (1 - cos(gamma)) (explicit Euler: first order in the shear increment), a
// rigid rotation that turns the stress without changing its size, the radial return onto |s| = mu_s p, no strength in
// tension, re-evaluation within a step, the shear-wave time step, the damper, and parameter validation.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

#include "elastoplastic.hpp"
#include "talus/plugin.hpp"
#include "talus/registry.hpp"
#include "talus/testing/rheology_conformance.hpp"

extern "C" const talus::PluginInfo* talus_plugin_info();

namespace {

using talus::Mat;
using talus::Real;
using talus::rheology::ElastoPlastic;
using talus::rheology::ElastoPlasticLaw;
namespace tt = talus::testing;

Mat velocity_gradient(Real a, Real b, Real c, Real d) {
  Mat L;
  L << a, b, c, d;
  return L;
}

TEST(ElastoPlastic, SimpleShearFollowsTheJaumannSolution) {
  // L = [[0, g], [0, 0]]: ds_xx/dgamma = s_xy, ds_xy/dgamma = G - s_xx, so s_xy = G sin(gamma), s_xx = G (1 - cos
  // gamma). Explicit Euler in steps dgamma: the error after gamma is at most about G gamma dgamma (first order).
  ElastoPlasticLaw law;
  law.shear_modulus = 1.0e5;
  law.mu_s = 1e9;  // no yield
  const Real g = 10.0, dt = 1e-5, dgamma = g * dt;
  Mat s = Mat::Zero();
  const Mat L = velocity_gradient(0, g, 0, 0);
  for (const Real gamma_end : {1e-3, 0.1, 0.5}) {
    s.setZero();
    const int n = static_cast<int>(std::lround(gamma_end / dgamma));
    for (int k = 0; k < n; ++k) s = law.update(s, L, dt, 1.0).s;
    const Real gamma = n * dgamma, G = law.shear_modulus, tol = G * gamma * dgamma;
    EXPECT_NEAR(s(0, 1), G * std::sin(gamma), tol) << "gamma = " << gamma;
    EXPECT_NEAR(s(0, 0), G * (1.0 - std::cos(gamma)), tol) << "gamma = " << gamma;
    EXPECT_NEAR(s(1, 1), -s(0, 0), 1e-9 * G);  // traceless
    EXPECT_EQ(s(0, 1), s(1, 0));               // symmetric
  }
}

TEST(ElastoPlastic, RigidRotationTurnsTheStressWithoutStretchingIt) {
  // L = [[0, -w], [w, 0]]: no strain, spin w. The stress rotates with the body: s(t) = R(wt) s0 R(wt)^T.
  ElastoPlasticLaw law;
  law.mu_s = 1e9;
  const Real w = 2.0, dt = 1e-5;
  Mat s0;
  s0 << 300.0, 150.0, 150.0, -300.0;
  Mat s = s0;
  const Mat L = velocity_gradient(0, -w, w, 0);
  const int n = 50000;  // wt = 1 rad
  for (int k = 0; k < n; ++k) s = law.update(s, L, dt, 1.0).s;
  const Real a = w * n * dt;
  Mat R;
  R << std::cos(a), -std::sin(a), std::sin(a), std::cos(a);
  const Mat exact = R * s0 * R.transpose();
  // Euler on the rotation of the traceless stress (angle rate 2w): each step multiplies |s|^2 by exactly
  // 1 + (2 w dt)^2, and the direction is right to first order in the angle step 2 w dt.
  const Real size = talus::norm2(s0), tol = size * 2.0 * w * dt * 2.0 * a;
  EXPECT_NEAR((s - exact).norm(), 0.0, tol);
  const Real growth = std::pow(1.0 + 4.0 * w * w * dt * dt, 0.5 * n);
  EXPECT_NEAR(talus::norm2(s) / size, growth, 1e-9);
  EXPECT_LT(growth - 1.0, 0.5e-4);  // so the size is kept to that
}

TEST(ElastoPlastic, ReturnsOntoTheYieldSurfaceAndHasNoStrengthInTension) {
  ElastoPlasticLaw law;
  law.shear_modulus = 1e6;
  law.mu_s = std::tan(31.0 * std::numbers::pi / 180.0);
  const Mat L = velocity_gradient(0.3, 2.0, -1.0, -0.3);
  const Real p = 800.0;
  Mat s = Mat::Zero();
  bool yielded = false;
  for (int k = 0; k < 2000; ++k) {
    const auto r = law.update(s, L, 1e-4, p);
    EXPECT_LE(talus::norm2(r.s), law.mu_s * p * (1 + 1e-14));
    s = r.s, yielded = r.yielded;
  }
  EXPECT_TRUE(yielded);
  EXPECT_NEAR(talus::norm2(s), law.mu_s * p, 1e-12 * p);
  // elastic below yield: one small step from zero is exactly G dt gamma_dot'
  const auto r = law.update(Mat::Zero(), velocity_gradient(0, 1e-3, 0, 0), 1e-4, p);
  EXPECT_FALSE(r.yielded);
  EXPECT_NEAR(r.s(0, 1), law.shear_modulus * 1e-4 * 1e-3, 1e-15);
  for (const Real q : {0.0, -5.0, std::nan("")}) {
    const auto t = law.update(s, L, 1e-4, q);
    EXPECT_EQ(t.s, Mat::Zero()) << "p = " << q;
  }
}

talus::State layer(std::size_t n) {
  talus::State s;
  s.h = 1e-3, s.rho0 = 1600.0;
  for (std::size_t i = 0; i < n; ++i) {
    s.particles.add(talus::Vec::Zero(), talus::Vec::Zero(), 1.0, 1600.0, talus::Kind::material);
    s.particles.p[i] = 1000.0;
  }
  return s;
}

TEST(ElastoPlastic, ReEvaluatesWithinAStepAndCommitsOnTheNext) {
  auto m = tt::build<ElastoPlastic>("rheology: {type: elastoplastic, damping_ratio: 0}");
  talus::State s = layer(3);
  m->setup(s);
  EXPECT_TRUE(s.velocity_gradient_wanted);
  s.velocity_gradient.assign(3, velocity_gradient(0, 0.5, 0, 0));
  for (std::size_t i = 0; i < 3; ++i) s.particles.strain_rate[i] = s.velocity_gradient[i] + s.velocity_gradient[i].transpose();
  s.dt = 1e-4;
  s.step = 7;
  m->stress(s);
  const Mat first = s.particles.tau[0];
  EXPECT_GT(first(0, 1), 0.0);
  m->stress(s);  // same step (a Picard or coupled iteration): the same stress, not twice the increment
  EXPECT_EQ(s.particles.tau[0], first);
  s.step = 8;  // next step: the increment adds to the committed stress
  m->stress(s);
  EXPECT_NEAR(s.particles.tau[0](0, 1), 2.0 * first(0, 1), 1e-6 * first(0, 1));
  EXPECT_EQ(s.particles.eta[0], 0.0);
  EXPECT_FALSE(m->stress_is_viscous());
}

TEST(ElastoPlastic, ShearWaveTimeStepAndDamper) {
  auto m = tt::build<ElastoPlastic>("rheology: {type: elastoplastic, shear_modulus: 4.0e5, wave_number: 0.25}");
  talus::State s = layer(1);
  m->setup(s);
  const Real cs = std::sqrt(4.0e5 / 1600.0);
  EXPECT_NEAR(m->max_time_step(s), 0.25 * 1e-3 / cs, 1e-18);
  EXPECT_NEAR(m->damping(), 0.0125 * 1600.0 * cs * 1e-3, 1e-12);  // eta_d = zeta rho0 c_s h
  // below yield the damper adds eta_d gamma_dot'; at yield the total is capped at mu_s p
  s.velocity_gradient.assign(1, velocity_gradient(0, 1.0, 0, 0));
  s.particles.strain_rate[0] = s.velocity_gradient[0] + s.velocity_gradient[0].transpose();
  s.dt = 0.0;  // no elastic increment
  s.step = 1;
  m->stress(s);
  EXPECT_NEAR(s.particles.tau[0](0, 1), m->damping() * 1.0, 1e-12);
  EXPECT_EQ(s.particles.eta[0], m->damping());
  s.particles.strain_rate[0] *= 1e6;
  m->stress(s);
  EXPECT_NEAR(talus::norm2(s.particles.tau[0]), std::tan(31.0 * std::numbers::pi / 180.0) * 1000.0, 1e-9);
}

talus::Registry registry_with_plugin() {
  talus::Registry registry;
  talus_plugin_info()->register_modules(registry);
  return registry;
}

TEST(ElastoPlastic, BadParametersAreInputErrorsAndDefaultsAreDocumented) {
  const talus::Registry registry = registry_with_plugin();
  for (const std::string bad : {"friction_angle: 0", "friction_angle: 90", "shear_modulus: 0", "shear_modulus: -1",
                                "wave_number: 0", "wave_number: 1.5", "damping_ratio: -0.1", "damping_ratio: 11",
                                "shear_modulos: 1e5", "regularisation_rate: 0.1"}) {
    const std::string yaml = "rheology: {type: elastoplastic, " + bad + "}\n";
    const auto e = tt::input_error<ElastoPlastic>(yaml);
    ASSERT_TRUE(e.has_value()) << bad;
    EXPECT_NE(e->find("test.yaml:1"), std::string::npos) << *e;
    EXPECT_TRUE(tt::input_error(registry, yaml).has_value()) << bad;
  }
  const talus::Params p = tt::validated_block(registry.declaration("rheology", "elastoplastic"),
                                              "rheology: {type: elastoplastic}");
  EXPECT_EQ(p.real("friction_angle"), 31.0);
  EXPECT_EQ(p.real("shear_modulus"), 2.0e5);
  EXPECT_EQ(p.real("wave_number"), 0.3);
  EXPECT_EQ(p.real("damping_ratio"), 0.0125);
  auto m = registry.create<talus::Rheology>("elastoplastic", p);
  EXPECT_EQ(m->name(), "elastoplastic");
  const talus::PluginInfo* info = talus_plugin_info();
  ASSERT_NE(info, nullptr);
  EXPECT_STREQ(info->name, "elastoplastic");
  EXPECT_EQ(talus::incompatibility(info->fingerprint, talus::host_fingerprint()), "");
}

}  // namespace

// The Fickian shifting models on a small lattice: a displaced particle is moved back towards the even spacing, at
// rest only by lind2012 (skillen2013's D = A h |v| dt vanishes at rest), never by more than max_shift dx; the
// velocity's Taylor correction does not amplify an edge particle's deviation from its neighbours (taylor_velocity).
#include <gtest/gtest.h>

#include "fickian.hpp"
#include "talus/input.hpp"
#include "talus/neighbours.hpp"
#include "talus/sph.hpp"
#include "../kernel_cubic_spline/cubic_spline.hpp"

namespace {

using namespace talus;

State lattice(Real dx, Vec displacement, Vec velocity) {
  State s;
  s.dx = dx;
  s.h = 1.3 * dx;
  s.rho0 = 1000;
  for (int i = 0; i < 9; ++i)
    for (int j = 0; j < 9; ++j) s.particles.add(Vec(i * dx, j * dx), velocity, s.rho0 * dx * dx, s.rho0, Kind::material);
  s.particles.x[40] += displacement;  // the centre particle (4, 4)
  s.domain.lower = Vec(-1, -1);
  s.domain.upper = Vec(1, 1);
  return s;
}

Params params(const std::string& type, const std::string& text = "") {
  ParamDecl d;
  if (type == "lind2012") shifting::Lind2012Shifting::declare(d);
  else shifting::Skillen2013Shifting::declare(d);
  SceneInput in = SceneInput::parse("shifting: {type: " + type + text + "}\n", "test.yaml");
  return in.validate("shifting", d, true);
}

Vec shifted(Shifting& sh, State& s, Real dt) {
  kernel::CubicSpline k{Params{}};
  NeighbourSearch search;
  search.build(s.particles.x, s.domain, k.support_radius(s.h), s.pairs);
  sph::update_pair_geometry(s, k, true);
  sph::correct_gradients(s);
  sh.setup(s, k);
  std::vector<std::uint8_t> use(s.particles.size(), 1);
  const Vec before = s.particles.x[40];
  sh.shift(s, ShiftInput{dt, k.support_radius(s.h), use, {}});
  return s.particles.x[40] - before;
}

TEST(Shifting, Lind2012MovesADisplacedParticleBack) {
  const Real dx = 0.01;
  State s = lattice(dx, Vec(0.3 * dx, 0), Vec::Zero());
  shifting::Lind2012Shifting sh(params("lind2012"));
  const Vec dr = shifted(sh, s, 1e-3);
  EXPECT_LT(dr.x(), 0.0) << "moved towards the even spacing";
  EXPECT_LE(dr.norm(), 0.1 * dx * (1 + 1e-12)) << "capped at max_shift dx";
  EXPECT_NEAR(dr.y(), 0.0, 1e-12 * dx) << "no sideways shift on a symmetric displacement";
}

TEST(Shifting, Skillen2013IsZeroAtRestAndActsWhenMoving) {
  const Real dx = 0.01;
  State rest = lattice(dx, Vec(0.3 * dx, 0), Vec::Zero());
  shifting::Skillen2013Shifting sh(params("skillen2013"));
  EXPECT_EQ(shifted(sh, rest, 1e-3).norm(), 0.0);
  State moving = lattice(dx, Vec(0.3 * dx, 0), Vec(1.0, 0.0));
  shifting::Skillen2013Shifting sh2(params("skillen2013"));
  EXPECT_LT(shifted(sh2, moving, 1e-3).x(), 0.0);
}

/// The edge particle (8, 4) of the lattice, displaced by 0.3 dx into it and moving at 1.5 m/s against the others'
/// 1 m/s: the shift pushes it back out, away from every neighbour, and returns its velocity after the shift.
Vec edge_velocity_after_shift(const std::string& taylor_velocity) {
  const Real dx = 0.01;
  State s = lattice(dx, Vec::Zero(), Vec(1.0, 0.0));
  const std::size_t edge = 8 * 9 + 4;
  s.particles.x[edge] += Vec(-0.3 * dx, 0.0);
  s.particles.v[edge] = Vec(1.5, 0.0);
  kernel::CubicSpline k{Params{}};
  NeighbourSearch search;
  search.build(s.particles.x, s.domain, k.support_radius(s.h), s.pairs);
  sph::update_pair_geometry(s, k, true);
  sph::correct_gradients(s);
  shifting::Lind2012Shifting sh(params("lind2012", ", taylor_velocity: " + taylor_velocity));
  sh.setup(s, k);
  std::vector<std::uint8_t> use(s.particles.size(), 1);
  const Vec before = s.particles.x[edge];
  sh.shift(s, ShiftInput{1e-3, k.support_radius(s.h), use, {}});
  EXPECT_GT(s.particles.x[edge].x() - before.x(), 0.0) << "shifted out of the lattice";
  return s.particles.v[edge];
}

TEST(Shifting, BoundedTaylorVelocityDoesNotAmplifyAnEdgeParticlesExcess) {
  const Vec linear = edge_velocity_after_shift("linear");
  const Vec bounded = edge_velocity_after_shift("bounded");
  EXPECT_GT(linear.x(), 1.5 + 1e-3) << "the linear correction extrapolates the excess over the neighbours";
  EXPECT_EQ(bounded.x(), 1.5) << "bounded: not beyond the largest velocity among it and its neighbours";
  EXPECT_EQ(bounded.y(), 0.0);
}

}  // namespace

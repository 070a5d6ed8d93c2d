/// geometry::front_position: detached grains are skipped, connected tongues and large groups count.
#include <gtest/gtest.h>

#include <cmath>

#include "talus/geometry.hpp"

namespace {

using talus::Real;
using talus::State;
using talus::Vec;

// a 10 x 4 block of material at spacing dx from x = 0, h = 1.3 dx (support 2h = 2.6 dx)
State block() {
  State s;
  s.dx = 0.01;
  s.h = 1.3 * s.dx;
  s.rho0 = 1000.0;
  talus::geometry::fill_rectangle(s.particles, Vec(0.0, 0.0), Vec(0.1, 0.04), s.dx, s.rho0);
  return s;
}

void add(State& s, Real x) { s.particles.add(Vec(x, 0.005), Vec::Zero(), 0.1, s.rho0, talus::Kind::material); }

TEST(FrontPosition, BlockEndsHalfASpacingBeyondItsLastColumn) {
  State s = block();
  EXPECT_NEAR(talus::geometry::front_position(s, 0, 3), 0.1, 1e-12);
  EXPECT_NEAR(talus::geometry::front_position(s, 1, 3), 0.04, 1e-12);
}

TEST(FrontPosition, ManyIsolatedGrainsAheadAreAllSkipped) {
  State s = block();
  for (int k = 1; k <= 20; ++k) add(s, 0.095 + 0.05 * k);  // 20 single grains, 5 dx apart: none touches another
  EXPECT_NEAR(talus::geometry::front_position(s, 0, 3), 0.1, 1e-12);
}

TEST(FrontPosition, ConnectedTongueCounts) {
  State s = block();
  for (int k = 1; k <= 10; ++k) add(s, 0.095 + 0.02 * k);  // a monolayer tongue, grains 2 dx apart (< 2h)
  EXPECT_NEAR(talus::geometry::front_position(s, 0, 3), 0.095 + 0.2 + 0.005, 1e-12);
}

TEST(FrontPosition, DetachedGroupLargerThanStraysCounts) {
  State s = block();
  for (int k = 0; k < 5; ++k) add(s, 0.3 + 0.01 * k);  // a detached clump of 5 > 3: part of the flow (a jet)
  EXPECT_NEAR(talus::geometry::front_position(s, 0, 3), 0.34 + 0.005, 1e-12);
  EXPECT_NEAR(talus::geometry::front_position(s, 0, 5), 0.1, 1e-12);  // 5 allowed strays: skipped
}

TEST(FrontPosition, NoMaterialIsNaN) {
  State s;
  s.dx = s.h = 0.01;
  EXPECT_TRUE(std::isnan(talus::geometry::front_position(s)));
}

}  // namespace

/// geometry::front_position: detached grains are skipped, connected tongues and large groups count.
/// geometry::surface_heights: the deposit surface per bin, one particle enough, strays beyond the front left out.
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

void add(State& s, Real x, Real y = 0.005) { s.particles.add(Vec(x, y), Vec::Zero(), 0.1, s.rho0, talus::Kind::material); }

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

// More strays than the first partial sort holds (64 coordinates): the walk sorts further until it reaches the bulk.
TEST(FrontPosition, HundredsOfStrayGroupsAheadAreAllSkipped) {
  State s = block();
  for (int k = 1; k <= 150; ++k)  // 150 detached triples, 5 dx apart: 450 coordinates ahead of the block
    for (int q = 0; q < 3; ++q) add(s, 0.095 + 0.05 * k, 0.005 + 0.01 * q);
  EXPECT_NEAR(talus::geometry::front_position(s, 0, 3), 0.1, 1e-12);
}

// A connected tongue longer than the first partial sort: one group, which counts.
TEST(FrontPosition, ConnectedTongueLongerThanTheSortedPartCounts) {
  State s = block();
  for (int k = 1; k <= 100; ++k) add(s, 0.095 + 0.02 * k);
  EXPECT_NEAR(talus::geometry::front_position(s, 0, 3), 0.095 + 2.0 + 0.005, 1e-12);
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

TEST(SurfaceHeights, BlockIsFlatAtItsTopAndZeroBeyond) {
  State s = block();  // 4 rows: top particles at y = 0.035, surface at 0.04
  const auto h = talus::geometry::surface_heights(s, 0.0, 15, -1.0, talus::geometry::front_position(s, 0, 3));
  ASSERT_EQ(h.size(), 15u);
  for (int b = 0; b < 10; ++b) EXPECT_NEAR(h[b], 0.04, 1e-12) << "bin " << b;
  for (int b = 10; b < 15; ++b) EXPECT_EQ(h[b], 0.0) << "bin " << b;
}

TEST(SurfaceHeights, ABinHoldingOneParticleOfALayerIsNoHole) {
  // a layer three particles deep whose middle bin holds one particle centre (its neighbours lean over the bin
  // edges, as in a disordered packing): the surface there is that particle's top, not 0
  State s;
  s.dx = 0.01;
  s.h = 1.3 * s.dx;
  s.rho0 = 1000.0;
  const auto put = [&](Real x, Real y) { s.particles.add(Vec(x, y), Vec::Zero(), 0.1, s.rho0, talus::Kind::material); };
  for (int b = 0; b < 5; ++b) {
    if (b == 2) continue;
    for (int r = 0; r < 3; ++r) put((b + 0.5) * s.dx, (r + 0.5) * s.dx);
  }
  put(0.0199, 0.006);  // bin 1, leaning over the edge towards bin 2
  put(0.0301, 0.006);  // bin 3
  put(0.0255, 0.022);  // the one particle of bin 2, top at 0.027
  const auto h = talus::geometry::surface_heights(s, 0.0, 6, -1.0, talus::geometry::front_position(s, 0, 3));
  EXPECT_NEAR(h[2], 0.027, 1e-12);
  EXPECT_NEAR(h[1], 0.03, 1e-12);
  EXPECT_EQ(h[5], 0.0);
}

TEST(SurfaceHeights, StraysBeyondTheFrontAreNotDeposit) {
  State s = block();
  for (int k = 1; k <= 3; ++k) add(s, 0.095 + 0.05 * k);  // three single grains ahead, 5 dx apart
  const Real front = talus::geometry::front_position(s, 0, 3);
  const auto h = talus::geometry::surface_heights(s, 0.0, 30, -1.0, front);
  for (int b = 10; b < 30; ++b) EXPECT_EQ(h[b], 0.0) << "bin " << b;
  // without the cut the grains would show as deposit one spacing high
  const auto all = talus::geometry::surface_heights(s, 0.0, 30, -1.0, 1.0);
  EXPECT_NEAR(all[14], 0.01, 1e-12);
}

// a grain above the deposit with a gap wider than the kernel support 2h between them, and a grain in the air over
// the bare bed, are not connected to the bed; a grain resting on the deposit (one spacing above it) is, and a grain
// in a bin whose own particles leave a gap but whose neighbours bridge it is too
TEST(SurfaceHeights, GrainsDetachedAboveTheDepositAreNotDeposit) {
  State s = block();  // top particles at y = 0.035, surface 0.04
  add(s, 0.045, 0.035 + 5 * s.dx);  // over bin 4, 5 dx above the top row (2h = 2.6 dx)
  add(s, 0.055, 0.045);             // over bin 5, resting on it
  add(s, 0.205, 0.1);               // over bin 20 (bare bed), 10 dx up
  const auto keep = talus::geometry::connected_to_base(s, 0.0, 2.0 * s.h);
  const auto h = talus::geometry::surface_heights(s, 0.0, 30, -1.0, 1.0, &keep);
  EXPECT_NEAR(h[4], 0.04, 1e-12);
  EXPECT_NEAR(h[5], 0.05, 1e-12);
  EXPECT_EQ(h[20], 0.0);
  std::size_t connected = 0;
  for (auto k : keep) connected += k;
  EXPECT_EQ(connected, s.particles.size() - 2);
  // without the mask every grain counts
  EXPECT_NEAR(talus::geometry::surface_heights(s, 0.0, 30, -1.0, 1.0)[20], 0.1 + 0.5 * s.dx, 1e-12);
}

TEST(FrontPosition, NoMaterialIsNaN) {
  State s;
  s.dx = s.h = 0.01;
  EXPECT_TRUE(std::isnan(talus::geometry::front_position(s)));
}

}  // namespace

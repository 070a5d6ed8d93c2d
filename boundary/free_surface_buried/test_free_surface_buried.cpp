// Unit tests of the filtered density criterion (free_surface_buried): on a lattice its flags are the paper's; on a
// disordered block it removes every flag the paper's beta = 0.99 puts three or more rows inside the material and keeps
// the paper's flags within one row of the surface; a wall below the block counts as material; a detached particle
// and the corner particle beside a wall that rises above the surface stay surface.
#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

#include "../../plugins/kernel_cubic_spline/cubic_spline.hpp"
#include "../free_surface_density/free_surface_density.hpp"
#include "free_surface_buried.hpp"
#include "talus/input.hpp"
#include "talus/neighbours.hpp"
#include "talus/sph.hpp"

namespace {

using talus::Kind;
using talus::Real;
using talus::State;
using talus::Vec;

constexpr Real kDx = 0.01, kRho0 = 1600.0;
constexpr int kNx = 30, kNy = 14;

template <class F>
F make(const std::string& yaml) {
  talus::ParamDecl d;
  F::declare(d);
  return F(talus::SceneInput::parse(yaml, "test.yaml").validate("free_surface", d, true));
}

/// pairs, kernel values and summation density of the particles as they stand (what detect() reads)
void refresh(State& s) {
  talus::kernel::CubicSpline kernel{talus::Params{}};
  talus::NeighbourSearch search;
  search.build(s.particles.x, s.domain, kernel.support_radius(s.h), s.pairs);
  talus::sph::update_pair_geometry(s, kernel);
  talus::sph::summation_density(s, kernel.value_at_zero(s.h));
}

struct Block {
  State s;
  std::vector<int> col, row;  // lattice indices of the material particles (-1 for walls)
};

/// kNx x kNy block of material particles at spacing kDx, each coordinate jittered by +-jitter dx; with `bed`, three
/// rows of wall particles below it, wider than the block by three columns each side; optionally one particle far away.
Block block(Real jitter, unsigned seed, bool bed = false, bool stray = false) {
  Block b;
  State& s = b.s;
  s.dx = kDx;
  s.h = 1.3 * kDx;
  s.rho0 = kRho0;
  s.domain.lower = Vec(-1.0, -1.0);
  s.domain.upper = Vec(1.0, 1.0);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<Real> u(-jitter * kDx, jitter * kDx);
  const Real m = kRho0 * kDx * kDx;
  for (int j = 0; j < kNy; ++j)
    for (int i = 0; i < kNx; ++i) {
      s.particles.add(Vec((i + 0.5) * kDx + u(rng), (j + 0.5) * kDx + u(rng)), Vec::Zero(), m, kRho0, Kind::material);
      b.col.push_back(i);
      b.row.push_back(j);
    }
  if (bed)
    for (int j = 1; j <= 3; ++j)
      for (int i = -3; i < kNx + 3; ++i) {
        s.particles.add(Vec((i + 0.5) * kDx, (0.5 - j) * kDx), Vec::Zero(), m, kRho0, Kind::wall);
        b.col.push_back(-1);
        b.row.push_back(-1);
      }
  if (stray) {
    s.particles.add(Vec(0.5, 0.5), Vec::Zero(), m, kRho0, Kind::material);
    b.col.push_back(-1);
    b.row.push_back(-1);
  }
  refresh(s);
  return b;
}

/// distance in lattice rows/columns from the nearest face of the block that is a free surface (the bed face is
/// not one when there is a bed)
int depth(const Block& b, std::size_t a, bool bed) {
  const int i = b.col[a], j = b.row[a];
  int d = std::min({i, kNx - 1 - i, kNy - 1 - j});
  if (!bed) d = std::min(d, j);
  return d;
}

std::vector<std::uint8_t> flags(talus::FreeSurface& fs, State& s) {
  fs.detect(s);
  return s.particles.free_surface;
}

using Buried = talus::boundary::FreeSurfaceBuried;
using Density = talus::boundary::FreeSurfaceDensity;

TEST(FreeSurfaceBuried, FlagsOfALatticeAreThePapers) {
  Block b = block(0.0, 1);
  auto buried = make<Buried>("free_surface: {type: free_surface_buried}");
  auto dens = make<Density>("free_surface: {type: free_surface_density, beta: 0.99}");
  const auto fb = flags(buried, b.s), fd = flags(dens, b.s);
  std::size_t n = 0;
  for (std::size_t a = 0; a < b.col.size(); ++a) {
    EXPECT_EQ(fb[a], fd[a]) << "column " << b.col[a] << " row " << b.row[a];
    if (depth(b, a, false) == 0) {
      EXPECT_EQ(fb[a], 1) << "outer ring, column " << b.col[a] << " row " << b.row[a];
    }
    n += fb[a];
  }
  EXPECT_EQ(n, 2u * (kNx + kNy) - 4 + 4);  // the ring and the four particles diagonally inside its corners
}

TEST(FreeSurfaceBuried, RemovesTheDeepFlagsOfADisorderedBlockAndKeepsThoseAtTheSurface) {
  auto buried = make<Buried>("free_surface: {type: free_surface_buried}");
  auto dens = make<Density>("free_surface: {type: free_surface_density, beta: 0.99}");
  std::size_t deep_density = 0;
  for (unsigned seed = 1; seed <= 5; ++seed) {
    Block b = block(0.1, seed);
    const auto fb = flags(buried, b.s), fd = flags(dens, b.s);
    for (std::size_t a = 0; a < b.col.size(); ++a) {
      const int d = depth(b, a, false);
      EXPECT_LE(fb[a], fd[a]) << "the filter only removes flags";
      if (d >= 3) {
        EXPECT_EQ(fb[a], 0) << "seed " << seed << ": inside, column " << b.col[a] << " row " << b.row[a];
        deep_density += fd[a];
      }
      if (d <= 1) {
        EXPECT_EQ(fb[a], fd[a]) << "seed " << seed << ": surface, column " << b.col[a] << " row " << b.row[a];
      }
    }
  }
  // the case is one the density criterion gets wrong: beta = 0.99 flags particles three or more rows inside
  EXPECT_GT(deep_density, 10u);
}

TEST(FreeSurfaceBuried, AWallCountsAsMaterialAndADetachedParticleIsSurface) {
  Block b = block(0.1, 7, /*bed=*/true, /*stray=*/true);
  auto buried = make<Buried>("free_surface: {type: free_surface_buried}");
  const auto fb = flags(buried, b.s);
  const auto& ps = b.s.particles;
  for (std::size_t a = 0; a < ps.size(); ++a) {
    if (!talus::is_material(ps.kind[a])) {
      EXPECT_EQ(fb[a], 0) << "wall particles are never surface";
    } else if (b.col[a] < 0) {
      EXPECT_EQ(fb[a], 1) << "the detached particle";
    } else if (depth(b, a, true) >= 3) {
      EXPECT_EQ(fb[a], 0) << "inside or on the bed, column " << b.col[a] << " row " << b.row[a];
    }
  }
}

TEST(FreeSurfaceBuried, TheCornerBesideAWallRisingAboveTheSurfaceStaysSurface) {
  // three columns of wall particles left of the block, six rows higher than it (a gate, a symmetry plane)
  Block b = block(0.1, 3);
  State& s = b.s;
  for (int j = 0; j < kNy + 6; ++j)
    for (int i = 1; i <= 3; ++i)
      s.particles.add(Vec((0.5 - i) * kDx, (j + 0.5) * kDx), Vec::Zero(), kRho0 * kDx * kDx, kRho0, Kind::wall);
  refresh(s);
  auto buried = make<Buried>("free_surface: {type: free_surface_buried}");
  auto dens = make<Density>("free_surface: {type: free_surface_density, beta: 0.99}");
  const auto fb = flags(buried, s), fd = flags(dens, s);
  for (std::size_t a = 0; a < b.col.size(); ++a)
    if (b.row[a] >= kNy - 2 && b.col[a] <= 2) {
      EXPECT_EQ(fb[a], fd[a]) << "by the wall, column " << b.col[a] << " row " << b.row[a];
    }
}

TEST(FreeSurfaceBuried, AVoidInsideTheMaterialStaysFlagged) {
  // a strongly disordered block (jitter 0.3 dx) has interior particles below 0.9 rho0 with material all around:
  // they stay free surface (beta_surface is a plain density criterion), only the 0.9-0.99 candidates are filtered
  auto buried = make<Buried>("free_surface: {type: free_surface_buried}");
  std::size_t deep_voids = 0;
  for (unsigned seed = 1; seed <= 5; ++seed) {
    Block b = block(0.3, seed);
    const auto fb = flags(buried, b.s);
    for (std::size_t a = 0; a < b.col.size(); ++a) {
      if (!(b.s.particles.rho_sum[a] < 0.9 * kRho0)) continue;
      EXPECT_EQ(fb[a], 1) << "seed " << seed << ": rho_sum " << b.s.particles.rho_sum[a] / kRho0 << " at column "
                          << b.col[a] << " row " << b.row[a];
      deep_voids += depth(b, a, false) >= 3;
    }
  }
  EXPECT_GT(deep_voids, 0u) << "the case has no void inside the block";
}

TEST(FreeSurfaceBuried, RefusesThresholdsInTheWrongOrder) {
  try {
    make<Buried>("free_surface: {type: free_surface_buried, beta: 0.95, beta_surface: 0.97}");
    FAIL() << "beta_surface > beta accepted";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("beta_surface"), std::string::npos) << e.what();
  }
}

}  // namespace

#include "inclined_layer.hpp"

#include "talus/fields.hpp"

#include <Eigen/LU>

#include <cmath>
#include <numbers>
#include <sstream>

#include "talus/geometry.hpp"
#include "talus/output.hpp"

namespace talus::scenes {

void InclinedLayer::declare(ParamDecl& d) {
  d.real("depth", 0.01, "m", Range::positive(), "layer depth h")
      .real("angle", 25.0, "deg", Range::closed(0.0, 90.0),
            "bed inclination theta (0: a horizontal bed, for the sliding-block test; 90: a vertical wall the layer "
            "slides down, pressed against it only by normal_load)")
      .real("normal_load", 0.0, "m/s^2", Range::non_negative(),
            "an acceleration pressing the layer onto its bed, added to gravity's normal part g cos(theta): the normal "
            "stress on the bed is rho (g cos(theta) + normal_load) h (with angle 90, a block pressed against a "
            "vertical wall with the normal stress rho normal_load h)")
      .integer("resolution", 20, Range::closed(2, 10000), "particles over the depth")
      .real("period", 2.0, "-", Range::closed(0.5, 1000.0), "periodic length along the slope / depth")
      .integer("bed_layers", 4, Range::closed(2, 10), "rows of bed particles (must cover the kernel support)")
      .real("density", 1600.0, "kg/m^3", Range::positive(), "bulk density")
      .real("gravity", 9.81, "m/s^2", Range::positive(), "gravitational acceleration")
      .real("end_time", 1.0, "s", Range::positive(), "simulated time")
      .choice("bed_velocity", "mirrored", {"mirrored", "zero"},
              "velocity the bed particles show in the strain rate and the viscous operator (no-slip walls only): "
              "mirrored: minus the material's along-slope velocity at the mirror image of the particle about the bed "
              "line y = 0 (linear moving-least-squares fit of the material there), so that the velocity profile "
              "continues antisymmetrically through the bed (Morris, Fox & Zhu 1997; Adami, Hu & Adams 2012) and "
              "no-slip holds at y = 0; zero: the bed particles' own velocity 0, which puts the no-slip point inside "
              "the bed and halves the strain rate seen by the first rows")
      .real("initial_surface_velocity", 0.0, "m/s", Range::non_negative(),
            "initial along-slope velocity with surface speed U, shape set by initial_profile; 0 = at rest (to check "
            "that a given profile is a steady state of the discrete equations)")
      .choice("initial_profile", "bagnold", {"bagnold", "plug"},
              "shape of the initial velocity: bagnold: U (1 - (1 - y/h)^(3/2)); plug: U everywhere (a layer sliding "
              "over the no-slip bed: with a rate-independent friction mu its mean velocity falls at (mu cos(theta) - "
              "sin(theta)) g while the base shears, the sliding-block law)")
      .real("perturbation", 0.0, "-", Range::closed(0.0, 0.25),
            "random displacement of the layer's particles at t = 0, uniform in [-perturbation, perturbation] dx per "
            "axis, drawn with `seed`: another realisation of the same layer (the spread of a result over packings); "
            "0 = the regular lattice")
      .integer("seed", 1, Range::closed(0, 4294967295.0), "seed of the perturbation's random numbers (std::mt19937_64)");
}

InclinedLayer::InclinedLayer(const Params& p)
    : depth_(p.real("depth")),
      theta_(p.real("angle") * std::numbers::pi / 180.0),
      period_(p.real("period")),
      rho_(p.real("density")),
      g_(p.real("gravity")),
      load_(p.real("normal_load")),
      end_time_(p.real("end_time")),
      resolution_(p.integer("resolution")),
      bed_layers_(p.integer("bed_layers")),
      mirrored_(p.string("bed_velocity") == "mirrored"),
      u0_(p.real("initial_surface_velocity")),
      plug_(p.string("initial_profile") == "plug"),
      perturbation_(p.real("perturbation")),
      seed_(static_cast<std::uint64_t>(p.integer("seed"))) {}

void InclinedLayer::build(State& s, std::vector<WallSegment>&) {
  s.dx = depth_ / static_cast<Real>(resolution_);
  s.rho0 = rho_;
  s.gravity = g_ * Vec(std::sin(theta_), -std::cos(theta_)) - Vec(0.0, load_);
  const long nx = std::max<long>(6, std::lround(period_ * resolution_));
  const Real L = nx * s.dx;
  const std::size_t n = geometry::fill_rectangle(s.particles, Vec(0, 0), Vec(L, depth_), s.dx, rho_);
  if (perturbation_ > 0) {  // inside the layer by at least (0.5 - perturbation) dx: none starts in the bed
    geometry::perturb(s.particles, 0, n, perturbation_ * s.dx, seed_);
    for (std::size_t i = 0; i < n; ++i) s.particles.x[i][0] = std::fmod(s.particles.x[i][0] + L, L);  // periodic
  }
  for (std::size_t i = 0; i < s.particles.size(); ++i) {
    s.particles.p[i] =
        rho_ * (g_ * std::cos(theta_) + load_) * std::max(0.0, depth_ - 0.5 * s.dx - s.particles.x[i][1]);
    s.particles.v[i][0] =
        plug_ ? u0_ : u0_ * (1.0 - std::pow(std::max(0.0, 1.0 - s.particles.x[i][1] / depth_), 1.5));
  }
  geometry::fill_rectangle(s.particles, Vec(0, -bed_layers_ * s.dx), Vec(L, 0), s.dx, rho_, Kind::wall);
  s.domain.lower = Vec(0, -(bed_layers_ + 2) * s.dx);
  s.domain.upper = Vec(L, 3 * depth_);
  s.domain.periodic[0] = true;
  if (mirrored_) {
    s.particles.add_vector(fields::shear_velocity, false);
    update(s);
  }
}

bool InclinedLayer::update(State& s) {
  if (!mirrored_) return false;
  auto& ps = s.particles;
  auto& sv = ps.vector(fields::shear_velocity);
  // Linear MLS fit u(x) = c0 + c . (x - x_m) of the material's along-slope velocity around the mirror point x_m of
  // each bed particle, weight (1 - r/R)^4 (1 + 4 r/R) (Wendland C2) with R = 2.5 dx: exact for linear profiles, so
  // a uniform shear continues through the bed unchanged. Only material below the deepest mirror point + R enters.
  const Real R = 2.5 * s.dx, ytop = (bed_layers_ + 0.5) * s.dx + R;
  near_.clear();
  for (std::size_t i = 0; i < ps.size(); ++i)
    if (is_material(ps.kind[i]) && ps.x[i][1] < ytop) near_.push_back(i);
  for (std::size_t w = 0; w < ps.size(); ++w) {
    if (is_material(ps.kind[w])) continue;
    const Vec xm(ps.x[w][0], -ps.x[w][1]);
    Eigen::Matrix<Real, 3, 3> A = Eigen::Matrix<Real, 3, 3>::Zero();
    Eigen::Matrix<Real, 3, 1> b = Eigen::Matrix<Real, 3, 1>::Zero();
    for (std::size_t f : near_) {
      const Vec d = s.domain.difference(ps.x[f], xm);
      const Real q = d.norm() / R;
      if (q >= 1.0) continue;
      const Real om = 1.0 - q, wgt = om * om * om * om * (1.0 + 4.0 * q);
      const Eigen::Matrix<Real, 3, 1> phi(1.0, d[0] / s.dx, d[1] / s.dx);
      A.noalias() += wgt * phi * phi.transpose();
      b.noalias() += wgt * ps.v[f][0] * phi;
    }
    Real u = 0.0;
    const Real det = A.determinant();
    if (A(0, 0) > 0.0 && std::abs(det) > 1e-6 * A(0, 0) * A(0, 0) * A(0, 0)) u = (A.inverse() * b)[0];
    else if (A(0, 0) > 0.0) u = b[0] / A(0, 0);  // too few neighbours for a linear fit: Shepard
    sv[w] = Vec(-u, 0.0);  // tangential no-slip by antisymmetry; the normal component stays the wall's (0)
  }
  return false;
}

void InclinedLayer::diagnostics(const State& s, Columns& c) {
  Real top = 0, mean = 0;
  std::size_t nt = 0, n = 0;
  for (std::size_t i = 0; i < s.particles.size(); ++i) {
    if (!is_material(s.particles.kind[i])) continue;
    mean += s.particles.v[i][0], ++n;
    if (s.particles.x[i][1] > depth_ - s.dx) top += s.particles.v[i][0], ++nt;
  }
  c.emplace_back("surface_velocity", nt ? top / nt : 0.0);
  c.emplace_back("mean_velocity", n ? mean / n : 0.0);
}

void InclinedLayer::results(const State& s, Columns& r, const std::filesystem::path& dir) {
  const long nb = resolution_ + 2;
  std::vector<Real> sum(nb, 0.0);
  std::vector<long> cnt(nb, 0);
  Real vmax = 0, vn = 0, mean = 0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < s.particles.size(); ++i) {
    if (!is_material(s.particles.kind[i])) continue;
    const long b = std::clamp<long>(static_cast<long>(std::floor(s.particles.x[i][1] / s.dx)), 0, nb - 1);
    sum[b] += s.particles.v[i][0];
    ++cnt[b];
    vmax = std::max(vmax, s.particles.v[i].norm());
    vn = std::max(vn, std::abs(s.particles.v[i][1]));
    mean += s.particles.v[i][0], ++n;
  }
  std::ostringstream o;
  o << "z,u,count\n";
  Real surface = 0;
  for (long b = 0; b < nb; ++b)
    if (cnt[b] > 0) {
      o << (b + 0.5) * s.dx << ',' << sum[b] / cnt[b] << ',' << cnt[b] << '\n';
      if (b == resolution_ - 1) surface = sum[b] / cnt[b];
    }
  write_file_atomic(dir / "velocity_profile.csv", o.str());
  r.emplace_back("surface_velocity", surface);
  r.emplace_back("mean_velocity", n ? mean / n : 0.0);
  r.emplace_back("max_speed", vmax);
  r.emplace_back("max_normal_speed", vn);
  r.emplace_back("depth", depth_);
  r.emplace_back("dx", s.dx);
}

}  // namespace talus::scenes

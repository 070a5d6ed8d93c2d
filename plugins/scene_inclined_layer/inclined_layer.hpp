#pragma once
/// Uniform granular layer on a rough inclined bed, periodic along the slope (GDR MiDi 2004, Eur. Phys. J. E 14:341;
/// Jop, Forterre & Pouliquen 2006):
/// with mu(I) it accelerates to the steady Bagnold profile u(z) = (2/3)(I_theta/d) sqrt(g cos(theta))
/// [h^(3/2) - (h - z)^(3/2)]; with tan(theta) < mu_s it must stay at rest.
///
/// Input:  scene: {type: inclined_layer, depth: 0.01, angle: 25, resolution: 20, period: 2, density: 1600, end_time: 1}
/// Frame: x along the bed (down-slope, periodic with length period*depth), y normal to it; gravity g (sin, -cos),
/// plus `normal_load` along -y (a layer pressed onto its bed, e.g. a block against a vertical wall at angle 90).
/// The rough bed is made by the scene itself: `bed_layers` rows of dummy particles at rest below y = 0 (the boundary
/// plug-in's `layers` does not apply here, since the bed has no ends). With a no-slip boundary the bed particles show
/// the mirrored velocity of the material in the shear sums (`bed_velocity`, the particle field "shear_velocity"). The layer starts at rest with p = rho g cos(theta)
/// (h - dx/2 - y).
/// Output: velocity_profile.csv (z, mean u_x of the particles in bins of width dx, count) at the end; the reference
/// solution needs the rheology's parameters, so it is computed by the test/plot script from summary.json.
/// Results: surface_velocity (mean u_x of the top bin), mean_velocity, max_speed, max_normal_speed.
#include <vector>

#include "talus/params.hpp"
#include "talus/scene.hpp"

namespace talus::scenes {

class InclinedLayer : public Scene {
 public:
  static void declare(ParamDecl& d);
  explicit InclinedLayer(const Params& p);
  void build(State& s, std::vector<WallSegment>& walls) override;
  /// bed_velocity = mirrored: writes the bed particles' "shear_velocity" (mirror image of the material, see declare)
  bool update(State& s) override;
  Real end_time() const override { return end_time_; }
  void diagnostics(const State& s, Columns& c) override;
  void results(const State& s, Columns& r, const std::filesystem::path& dir) override;

  void save(CheckpointWriter& w) const override { w.put("inclined_layer.near", near_); }
  void load(CheckpointReader& r) override { r.get("inclined_layer.near", near_); }

 private:
  Real depth_, theta_, period_, rho_, g_, load_, end_time_;
  long resolution_, bed_layers_;
  bool mirrored_;
  Real u0_;
  bool plug_ = false;
  Real perturbation_ = 0;
  std::uint64_t seed_ = 1;
  std::vector<std::size_t> near_;
};

}  // namespace talus::scenes

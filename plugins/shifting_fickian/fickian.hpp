#pragma once
/// Fickian particle shifting after the corrector (Lind, Xu, Stansby & Rogers 2012, J. Comput. Phys. 231:1499;
/// Skillen, Lind, Stansby & Rogers 2013, Comput. Methods Appl. Mech. Engrg. 265:163):
///   dr_a = -D grad C_a,  grad C_a = sum_b V_b (1 + R (W_ab / W(dx))^n) grad_a W_ab,  |dr_a| <= max_shift dx,
/// with D = diffusion h^2 (lind2012) or D = shift_number h |v_a| dt (skillen2013, no shift at rest). Free-surface
/// particles and material particles within the support of one are shifted along the surface only (normal
/// n = L_a sum_b V_b grad W, Marrone et al. 2010), not at all, or like interior ones (`surface`). Velocity and
/// pressure are carried to the new position, f += dr . grad f (`taylor_correction`), the velocity kept within the
/// range of the particle's and its neighbours' velocities (`taylor_velocity`: bounded, Barth & Jespersen 1989).
/// The sums use the pair data at x*, which differs from x^{n+1} by dt^2 |grad p| / (2 rho).
#include <vector>

#include "talus/params.hpp"
#include "talus/shifting.hpp"

namespace talus::shifting {

/// Options both Fickian models have.
struct FickianOptions {
  Real tensile_r = 0.2, max_shift = 0.1;
  int tensile_n = 4;
  enum class Surface { none, tangential, full } surface = Surface::tangential;
  bool walls_tangential = false;
  bool taylor = true;
  bool taylor_bounded = true;  ///< taylor_velocity = bounded: velocity correction limited to the neighbours' range
  static void declare(ParamDecl& d);
  static FickianOptions parse(const Params& p);
};

/// The shifting step for a diffusion coefficient `Model::coefficient(h, |v_a|, dt)` (inlined in the pair loop).
template <class Model>
class Fickian : public Shifting {
 public:
  explicit Fickian(const Params& p) : opt_(FickianOptions::parse(p)), model_(p) {}
  void setup(const State& s, const Kernel& kernel) override;
  void shift(State& s, const ShiftInput& in) override;

 private:
  FickianOptions opt_;
  Model model_;
  Real w_dx_ = 1.0;  ///< W(dx)
  std::vector<std::uint8_t> near_surface_;
  std::vector<Vec> dr_, v_;
  std::vector<Real> p_;
};

/// lind2012: D = diffusion h^2 per step.
struct Lind2012 {
  Real diffusion;
  explicit Lind2012(const Params& p) : diffusion(p.real("diffusion")) {}
  Real coefficient(Real h, Real /*speed*/, Real /*dt*/) const { return diffusion * h * h; }
};
/// skillen2013: D = shift_number h |v_a| dt.
struct Skillen2013 {
  Real shift_number;
  explicit Skillen2013(const Params& p) : shift_number(p.real("shift_number")) {}
  Real coefficient(Real h, Real speed, Real dt) const { return shift_number * h * speed * dt; }
};

class Lind2012Shifting : public Fickian<Lind2012> {
 public:
  using Fickian::Fickian;
  static void declare(ParamDecl& d);
};
class Skillen2013Shifting : public Fickian<Skillen2013> {
 public:
  using Fickian::Fickian;
  static void declare(ParamDecl& d);
};

/// No shifting.
class NoShifting : public Shifting {
 public:
  static void declare(ParamDecl&) {}
  explicit NoShifting(const Params&) {}
  void shift(State&, const ShiftInput&) override {}
};

}  // namespace talus::shifting

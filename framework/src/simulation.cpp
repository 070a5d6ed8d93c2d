// The ISPH time loop. Equation numbers refer to He & Liang, "Study on the runout of granular columns with SPH methods".
#include "talus/simulation.hpp"

#include <unistd.h>

#include <Eigen/LU>  // 2x2 determinant and inverse (shifting)
#include <Eigen/QR>  // least squares of the Anderson mixing (stress.pressure_anderson_depth)

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <numeric>
#include <sstream>

#include "talus/boundary.hpp"
#include "talus/kernel.hpp"
#include "talus/output.hpp"
#include "talus/plugin.hpp"
#include "talus/pressure_solver.hpp"
#include "talus/rheology.hpp"
#include "talus/scene.hpp"
#include "talus/sph.hpp"
#include "complementarity.hpp"
#include "implicit_stress.hpp"
#include "values_stamp.hpp"

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace talus {

// ------------------------------------------------------------------------------------------- framework parameters
std::vector<std::pair<std::string, ParamDecl>> framework_blocks() {
  std::vector<std::pair<std::string, ParamDecl>> b;
  ParamDecl sph;
  sph.real("smoothing_ratio", 1.3, "-", Range::closed(0.8, 3.0), "smoothing length over particle spacing, h/dx")
      .real("neighbour_skin", 0.05, "-", Range::closed(0.0, 1.0),
            "Verlet skin as a fraction of the kernel support; the list is rebuilt when a particle moved half of it. "
            "Small, because a flowing collapse moves ~0.1 support per CFL step and rebuilds at every step anyway "
            "(0.15: 1117 rebuilds in 1248 steps), while every skin pair costs in every pair loop (measured on the "
            "a = 2 collapse at 64 across: 0.05 is 20% faster than 0.15)")
      .integer("sort_interval", 20, Range::closed(1, 1e9), "re-sort particles by cell every this many list rebuilds")
      .boolean("gradient_correction", true, "use the corrected kernel gradient L_a grad W_ab (eqs. 7-8)")
      .choice("escape", "remove_detached", {"remove_detached", "fail"},
              "a material particle outside the domain: remove_detached removes it if it has no material neighbour "
              "within the kernel support (a grain ejected from the flow, e.g. off the end of the bed) and counts it "
              "in summary.json (escaped: particles, mass, mass_fraction); fail stops the run. A particle that leaves "
              "together with its neighbours always stops the run")
      .real("correction_floor", 0.25, "-", Range::closed(0.0, 1.0),
            "eigenvalues of the correction matrix B (eq. 8) below this are raised to it, so L = B^-1 amplifies a "
            "gradient at most ~1/floor (0.25: up to a corner's quarter support); 0 = eq. 8 as it stands, which "
            "lets particles with one or two neighbours be ejected")
      .real("laplacian_regularisation", 0.01, "-", Range::open(0.0, 1.0),
            "eta^2/h^2 in the denominator |x_ab|^2 + eta^2 of the approximate Laplacian (eq. 19)")
      .choice("pressure_gradient", "difference", {"symmetric", "difference"},
              "symmetric: sum_b m_b (p_a/rho_a^2 + p_b/rho_b^2) gradW_c (eq. 16); difference: "
              "sum_b V_b (p_b - p_a) gradW_c / rho_a, exact for linear pressure and free of the spurious force "
              "2 p_a sum_b V_b gradW_c near a free surface")
      .choice("laplacian", "first_order", {"approximate", "first_order"},
              "approximate: eq. 19 as it stands; first_order: eq. 19 minus its first-moment defect "
              "(sum_b c_ab x_ab) . grad p_a with grad p from the latest pressure, so that linear pressure fields are "
              "reproduced where the support is truncated (free surface); the matrix is unchanged");
  b.emplace_back("sph", sph);
  ParamDecl time;
  time.real("end_time", 0.0, "s", Range::non_negative(), "simulated time limit; 0 = the scene's own limit")
      .real("cfl", 0.3, "-", Range::open_closed(0.0, 1.0),
            "CFL number: dt <= cfl h / max|v|. Measured (docs/benchmarks_collapse.md): a = 2 at 32 across, "
            "0.1 / 0.2 / 0.3 / 0.4 -> runout 2.58 / 2.46 / 2.53 / 2.43 d_i (no trend: the particle-scale scatter); "
            "dam break front error 20.9% at 0.2 and 20.4% at 0.3; 0.3 takes 30% fewer steps at 64 across. The dam "
            "break diverges at 0.1 (docs/verification.md)")
      .real("viscous_number", 0.125, "-", Range::open_closed(0.0, 1.0),
            "viscous limit: dt <= viscous_number rho h^2 / eta_max (explicit stress)")
      .real("force_number", 0.25, "-", Range::open_closed(0.0, 1.0), "body-force limit: dt <= force_number sqrt(h/|g|)")
      .real("dt_max", 1e-3, "s", Range::positive(), "largest time step")
      .real("dt_min", 1e-9, "s", Range::positive(), "a step below this stops the run with a diagnosis")
      .integer("max_steps", 100000000, Range::closed(1, 1e12), "step limit");
  b.emplace_back("time", time);
  ParamDecl out;
  out.real("interval", 0.05, "s", Range::non_negative(), "simulated time between VTK frames; 0 = first and last only")
      .real("diagnostics_interval", 0.0, "s", Range::non_negative(),
            "simulated time between rows of diagnostics.csv; 0 = every 10 steps")
      .boolean("vtk", true, "write VTK frames (.vtu + .pvd)")
      .boolean("csv_frames", false, "also write each frame as CSV (frames/particles_NNNNN.csv) for scripts")
      .real("flowing_speed", 0.01, "m/s", Range::non_negative(),
            "VTK field `flowing`: 1 on material particles faster than this, 0 on static ones and on walls; 0 = no "
            "such field");
  b.emplace_back("output", out);
  ParamDecl ppe;
  ppe.real("max_residual", 1e-4, "-", Range::open(0.0, 1.0),
           "a non-converged pressure solve is accepted (and counted) if its relative residual is below this; "
           "above it the run stops with a diagnosis")
      .boolean("no_tension", false,
               "clamp negative material pressures to 0 after each solve (as MPS, Koshizuka & Oka 1996): water at a "
               "free surface cannot pull; off keeps the projection exact")
      .choice("no_tension_method", "clamp", {"clamp", "complementarity"},
              "how projection.no_tension is imposed: clamp: negative pressures set to 0 after the solve (their "
              "neighbours keep the values solved next to the tension); complementarity: the unilateral problem "
              "p >= 0, A p - b >= 0, p (A p - b) = 0 (granular matter resists compression, not dilation; Narain, "
              "Golas & Lin 2010) by a primal-dual active set: particles with p < 0 become p = 0 (allowed to dilate), "
              "those whose row then asks for compression are released, re-solved until the set is unchanged")
      .integer("complementarity_iterations", 8, Range::closed(1, 100),
               "largest number of extra solves of no_tension_method = complementarity per step; the clamp is "
               "applied to what remains negative after the last")
      .choice("source", "divergence", {"divergence", "density_invariant", "mixed"},
              "source of the pressure Poisson equation, L p = S with L = div(grad p / rho) (eq. 19) and eps_a = "
              "(rho*_a - rho_ref) / rho_ref the error of the summation density at the intermediate positions (the "
              "density of the free-surface test, eq. 24; rho_ref = the summation density of a full lattice of "
              "spacing dx, rho0 to 5e-5 for the cubic spline at h = 1.3 dx): divergence: S = div(v*) / dt (eq. 18, "
              "the paper's); density_invariant: S = -alpha eps_a / dt^2 (Shao & Lo 2003 with alpha = 1; measured: "
              "diverges on the hydrostatic tank settling from zero pressure at alpha 0.05, 0.5 and 1, either "
              "density_error); mixed: S = div(v*) / dt - alpha eps_a / dt^2 (Asai, Aly, Sonoda & Sakai 2012, "
              "J. Appl. Math. 2012:139583: divergence-free velocity plus a relaxed density-invariance condition, so "
              "that density errors do not accumulate). With the trapezoidal position update (eq. 21) a step's "
              "pressure removes about alpha / 2 of eps_a and the velocity divergence it leaves another alpha / 2 in "
              "the next step: linearised, eps decays as (1 - alpha)^n")
      .choice("density_correction", "none", {"none", "position"},
              "position: after the corrector, the density error of the summation density at x* (projection."
              "density_error, the part projection.density_relaxation = alpha of it) is removed by moving particles, "
              "not by a pressure: A psi = alpha eps_a / dt^2 (the matrix of eq. 19, p = 0 on the free surface, "
              "walls as a zero-flux boundary), x_a -= dt^2 grad psi_a / rho_a (Hu & Adams 2007, J. Comput. Phys. "
              "226:2244, second projection). The velocity and the pressure are left as the divergence projection "
              "made them (so stress.implicit_forcing = pressure_balanced balances the weight only). Needs source: "
              "divergence and dummy walls outside the pressure equation")
      .real("max_correction", 0.1, "dx", Range::open_closed(0.0, 1.0),
            "projection.density_correction = position: largest displacement of a particle per step, in particle "
            "spacings (larger ones are scaled down and counted)")
      .real("density_relaxation", 0.05, "-", Range::open_closed(0.0, 1.0),
            "alpha of projection.source = density_invariant or mixed: about the fraction of the density error "
            "corrected per step (relaxation time about dt / alpha)")
      .choice("density_error", "compression", {"compression", "signed"},
              "which density errors the density term corrects: compression: eps_a > 0 only; signed: eps_a of either "
              "sign (Asai et al. 2012 as written). A particle whose kernel support is cut by the free surface but "
              "which is not flagged (rho* >= beta rho0) has a summation-density deficit that is not an expansion; "
              "signed pulls it inward (measured: the disordered hydrostatic tank, beta 0.9, diverges after 1.4 s at "
              "alpha 0.02 from an unflagged surface particle at rho* = 0.905 rho0), compression leaves expanded "
              "regions as they are (the same tank expands by 0.3%)");
  b.emplace_back("projection", ppe);
  ParamDecl stress;
  stress.choice("integration", "explicit", {"explicit", "implicit"},
                "explicit: eq. 14 as it stands, dt limited by the viscous number; implicit: the diffusive part "
                "div(eta grad v) backward Euler with eta frozen over the step, the rest of eq. 14 explicit "
                "(needed for granular static regions, where eta = mu p / |gamma_dot| is huge)")
      .choice("remainder", "transpose", {"explicit", "none", "transpose"},
              "implicit only: transpose: add div(eta (grad v)^T) explicitly (v^n, the step's eta; difference-form "
              "divergence of the tensor with corrected gradients), the part of div(eta gamma_dot) = div tau that "
              "the implicit div(eta grad v) leaves out where eta varies (default since session 11); none: "
              "generalised-Newtonian div(eta grad v) only (the default up to session 10); explicit: add eq. 14 "
              "minus the Morris operator (both with v^n), so the converged operator is eq. 14")
      .real("max_residual", 1e-4, "-", Range::open(0.0, 1.0), "implicit solve: accepted relative residual")
      .choice("balance_at_walls", "difference", {"difference", "material_gradient"},
              "pressure_balanced only, the lagged pressure gradient of particles with wall neighbours: difference: "
              "the corrector's difference form with the dummy pressures; material_gradient: the gradient from the "
              "material neighbours alone, renormalised over them (eq. 8 with that subset; the difference form where "
              "that subset is degenerate). The dummy pressures carry the projection's Neumann term rho (v*.n) / dt "
              "of the step before, which is no part of the weight the forcing should balance (measured on a "
              "resting deposit: removes a 1-3 cm/s oscillation beside the symmetry plane, docs/granular.md)")
      .integer("picard_iterations", 0, Range::closed(0, 10),
               "implicit only: after the backward-Euler solve with eta frozen at its start-of-step value, re-evaluate "
               "the strain rate and the rheology from the solved velocity (with the lagged pressure impulse removed: "
               "the estimate of the step's end velocity) and solve again, this many times (fixed-point / Picard "
               "iterations on eta(v^{n+1}); each costs one strain rate, one rheology call and one viscous solve). "
               "0: eta lagged one step, first order in dt with a constant set by how fast |gamma_dot| changes "
               "(docs/granular.md, time-step convergence)")
      .integer("pressure_iterations", 0, Range::closed(0, 20),
               "implicit only: couple the backward-Euler viscous step and the projection within the step. After the "
               "pressure solve, the viscous step is solved again forced with g - grad p / rho (p the step's own "
               "pressure, the corrector's gradient at x*; grad p / rho added back after the solve), and the pressure "
               "equation again with that velocity, this many times (block Gauss-Seidel on the coupled step, Uzawa with "
               "the pressure equation as the Schur-complement approximation). Split (0), the viscous solve takes the "
               "gravity impulse before the projection and, where eta is large, holds part of the weight by shear: a "
               "resting deposit's pressure carries 52-75% of its weight and its interior sits at yield and creeps "
               "(docs/granular.md, the creep of the deposits). Each iteration costs one viscous and one pressure solve. "
               "Measured on a horizontal layer at rest (pressure / overburden; 0.44 split): with the defaults below "
               "(incremental form, viscous term 1, Anderson depth 8) 0.74 / 0.75 / 0.86 / 0.98 / 0.99 at 1 / 2 / 4 / "
               "8 / 16 iterations; session 13's plain sweeps (form full, viscous term 0, depth 0) 0.67 / 0.76 at 2 / 8 "
               "(docs/granular.md, the coupled step)")
      .choice("pressure_iteration_form", "incremental", {"incremental", "full"},
              "stress.pressure_iterations > 0, the pressure equation of each iteration: incremental: for the change "
              "of pressure, source div(v')/dt + L p^k (v' = v* - dt grad p^k / rho), so that at the fixed point div v' "
              "is what the source asks whatever the mismatch between eq. 19's L and the divergence of the corrector's "
              "gradient; full: the split step's equation again with the re-solved v* (session 13)")
      .real("pressure_iteration_viscous_term", 1.0, "-", Range::closed(0.0, 4.0),
            "stress.pressure_iterations > 0: factor c of the viscous part of the pressure update, p -= c eta div(v') "
            "after each re-solved pressure equation (v' the viscous solve's velocity with the step's pressure "
            "gradient taken off; Cahouet & Chabard 1988, the inverse Schur complement of the unsteady Stokes step "
            "~ (rho / dt) L^-1 + eta). The pressure equation alone corrects only the inertial part, and where eta "
            "is large (a resting deposit) the iterations then stall; 0 = the pressure equation alone. It vanishes "
            "at the fixed point (div v' = 0). Default 1 with the incremental form, 0 with the full form unless "
            "given (the full form with c = 1 diverged on a layer at rest within 15 steps with every wall pressure)")
      .integer("pressure_anderson_depth", 8, Range::closed(0, 8),
               "stress.pressure_iterations > 1: Anderson acceleration of the coupling iterations (Walker & Ni 2011, "
               "SIAM J. Numer. Anal. 49:1715; for a linear fixed-point map it is GMRES on it): each sweep's pressure is "
               "replaced by the combination of the last m + 1 sweeps that minimises the change they make (least "
               "squares over the material particles), except after the last sweep. 0 = plain sweeps")
      .real("pressure_iteration_tolerance", 0.0, "-", Range::closed_open(0.0, 1.0),
            "stress.pressure_iterations > 0: stop the coupling iterations of a step once a sweep changes the "
            "material pressure by less than this, relative (|p_k+1 - p_k| / |p_k+1|, 2-norms over the material "
            "unknowns); stress.pressure_iterations is then the most a step may take. 0 = always that many. The "
            "change of each step's last sweep and the sweeps taken are in diagnostics.csv (coupling_change, "
            "coupling_iterations; the change is inf where the sweep left no material pressure but changed it) and "
            "summary.json (coupled_step) whatever the tolerance: with a fixed count the "
            "convergence the count reaches falls as eta dt / (rho dx^2) grows (docs/granular.md, the coupled step)")
      .real("solver_tolerance", 1e-6, "-", Range::open(0.0, 1.0),
            "implicit only: relative residual at which the viscous solve stops (replaces the pressure solver's "
            "tolerance for that solve; the pressure solve keeps its own). 1e-6 against 1e-8: 25% fewer iterations, the "
            "static-layer creep speed unchanged to 4 digits")
      .choice("implicit_forcing", "gravity", {"gravity", "pressure_balanced"},
              "implicit only, the forcing of the backward-Euler viscous solve: gravity: v + dt g (the pressure comes "
              "after, in the projection); pressure_balanced: v + dt (g - grad p^n / rho), the lagged pressure "
              "gradient added back after the solve (incremental splitting, Goda 1979), so that a stiff viscous "
              "operator with no-slip walls does not absorb the part of the gravity impulse that the pressure "
              "balances (measured: a static layer carried 35% of its weight by viscosity, not by pressure)")
      .choice("surface_pressure", "half_layer", {"half_layer", "zero", "overburden"},
              "pressure the rheology sees on free-surface particles: half_layer: max(p, rho0 |g| dx / 2), the "
              "overburden at the centre of a surface particle, whose Dirichlet p = 0 sits dx / 2 below the true "
              "surface; zero: the PPE's p = 0 as it stands, which makes a layer one or two particles thick "
              "frictionless (pressure-dependent laws only; the PPE and the corrector are unchanged); overburden: "
              "the PPE's Dirichlet value on a free-surface particle is rho0 max(0, -g.n) dx / 2 (n its outward "
              "normal), the weight of the half spacing between it and the true surface, so that p = 0 holds at the "
              "surface and every pressure (not only the surface row's) carries that overburden; with the default "
              "difference pressure gradient the corrector sees the same gradients, only the rheology (and the "
              "reported pressure) change")
      .real("side_wall_width", 0.0, "m", Range::non_negative(),
            "width W of a quasi-2D channel whose two smooth side walls rub on the flow (Jop, Forterre & Pouliquen "
            "2005): every material particle is slowed by the Coulomb force per unit mass 2 mu_w p / (rho W) against "
            "its velocity (never past rest), p the pressure its friction law sees. 0 (default): plane strain, no "
            "side walls, as in the seed paper")
      .real("side_wall_friction_angle", 0.0, "deg", Range::closed_open(0.0, 90.0),
            "wall friction angle phi_w, mu_w = tan phi_w, of the side walls (grains on glass or Perspex: measure "
            "it); must be given when side_wall_width > 0");
  b.emplace_back("stress", stress);
  ParamDecl shift;
  shift.boolean("enabled", true, "shift particles after each step along -grad C (Fickian shifting)")
      .choice("model", "skillen2013", {"lind2012", "skillen2013"},
              "diffusion coefficient: lind2012: D = diffusion h^2 per step (Lind et al. 2012); skillen2013: "
              "D = shift_number h |v_a| dt (Skillen et al. 2013), no shift at rest")
      .real("diffusion", 0.5, "-", Range::closed(0.0, 5.0), "lind2012: D / h^2 (Lind et al. 2012: 0.5)")
      .real("shift_number", 2.0, "-", Range::closed(0.0, 20.0),
            "skillen2013: A in D = A h |v| dt (Skillen et al. 2013: 1 to 6, typically 2)")
      .real("tensile_r", 0.2, "-", Range::closed(0.0, 1.0),
            "R of the anti-clustering term: grad C_a = sum_b V_b (1 + R (W_ab / W(dx))^n) grad_a W_ab (Lind 2012: "
            "0.2)")
      .integer("tensile_n", 4, Range::closed(1, 8), "n of the anti-clustering term (Lind et al. 2012: 4)")
      .real("max_shift", 0.1, "-", Range::open_closed(0.0, 1.0), "largest shift per step as a fraction of dx")
      .choice("surface", "tangential", {"tangential", "none", "full"},
              "free-surface particles and material particles within the kernel support of one: tangential = "
              "shifted along the surface only (Lind et al. 2012), none = not shifted, full = like interior ones")
      .boolean("taylor_correction", true,
               "carry velocity and pressure to the shifted position: f += dr . grad f (corrected gradient)");
  b.emplace_back("shifting", shift);
  return b;
}

namespace {

using Clock = std::chrono::steady_clock;

/// Accumulates wall time per named stage.
class StageTimes {
 public:
  struct Scope {
    StageTimes& t;
    std::string name;
    Clock::time_point start = Clock::now();
    ~Scope() { t.add(name, std::chrono::duration<double>(Clock::now() - start).count()); }
  };
  Scope time(const char* name) { return Scope{*this, name}; }
  void add(const std::string& name, double s) {
    auto it = std::find_if(order_.begin(), order_.end(), [&](auto& e) { return e.first == name; });
    if (it == order_.end()) order_.emplace_back(name, s);
    else it->second += s;
  }
  const std::vector<std::pair<std::string, double>>& all() const { return order_; }

 private:
  std::vector<std::pair<std::string, double>> order_;
};

json value_json(const Value& v) {
  if (auto d = std::get_if<double>(&v)) return *d;
  if (auto i = std::get_if<long long>(&v)) return *i;
  if (auto b = std::get_if<bool>(&v)) return *b;
  if (auto s = std::get_if<std::string>(&v)) return *s;
  if (auto l = std::get_if<std::vector<double>>(&v)) return *l;
  json t = json::object();
  for (const auto& [k, e] : std::get<std::shared_ptr<Table>>(v)->entries) t[k] = value_json(e);
  return t;
}

json params_json(const Params& p) {
  json j = json::object();
  for (const auto& [k, v] : p.values()) {
    // nested keys "a.b" -> {"a": {"b": ...}}
    json* cur = &j;
    std::stringstream ss(k);
    std::vector<std::string> parts;
    for (std::string s; std::getline(ss, s, '.');) parts.push_back(s);
    for (std::size_t i = 0; i + 1 < parts.size(); ++i) cur = &(*cur)[parts[i]];
    (*cur)[parts.back()] = value_json(v);
  }
  return j;
}

std::string fmt(double v, int prec = 4) {
  std::ostringstream o;
  o << std::setprecision(prec) << v;
  return o.str();
}

}  // namespace

// ------------------------------------------------------------------------------------------------------- driver
struct Simulation::Impl {
  const SceneInput& input;
  const Registry& registry;
  RunOptions options;

  // modules
  std::unique_ptr<Scene> scene;
  std::unique_ptr<Kernel> kernel;
  std::unique_ptr<Rheology> rheology;
  std::unique_ptr<Boundary> boundary;
  std::unique_ptr<FreeSurface> free_surface;
  std::unique_ptr<PressureSolver> solver;
  json modules_json = json::object();
  Params stress_p;
  std::unique_ptr<PressureSolver> viscous_solver;  // implicit stress: its own instance (own cache) of the solver
  SparseSystem M;                                 // implicit stress matrix, pattern of A
  std::vector<Vec> rhs_v, morris_v;
  std::vector<Real> work_b, work_x;
  bool implicit_stress = false;
  std::size_t implicit_solves = 0, implicit_nonconverged = 0;
  long long implicit_iterations = 0;
  Params sph_p, time_p, out_p, proj_p, shift_p;

  State s;
  NeighbourSearch search;
  std::vector<Vec> x_at_build;  // positions when the Verlet list was built
  std::size_t rebuilds = 0;
  bool need_rebuild = true;
  Real support = 0.0, skin = 0.0;

  // work arrays
  std::vector<Vec> x0, v0, vstar;
  std::vector<std::uint8_t> shear_use;  // particles that enter velocity-gradient / stress sums
  std::vector<Real> divergence, rhs;
  SparseSystem A;
  std::vector<std::size_t> pair_slot;  // CSR value index of each pair (a,b)
  std::vector<std::size_t> diag_slot;

  // time-step bookkeeping
  Real end_time = 0.0;
  std::map<std::string, std::size_t> dt_limit_count;
  std::vector<Real> dt_history;
  Real last_dt_cfl = 0, last_dt_visc = 0, last_dt_force = 0, last_dt_rheology = 0;
  std::string last_limit;
  // pressure solves
  std::size_t ppe_solves = 0, ppe_nonconverged = 0;
  long long ppe_iterations_total = 0;
  int ppe_iterations_max = 0, last_iterations = 0;
  Real last_residual = 0.0, worst_residual = 0.0;
  double solver_setup_s = 0.0, solver_solve_s = 0.0;

  StageTimes times;
  std::size_t initial_material = 0;
  Real initial_mass = 0.0;

  Impl(const SceneInput& in, const Registry& reg, RunOptions opt) : input(in), registry(reg), options(std::move(opt)) {}

  template <class Family>
  std::unique_ptr<Family> make(const std::string& block, const std::string& fallback) {
    const std::string type = input.type_of(block, fallback);
    const RegistryEntry& e = registry.find(Family::family, type);
    ParamDecl d;
    e.declare(d);
    Params p = input.validate(block, d, true);
    auto m = registry.create<Family>(type, p);
    modules_json[block] = {{"family", Family::family}, {"name", type},          {"plugin", e.plugin},
                           {"version", e.version},     {"source", e.source},    {"fingerprint", e.fingerprint},
                           {"parameters", params_json(p)}};
    return m;
  }

  void create_modules() {
    std::vector<std::string> allowed{"plugins", "scene",   "kernel", "rheology", "boundary", "free_surface",
                                     "pressure_solver"};
    for (auto& [name, decl] : framework_blocks()) allowed.push_back(name);
    input.check_top_level(allowed);
    for (auto& [name, decl] : framework_blocks()) {
      Params p = input.validate(name, decl, false);
      modules_json[name] = {{"family", "framework"}, {"parameters", params_json(p)}};
      if (name == "sph") sph_p = p;
      else if (name == "time") time_p = p;
      else if (name == "output") out_p = p;
      else if (name == "projection") proj_p = p;
      else if (name == "stress") stress_p = p;
      else if (name == "shifting") shift_p = p;
    }
    scene = make<Scene>("scene", "");
    kernel = make<Kernel>("kernel", "cubic_spline");
    rheology = make<Rheology>("rheology", "newtonian");
    boundary = make<Boundary>("boundary", "dummy_particles");
    free_surface = make<FreeSurface>("free_surface", "free_surface_density");
    solver = make<PressureSolver>("pressure_solver", "eigen");
    implicit_stress = stress_p.string("integration") == "implicit";
    pressure_iterations_ = static_cast<int>(stress_p.integer("pressure_iterations"));
    symmetric_pressure_gradient_ = sph_p.string("pressure_gradient") == "symmetric";
    anderson_depth_ = static_cast<int>(stress_p.integer("pressure_anderson_depth"));
    incremental_iterations_ = stress_p.string("pressure_iteration_form") == "incremental";
    viscous_term_ = stress_p.real("pressure_iteration_viscous_term");
    // the viscous term belongs to the incremental form; with the full form it is opt-in (c = 1 diverges there)
    if (!incremental_iterations_ && !stress_p.given("pressure_iteration_viscous_term")) viscous_term_ = 0.0;
    coupling_tolerance_ = stress_p.real("pressure_iteration_tolerance");
    if (pressure_iterations_ > 0 && !implicit_stress)
      throw InputError("stress.pressure_iterations = " + std::to_string(pressure_iterations_) +
                       " couples the implicit viscous step with the projection; it needs stress.integration = "
                       "implicit (got " + stress_p.string("integration") + ")");
    if (!rheology->stress_is_viscous() && implicit_stress && stress_p.string("remainder") != "explicit")
      throw InputError("rheology '" + rheology->name() + "' carries a stress state (tau is not eta gamma_dot): "
                       "stress.integration = implicit with stress.remainder = " + stress_p.string("remainder") +
                       " would replace it by a viscosity; use stress.integration = explicit, or stress.remainder = "
                       "explicit (eta is then the law's damping viscosity, solved implicitly)");
    surface_half_layer_ = stress_p.string("surface_pressure") == "half_layer";
    remainder_explicit_ = stress_p.string("remainder") == "explicit";
    remainder_transpose_ = stress_p.string("remainder") == "transpose";
    remove_escaped_ = sph_p.string("escape") == "remove_detached";
    surface_overburden_ = stress_p.string("surface_pressure") == "overburden";
    side_wall_width_ = stress_p.real("side_wall_width");
    side_wall_mu_ = std::tan(stress_p.real("side_wall_friction_angle") * std::numbers::pi / 180.0);
    if (side_wall_width_ > 0.0 && !(side_wall_mu_ > 0.0))
      throw InputError("stress.side_wall_width = " + std::to_string(side_wall_width_) +
                       " m needs stress.side_wall_friction_angle in (0, 90) deg (the side walls' friction angle), got " +
                       std::to_string(stress_p.real("side_wall_friction_angle")));
    if (implicit_stress) {
      const std::string type = input.type_of("pressure_solver", "eigen");
      ParamDecl d;
      registry.find(PressureSolver::family, type).declare(d);
      Params vp = input.validate("pressure_solver", d, true);
      // the velocity needs fewer digits than the pressure: the solve stops at stress.solver_tolerance when the
      // solver has a tolerance key
      if (vp.has("tolerance"))
        vp.set("tolerance", Value(stress_p.real("solver_tolerance")), true, "stress.solver_tolerance");
      viscous_solver = registry.create<PressureSolver>(type, vp);
    }
  }

  // ---------------------------------------------------------------------------------------------------- set-up
  void build() {
    std::vector<WallSegment> walls;
    scene->build(s, walls);
    if (!(s.dx > 0) || !(s.rho0 > 0)) throw RunError("scene '" + scene->name() + "' set no particle spacing/density");
    s.h = sph_p.real("smoothing_ratio") * s.dx;
    boundary->build(walls, s);
    // the incremental coupled step forms L p^k from particle pressures; walls evaluated per pair have none
    if (pressure_iterations_ > 0 && incremental_iterations_ && walls_pressure_per_pair())
      throw InputError("stress.pressure_iterations with stress.pressure_iteration_form = incremental needs walls whose "
                       "pressure is a particle value; boundary.pressure = neumann_pairwise keeps a wall pressure per "
                       "pair (use stress.pressure_iteration_form = full, or another boundary.pressure)");
    rheology->setup(s);
    support = kernel->support_radius(s.h);
    skin = sph_p.real("neighbour_skin") * support;
    end_time = time_p.real("end_time") > 0 ? time_p.real("end_time") : scene->end_time();
    initial_material = s.particles.count(Kind::material);
    for (std::size_t i = 0; i < s.particles.size(); ++i)
      if (is_material(s.particles.kind[i])) initial_mass += s.particles.m[i];
    if (initial_material == 0) throw RunError("scene '" + scene->name() + "' created no material particles");
    setup_shifting();
    laplacian_first_order_ = sph_p.string("laplacian") == "first_order";
    no_tension_ = proj_p.boolean("no_tension");
    complementarity_ = no_tension_ && proj_p.string("no_tension_method") == "complementarity";
    complementarity_max_ = static_cast<int>(proj_p.integer("complementarity_iterations"));
    const std::string& source = proj_p.string("source");
    source_divergence_ = source != "density_invariant";
    source_density_ = source != "divergence";
    density_alpha_ = proj_p.real("density_relaxation");
    const std::string& density_error = proj_p.string("density_error");
    density_signed_ = density_error == "signed";
    position_correction_ = proj_p.string("density_correction") == "position";
    if (position_correction_ && source != "divergence")
      throw InputError("projection.density_correction = position corrects the density by moving particles; it "
                       "needs projection.source = divergence (got '" + source + "', which corrects it by a pressure "
                       "already)");
    if (position_correction_ && boundary->pressure_in_ppe())
      throw InputError("projection.density_correction = position needs walls outside the pressure equation "
                       "(boundary.pressure other than ppe)");
    rho_ref_ = lattice_density();
  }

  /// Summation density of a particle inside an unbounded square lattice of spacing dx and particle mass
  /// rho0 dx^2 (the scenes' start): the reference the density term of the PPE source measures errors against, so that
  /// the lattice itself is not a density error (it differs from rho0 by the kernel's discrete normalisation error).
  Real lattice_density() const {
    const int k = static_cast<int>(std::ceil(support / s.dx)) + 1;
    std::vector<Real> r;
    for (int i = -k; i <= k; ++i)
      for (int j = -k; j <= k; ++j)
        if (i != 0 || j != 0) r.push_back(s.dx * std::hypot(Real(i), Real(j)));
    std::vector<Real> w(r.size()), dw(r.size());
    kernel->evaluate(r, s.h, w, dw);
    Real sum = kernel->value_at_zero(s.h);
    for (Real v : w) sum += v;
    const Real rho = s.rho0 * s.dx * s.dx * sum;
    return rho > 0 ? rho : s.rho0;
  }

  // -------------------------------------------------------------------------------------------- neighbour list
  void update_neighbours() {
    auto& ps = s.particles;
    if (!need_rebuild) {
      Real maxd2 = 0.0;
      for (std::size_t i = 0; i < ps.size(); ++i) maxd2 = std::max(maxd2, s.domain.difference(ps.x[i], x_at_build[i]).squaredNorm());
      need_rebuild = 4.0 * maxd2 > skin * skin;
    }
    if (!need_rebuild) return;
    auto t = times.time("neighbours");
    if (rebuilds % static_cast<std::size_t>(sph_p.integer("sort_interval")) == 0) {
      std::vector<Index> perm = search.cell_order(ps.x, s.domain, support + skin);
      ps.permute(perm);
      ++ordering_counter_;
    }
    search.build(ps.x, s.domain, support + skin, s.pairs);
    x_at_build = ps.x;
    ++rebuilds;
    need_rebuild = false;
    build_pattern();
  }

  /// CSR pattern of the pressure matrix: every Verlet pair plus the diagonal, columns sorted. Rebuilt only with the
  /// neighbour list, so between rebuilds the solver sees the same pattern (pattern_id) and only new values.
  void build_pattern() {
    const std::size_t n = s.particles.size();
    const auto& P = s.pairs;
    if (n != A.n) ++ordering_counter_;  // particles added (release stage) or removed: rows mean other particles
    A.ordering_id = ordering_counter_;
    A.n = n;
    A.row_ptr.resize(n + 1);
    A.col.resize(P.pairs() + n);
    A.val.assign(P.pairs() + n, 0.0);
    pair_slot.resize(P.pairs());
    diag_slot.resize(n);
    // row a holds a's pairs and its diagonal, so it starts at offset[a] + a: the rows fill independently
    const auto nn = static_cast<std::ptrdiff_t>(n);
#pragma omp parallel for schedule(static)
    for (std::ptrdiff_t ai = 0; ai < nn; ++ai) {
      const auto a = static_cast<std::size_t>(ai);
      std::size_t k = P.offset[a] + a;
      A.row_ptr[a] = static_cast<int>(k);
      bool diag_done = false;
      for (std::size_t q = P.offset[a]; q < P.offset[a + 1]; ++q) {
        if (!diag_done && P.j[q] > a) {
          diag_slot[a] = k;
          A.col[k++] = static_cast<int>(a);
          diag_done = true;
        }
        pair_slot[q] = k;
        A.col[k++] = static_cast<int>(P.j[q]);
      }
      if (!diag_done) {
        diag_slot[a] = k;
        A.col[k++] = static_cast<int>(a);
      }
    }
    A.row_ptr[n] = static_cast<int>(P.pairs() + n);
    A.pattern_id = search.graph_id();
  }

  void refresh_geometry(std::span<const std::uint8_t> use) {
    auto t = times.time("kernel_and_correction");
    const bool correct = sph_p.boolean("gradient_correction");
    sph::update_pair_geometry(s, *kernel, correct);
    if (correct) sph::correct_gradients(s, use, {}, sph_p.real("correction_floor"));
  }

  // ---------------------------------------------------------------------------------------------- the physics
  /// Which particles enter the velocity-gradient and stress-divergence sums: material always, walls if no-slip, except
  /// boundary particles the boundary marked free-slip in the particle field "free_slip" (symmetry planes).
  void mark_shear_participants() {
    auto& ps = s.particles;
    shear_use.resize(ps.size());
    const bool walls = boundary->in_shear_sums();
    const std::vector<Real>* free_slip = ps.has_scalar("free_slip") ? &ps.scalar("free_slip") : nullptr;
    for (std::size_t i = 0; i < ps.size(); ++i)
      shear_use[i] = is_material(ps.kind[i]) || (walls && !(free_slip && (*free_slip)[i] != 0.0));
    // the velocity boundary particles show in the strain rate and the viscous operator: the particle field
    // "shear_velocity" when a module provides it (a no-slip wall mirrored about the wall line, Morris, Fox & Zhu
    // 1997 / Adami, Hu & Adams 2012, so that the material's velocity gradient continues through the wall), else
    // their own (wall) velocity. Positions and the PPE keep the wall velocity.
    shear_v_ = ps.v;
    if (walls && ps.has_vector("shear_velocity")) {
      const auto& sv = ps.vector("shear_velocity");
      for (std::size_t i = 0; i < ps.size(); ++i)
        if (!is_material(ps.kind[i])) shear_v_[i] = sv[i];
    }
  }
  std::vector<Vec> shear_v_, grad_p_lag_;

  /// Eq. 23: gamma_dot_a = sum_b V_b [(v_b - v_a) (x) gradW_c_ab + gradW_c_ab (x) (v_b - v_a)].
  void compute_strain_rate() {
    auto t = times.time("strain_rate");
    auto& ps = s.particles;
    const auto& P = s.pairs;
    const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(ps.size());
    // stress.remainder = transpose needs the velocity gradient itself (transpose_stress), not only its symmetric part
    const bool keep = remainder_transpose_ || s.velocity_gradient_wanted;
    if (keep) s.velocity_gradient.resize(ps.size());
#pragma omp parallel for schedule(static)
    for (std::ptrdiff_t a = 0; a < n; ++a) {
      Mat g = Mat::Zero();
      if (shear_use[a]) {
        for (std::size_t q = P.offset[a]; q < P.offset[a + 1]; ++q) {
          const Index b = P.j[q];
          if (!shear_use[b]) continue;
          const Vec dv = (shear_v_[b] - shear_v_[a]) * (ps.m[b] / ps.rho[b]);
          g.noalias() += dv * P.gradW_c[q].transpose();
        }
      }
      ps.strain_rate[a] = g + g.transpose();
      if (keep) s.velocity_gradient[a] = g;
    }
  }

  /// The pressure particle i's friction is computed with: on free-surface particles (flags of the last projection)
  /// with stress.surface_pressure = half_layer at least the overburden of half a particle layer, rho0 |g| dx / 2,
  /// instead of the Dirichlet p = 0 (overburden: the PPE's surface value already is the overburden); on boundary
  /// particles in the shear sums the particle field "shear_pressure" when a module provides it (dummy_particles'
  /// friction_pressure: wall_line); else the solved pressure.
  Real friction_pressure(std::size_t i, const std::vector<Real>* shear_pressure) const {
    const auto& ps = s.particles;
    if (is_material(ps.kind[i]))
      return surface_half_layer_ && ps.free_surface[i] ? std::max(ps.p[i], 0.5 * s.rho0 * s.gravity.norm() * s.dx)
                                                       : ps.p[i];
    return shear_pressure && shear_use[i] ? (*shear_pressure)[i] : ps.p[i];
  }

  void compute_stress() {
    auto t = times.time("rheology");
    auto& ps = s.particles;
    // the rheology sees friction_pressure (surface particles, boundary particles with a "shear_pressure"); the
    // solved pressure is put back right after the call
    friction_saved_.clear();
    const std::vector<Real>* shear_pressure = ps.has_scalar("shear_pressure") ? &ps.scalar("shear_pressure") : nullptr;
    for (std::size_t i = 0; i < ps.size(); ++i) {
      const Real pf = friction_pressure(i, shear_pressure);
      if (pf != ps.p[i]) friction_saved_.emplace_back(i, ps.p[i]), ps.p[i] = pf;
    }
    rheology->stress(s);
    for (const auto& [i, p] : friction_saved_) ps.p[i] = p;
    for (std::size_t i = 0; i < ps.size(); ++i)
      if (!shear_use[i]) ps.tau[i].setZero(), ps.eta[i] = 0.0;
  }

  /// Adaptive time step from the CFL, viscous (explicit stress) and body-force limits; records which one binds.
  Real stable_time_step() {
    const auto& ps = s.particles;
    Real vmax = 0.0, etamax = 0.0;
    for (std::size_t i = 0; i < ps.size(); ++i) {
      if (!is_material(ps.kind[i])) continue;
      vmax = std::max(vmax, ps.v[i].norm());
      etamax = std::max(etamax, ps.eta[i]);
    }
    const Real inf = std::numeric_limits<Real>::infinity();
    last_dt_cfl = vmax > 0 ? time_p.real("cfl") * s.h / vmax : inf;
    last_dt_visc = etamax > 0 && !implicit_stress ? time_p.real("viscous_number") * s.rho0 * s.h * s.h / etamax : inf;
    const Real g = s.gravity.norm();
    last_dt_force = g > 0 ? time_p.real("force_number") * std::sqrt(s.h / g) : inf;
    Real dt = time_p.real("dt_max");
    last_limit = "dt_max";
    if (last_dt_cfl < dt) dt = last_dt_cfl, last_limit = "cfl";
    if (last_dt_visc < dt) dt = last_dt_visc, last_limit = "viscous";
    if (last_dt_force < dt) dt = last_dt_force, last_limit = "force";
    last_dt_rheology = rheology->max_time_step(s);  // the law's own limit (infinity for most)
    if (last_dt_rheology < dt) dt = last_dt_rheology, last_limit = "rheology";
    if (s.time + dt > end_time && end_time > s.time) {
      dt = end_time - s.time;
      if (dt < 1e-12) dt = 1e-12;
      last_limit = "end_time";
    }
    if (dt < time_p.real("dt_min"))
      throw RunError("time step " + fmt(dt) + " s fell below time.dt_min = " + fmt(time_p.real("dt_min")) +
                     " s (limits: cfl " + fmt(last_dt_cfl) + " s, viscous " + fmt(last_dt_visc) + " s, force " +
                     fmt(last_dt_force) + " s, rheology " + fmt(last_dt_rheology) + " s; max speed " + fmt(vmax) +
                     " m/s, max effective viscosity " + fmt(etamax) + " Pa s)" +
                     (last_limit == "viscous" ? "; the explicit viscous limit binds: use stress.integration=implicit"
                                              : ""));
    ++dt_limit_count[last_limit];
    return dt;
  }

  /// Eqs. 11-14: v* = v + dt (g + sum_b m_b (tau_b/rho_b^2 + tau_a/rho_a^2) . gradW_c_ab); eq. 13 for x*.
  void predict(Real dt) {
    auto t = times.time("predictor");
    auto& ps = s.particles;
    const auto& P = s.pairs;
    const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(ps.size());
    vstar.resize(ps.size());
    x0 = ps.x;
    v0 = ps.v;
#pragma omp parallel for schedule(static)
    for (std::ptrdiff_t a = 0; a < n; ++a) {
      if (!is_material(ps.kind[a])) {
        vstar[a] = ps.v[a];
        continue;
      }
      Vec f = s.gravity;
      const Mat ta = ps.tau[a] / (ps.rho[a] * ps.rho[a]);
      for (std::size_t q = P.offset[a]; q < P.offset[a + 1]; ++q) {
        const Index b = P.j[q];
        if (!shear_use[b]) continue;
        f.noalias() += ps.m[b] * (ps.tau[b] / (ps.rho[b] * ps.rho[b]) + ta) * P.gradW_c[q];
      }
      vstar[a] = ps.v[a] + dt * f;
    }
    if (implicit_stress) solve_implicit_stress(dt);
    if (side_wall_width_ > 0.0) side_wall_friction(dt);
    for (std::size_t a = 0; a < ps.size(); ++a) {
      if (is_material(ps.kind[a])) ps.x[a] = x0[a] + 0.5 * dt * (v0[a] + vstar[a]);
      else ps.x[a] = x0[a] + dt * ps.v[a];  // walls move with their own velocity (gates)
    }
    ps.v = vstar;
  }

  /// Side walls of a quasi-2D channel (stress.side_wall_width > 0; Jop, Forterre & Pouliquen 2005, J. Fluid Mech. 541):
  /// each of the two walls a distance W apart exerts the Coulomb stress mu_w sigma_n with sigma_n = p (the normal stress
  /// of the plane-strain model on a plane parallel to the flow), so a particle's slab of width W loses the speed
  /// dt 2 mu_w p / (rho W) per step against its velocity, backward in the sense that it stops at rest instead of
  /// reversing (Coulomb: a resting particle is held by up to that force). p is the pressure the rheology saw this step
  /// (friction_pressure).
  void side_wall_friction(Real dt) {
    auto& ps = s.particles;
    const Real k = 2.0 * side_wall_mu_ / side_wall_width_;
    const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(ps.size());
#pragma omp parallel for schedule(static)
    for (std::ptrdiff_t a = 0; a < n; ++a) {
      if (!is_material(ps.kind[a])) continue;
      const Real p = std::max(friction_pressure(static_cast<std::size_t>(a), nullptr), Real(0));
      const Real speed = vstar[a].norm();
      if (speed > 0.0) vstar[a] *= std::max(Real(0), 1.0 - dt * k * p / (ps.rho[a] * speed));
    }
  }
  Real side_wall_width_ = 0.0, side_wall_mu_ = 0.0;

  /// Semi-implicit stress (see implicit_stress.hpp): vstar holds the explicit prediction v + dt (g + eq. 14) on entry;
  /// the Morris part is moved to the left-hand side and solved backward Euler.
  void solve_implicit_stress(Real dt) {
    auto t = times.time("implicit_stress");
    auto& ps = s.particles;
    const std::size_t n = ps.size();
    const Real eps2 = sph_p.real("laplacian_regularisation") * s.h * s.h;
    if (M.pattern_id != A.pattern_id || M.n != A.n) {
      M.n = A.n;
      M.row_ptr = A.row_ptr;
      M.col = A.col;
      M.val.assign(A.val.size(), 0.0);
      M.pattern_id = A.pattern_id;
      M.ordering_id = A.ordering_id;
    }
    rhs_v.resize(n);
    morris_v.resize(n);
    const bool remainder = remainder_explicit_;
    if (remainder) detail::morris_viscous(s, shear_use, eps2, shear_v_, morris_v);
    const bool transpose = remainder_transpose_;
    if (transpose) transpose_stress(transpose_f_);
    // pressure_balanced: the lagged pressure gradient (difference form, as the corrector; pairs at x^n)
    const bool balanced = stress_p.string("implicit_forcing") == "pressure_balanced";
    const int picard = static_cast<int>(stress_p.integer("picard_iterations"));
    if (balanced || picard > 0) {  // (Picard: the end-of-step estimate v* - dt grad p^n / rho needs it too)
      grad_p_lag_.assign(n, Vec::Zero());
      const auto& P = s.pairs;
      const bool material_only = stress_p.string("balance_at_walls") == "material_gradient";
      const auto nn = static_cast<std::ptrdiff_t>(n);
#pragma omp parallel for schedule(static)
      for (std::ptrdiff_t ai = 0; ai < nn; ++ai) {
        const auto a = static_cast<std::size_t>(ai);
        if (!is_material(ps.kind[a])) continue;
        if (material_only) {
          bool wall_neighbour = false;
          for (std::size_t q = P.offset[a]; q < P.offset[a + 1] && !wall_neighbour; ++q)
            wall_neighbour = !is_material(ps.kind[P.j[q]]);
          if (wall_neighbour) {
            const Vec gm = sph::material_gradient(s, a, ps.p);
            if (gm.squaredNorm() > 0.0) { grad_p_lag_[a] = gm / ps.rho[a]; continue; }
          }
        }
        Vec g = Vec::Zero();
        for (std::size_t q = P.offset[a]; q < P.offset[a + 1]; ++q) {
          const Index b = P.j[q];
          if (per_pair_walls_ && !is_material(ps.kind[b])) continue;  // pairwise wall pressures are not kept
          g.noalias() += (ps.m[b] / ps.rho[b]) * (ps.p[b] - ps.p[a]) * P.gradW_c[q];
        }
        grad_p_lag_[a] = g / ps.rho[a];
      }
    }
    for (std::size_t a = 0; a < n; ++a) {
      if (!is_material(ps.kind[a])) continue;
      // explicit: v + dt (g + eq14); implicit Morris part removed from it (remainder) or eq. 14 dropped (none)
      rhs_v[a] = remainder ? Vec(vstar[a] + dt * morris_v[a]) : Vec(ps.v[a] + dt * s.gravity);
      if (transpose) rhs_v[a] += dt * transpose_f_[a];
      if (balanced) rhs_v[a] -= dt * grad_p_lag_[a];
    }
    if (pressure_iterations_ > 0) {  // the forcing without any pressure, for couple_pressure()
      rhs_base_ = rhs_v;
      if (balanced)
        for (std::size_t a = 0; a < n; ++a)
          if (is_material(ps.kind[a])) rhs_base_[a] += dt * grad_p_lag_[a];
    }
    viscous_solve_once(dt, eps2);
    // Picard iterations on eta: the strain rate of the solved velocity, less the pressure impulse the projection will
    // take off (lagged: grad p^n; with pressure_balanced forcing the solve already excludes it), at x^n. shear_v_
    // is rebuilt by mark_shear_participants at the next step, so its material entries need no restoring.
    for (int k = 0; k < picard; ++k) {
      for (std::size_t a = 0; a < n; ++a)
        if (is_material(ps.kind[a])) shear_v_[a] = balanced ? vstar[a] : Vec(vstar[a] - dt * grad_p_lag_[a]);
      compute_strain_rate();
      compute_stress();
      viscous_solve_once(dt, eps2);
    }
    if (balanced)
      for (std::size_t a = 0; a < n; ++a)
        if (is_material(ps.kind[a])) vstar[a] += dt * grad_p_lag_[a];
  }

  /// stress.remainder = transpose: out_a = div(eta (grad v)^T)_a / rho_a for material particles, with the velocity
  /// gradient of the step's strain rate (s.velocity_gradient, eq. 23 before symmetrisation; the pairs and corrected
  /// gradients are still those it used) and the rheology's eta. div(eta gamma_dot) = div(eta grad v) + div(eta (grad v)^T); the
  /// implicit Morris operator is the first term, this is the second (for constant eta and div v = 0 it vanishes).
  /// T = eta (grad v)^T; div T by the difference form sum_b V_b (T_b - T_a) gradW_c (exact for linear T).
  void transpose_stress(std::vector<Vec>& out) {
    auto& ps = s.particles;
    const auto& P = s.pairs;
    const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(ps.size());
    transpose_T_.resize(ps.size());
#pragma omp parallel for schedule(static)
    for (std::ptrdiff_t a = 0; a < n; ++a)
      transpose_T_[a] = shear_use[a] ? Mat(ps.eta[a] * s.velocity_gradient[a].transpose()) : Mat(Mat::Zero());
    out.assign(ps.size(), Vec::Zero());
#pragma omp parallel for schedule(static)
    for (std::ptrdiff_t a = 0; a < n; ++a) {
      if (!is_material(ps.kind[a])) continue;
      Vec f = Vec::Zero();
      for (std::size_t q = P.offset[a]; q < P.offset[a + 1]; ++q) {
        const Index b = P.j[q];
        if (!shear_use[b]) continue;
        f.noalias() += (ps.m[b] / ps.rho[b]) * ((transpose_T_[b] - transpose_T_[a]) * P.gradW_c[q]);
      }
      out[a] = f / ps.rho[a];
    }
  }
  std::vector<Mat> transpose_T_;
  std::vector<Vec> transpose_f_;

  /// One backward-Euler viscous solve with the current eta: rhs_v in, vstar out; counted and checked.
  void viscous_solve_once(Real dt, Real eps2) {
    detail::ImplicitStressStats st = detail::implicit_viscous_solve(
        s, shear_use, eps2, dt, pair_slot, diag_slot, M, *viscous_solver, rhs_v, shear_v_, vstar, work_b, work_x,
        [this](SparseSystem& sys) { viscous_stamp_(sys, values_counter_); });  // the same for both components
    ++implicit_solves;
    implicit_iterations += st.iterations;
    if (!st.converged) {
      ++implicit_nonconverged;
      if (!(st.residual <= stress_p.real("max_residual")))
        throw RunError("implicit stress solve did not converge at step " + std::to_string(s.step) + " (t = " +
                       fmt(s.time) + " s): relative residual " + fmt(st.residual));
    }
  }

  /// Eqs. 17-19 at the intermediate positions: A p = -div(v*)/dt, A = -(approximate Laplacian, eq. 19), p = 0 on
  /// free-surface particles. projection.source = mixed adds the relaxed density-invariance term of Asai et al. (2012,
  /// J. Appl. Math. 2012:139583), A p = -div(v*)/dt + alpha (rho*_a - rho_ref) / (rho_ref dt^2) on material rows,
  /// rho* the summation density at x* (computed for the free-surface test); density_invariant keeps that term only
  /// (Shao & Lo 2003). Departure from the paper, off by default: README, "Where Talus departs".
  /// Boundary particles are unknowns with the same source, their divergence computed with the wall velocity: the
  /// velocity jump between material and wall is seen from both sides of the wall line, and leaving out the wall side
  /// halves the pressure that stops the material (measured: 53% of hydrostatic).
  void assemble_pressure_equation(Real dt) {
    auto t = times.time("assembly");
    auto& ps = s.particles;
    const auto& P = s.pairs;
    const std::size_t n = ps.size();
    const bool walls_in_ppe = boundary->pressure_in_ppe();
    if (!walls_in_ppe) boundary->set_pressure(s);
    const Real eta2 = sph_p.real("laplacian_regularisation") * s.h * s.h;
    rhs.assign(n, 0.0);
    divergence.assign(n, 0.0);
    // unknown: material not on the free surface, and boundary particles when walls are in the PPE
    std::vector<std::uint8_t>& unknown = unknown_;
    unknown.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      unknown[i] = is_material(ps.kind[i]) ? !ps.free_surface[i] : walls_in_ppe;
      // the Dirichlet value of the free surface must be in place before the rows of its neighbours are assembled
      if (is_material(ps.kind[i]) && ps.free_surface[i]) ps.p[i] = surface_overburden_ ? surface_value(i) : 0.0;
    }
    const bool first_order = laplacian_first_order_;
    const std::ptrdiff_t nn = static_cast<std::ptrdiff_t>(n);
    per_pair_walls_ = walls_pressure_per_pair();
    if (per_pair_walls_) wall_extension(dt);
    const bool per_pair = per_pair_walls_;
    const bool incremental = increment_;  // never with per-pair walls: refused at build()
#pragma omp parallel for schedule(static)
    for (std::ptrdiff_t a = 0; a < nn; ++a) {
      Real diag = 0.0, known = 0.0, div = 0.0, wall_source = 0.0, wall_c = 0.0, wall_cdp = 0.0;
      Real lap_old = 0.0;  // incremental: (L p^k)_a = -sum_b c_ab (p_b - p_a), the matrix's own operator on p^k
      Vec k = Vec::Zero(), grad_p = Vec::Zero();  // first moment sum_b c_ab x_ab and lagged grad p (first_order)
      Vec s_a = Vec::Zero();                      // sum_b V_b gradW_c_ab: how grad p_a depends on p_a itself
      for (std::size_t q = P.offset[a]; q < P.offset[a + 1]; ++q) {
        const Index b = P.j[q];
        const Real c = laplacian_coefficient(static_cast<std::size_t>(a), q, eta2);
        const bool wall_pair = per_pair && is_material(ps.kind[a]) && !is_material(ps.kind[b]);
        if (first_order) {
          k.noalias() += c * P.xab[q];
          const Real dp = wall_pair ? wall_dp_[q] : ps.p[b] - ps.p[a];
          grad_p.noalias() += (ps.m[b] / ps.rho[b]) * dp * P.gradW_c[q];
          if (!wall_pair) s_a.noalias() += (ps.m[b] / ps.rho[b]) * P.gradW_c[q];
        }
        if (wall_pair) {
          // p_b = p_a + dp_ab, the wall's pressure as a's own extension (blended below)
          A.val[pair_slot[q]] = 0.0;
          wall_c += c;
          wall_cdp += c * wall_dp_[q];
          continue;
        }
        // c < 0; row a of A = -L: A_aa = -sum c, A_ab = c (b unknown); known p_b moves to the right-hand side.
        diag -= c;
        if (unknown[a] && unknown[b]) A.val[pair_slot[q]] = c;
        else {
          A.val[pair_slot[q]] = 0.0;
          if (unknown[a]) known += c * ps.p[b];  // p_b is known (0 on the free surface, or set by the boundary)
        }
        // walls with known (extrapolated) pressure carry the no-penetration condition in that pressure; they do not
        // enter the divergence (v_b = v_a), or the wall would be counted twice
        if (incremental) lap_old -= c * (ps.p[b] - ps.p[a]);
        if (walls_in_ppe || is_material(ps.kind[b])) {
          if (incremental) {  // div(v'), v' = v* - dt grad p^k / rho (gp_ is 0 on wall particles)
            const Vec vb = is_material(ps.kind[b]) ? Vec(ps.v[b] - dt * gp_[b]) : ps.v[b];
            div += (ps.m[b] / ps.rho[b]) * (vb - (ps.v[a] - dt * gp_[a])).dot(P.gradW_c[q]);
          } else {
            div += (ps.m[b] / ps.rho[b]) * (ps.v[b] - ps.v[a]).dot(P.gradW_c[q]);
          }
        }
      }
      if (wall_c != 0.0) {
        // Implicit (flux) form: c (p_a - p_w|a) = -c dp_aw, the exact Neumann condition; it leaves a row whose support
        // is mostly wall (the tip of a film on the bed: material share of the diagonal 0.34, against 0.67 along a
        // straight wall and 0.42 in a corner) nearly undetermined, and a splash then diverges. Such rows take the
        // wall pressure from the previous p_a instead (a Dirichlet value, p_w|a = p_a^old + dp_aw), blended with
        // theta = material share between kWallShareLagged and kWallShareImplicit.
        const Real share = diag / (diag - wall_c);
        const Real theta =
            std::clamp((share - kWallShareLagged) / (kWallShareImplicit - kWallShareLagged), Real(0), Real(1));
        wall_source = theta * wall_cdp;
        diag -= (1.0 - theta) * wall_c;
        if (unknown[a]) known += (1.0 - theta) * (wall_c * ps.p[a] + wall_cdp);
      }
      divergence[a] = div;
      if (unknown[a]) {
        A.val[diag_slot[a]] = diag;
        // first_order: L p - k_a . grad p_a vanishes for every linear p, also where the support is truncated
        // (free surface); with grad p lagged by one step the matrix stays the symmetric eq.-19 operator
        // The lagged term feeds p_a back into itself with the gain |k . s_a| / |sum c| (0.003 on the second row of a
        // lattice, 0.47 on a surface row): where it exceeds kFirstOrderGain the correction is scaled down to that gain,
        // so the lag converges (an unflagged particle on a disordered surface otherwise runs away).
        Real correction = 0.0;
        if (first_order) {
          const Real gain = std::abs(k.dot(s_a)) / diag;
          correction = k.dot(grad_p) * (gain > kFirstOrderGain ? kFirstOrderGain / gain : 1.0);
        }
        // projection.source: A p = -S, S = div(v*)/dt (divergence, mixed) - alpha eps_a/dt^2 (density_invariant,
        // mixed); the density term is applied to material rows only (a wall particle's support is cut by the wall)
        Real source = source_divergence_ ? div / dt : 0.0;
        // incremental: L p^{k+1} - corr(p^k) = S(v') + L p^k - corr(p^k), i.e. L (p^{k+1} - p^k) = S(v')
        if (incremental) source += lap_old - correction;
        if (source_density_ && is_material(ps.kind[a]))
          source -= density_alpha_ * corrected_density_error(static_cast<std::size_t>(a)) / (dt * dt);
        rhs[a] = -source - known - correction - wall_source;
      } else {
        A.val[diag_slot[a]] = 1.0;
        rhs[a] = ps.p[a];  // the Dirichlet value set above (free surface) or by the boundary
      }
    }
    // an unknown row with no coupling (isolated particle) would make A singular: pin it to p = 0
    for (std::size_t a = 0; a < n; ++a)
      if (unknown[a] && !(A.val[diag_slot[a]] > 0.0)) A.val[diag_slot[a]] = 1.0, rhs[a] = 0.0;
    pressure_stamp_(A, values_counter_);  // the coupled step's sweeps re-assemble the same matrix: same id
  }
  /// eps_a = (rho*_a - rho_ref) / rho_ref, the summation-density error the density term corrects: compressions only
  /// unless projection.density_error = signed.
  Real corrected_density_error(std::size_t a) const {
    const Real eps = (s.particles.rho_sum[a] - rho_ref_) / rho_ref_;
    return density_signed_ ? eps : std::max(eps, Real(0));
  }
  /// Eq. 19's coefficient of pair q = (a, b): c_ab = 4 (m_a + m_b) / (rho_a + rho_b)^2 x_ab . gradW_ab / (r^2 + eta2)
  /// (negative), with eta2 its small regularising term (sph.laplacian_regularisation h^2).
  Real laplacian_coefficient(std::size_t a, std::size_t q, Real eta2) const {
    const auto& ps = s.particles;
    const auto& P = s.pairs;
    const Index b = P.j[q];
    const Real rs = ps.rho[a] + ps.rho[b];
    return 4.0 * (ps.m[a] + ps.m[b]) / (rs * rs) * (P.xab[q].dot(P.gradW[q])) / (P.r[q] * P.r[q] + eta2);
  }
  /// stress.surface_pressure = overburden: Dirichlet value of free-surface particle i, rho0 max(0, -g.n) dx/2
  /// with n = -sum_b V_b gradW_c_ab / |.| its outward normal (pairs at x*), rho0 |g| dx/2 where the sum vanishes
  /// (isolated particle).
  Real surface_value(std::size_t i) const {
    const auto& ps = s.particles;
    const auto& P = s.pairs;
    Vec nrm = Vec::Zero();
    for (std::size_t q = P.offset[i]; q < P.offset[i + 1]; ++q) nrm.noalias() -= (ps.m[P.j[q]] / ps.rho[P.j[q]]) * P.gradW_c[q];
    const Real len = nrm.norm();
    const Real gn = len > 1e-6 / s.dx ? -s.gravity.dot(nrm) / len : s.gravity.norm();
    return 0.5 * s.rho0 * std::max(Real(0), gn) * s.dx;
  }
  std::vector<std::uint8_t> unknown_;
  bool source_divergence_ = true, source_density_ = false;
  bool density_signed_ = false;  // projection.density_error = signed
  Real density_alpha_ = 0.0, rho_ref_ = 1.0;
  std::uint64_t values_counter_ = 0;  // values_id of the systems handed to the solvers
  detail::ValuesStamp pressure_stamp_, viscous_stamp_;  // values_id of A and of the viscous M
  bool laplacian_first_order_ = false;

  /// Walls as the material's own extension (boundary plugins that provide the particle field "wall_normal" and keep
  /// their particles out of the PPE: dummy_particles with pressure: neumann_pairwise). For every pair of a material
  /// particle a and a wall particle w the wall pressure seen by a is
  ///   p_w|a = p_a + G_aw . (x_w - x_a),  G_aw = (I - n n) grad p_a + n rho_a (v*_a - v_w) . n / dt,
  /// the projection's Neumann condition along the wall normal n and a's own pressure gradient (material neighbours
  /// only, lagged one step) along the wall. Each particle thus sees a wall that stops its own normal velocity, and a
  /// linear pressure field is continued exactly (hydrostatic balance up to a wall that rises above the surface).
  /// A wall particle without a normal (0: made by a scene, not by a wall segment) uses the direction from a to it.
  /// Stores dp_aw = p_w|a - p_a per pair; the PPE (as a known flux) and the corrector use it.
  void wall_extension(Real dt) {
    auto& ps = s.particles;
    const auto& P = s.pairs;
    const auto& normal = ps.vector("wall_normal");
    wall_dp_.resize(P.pairs());
    const std::ptrdiff_t nn = static_cast<std::ptrdiff_t>(ps.size());
#pragma omp parallel for schedule(dynamic, 64)
    for (std::ptrdiff_t a = 0; a < nn; ++a) {
      if (!is_material(ps.kind[a])) continue;
      bool near_wall = false;
      for (std::size_t q = P.offset[a]; q < P.offset[a + 1] && !near_wall; ++q) near_wall = !is_material(ps.kind[P.j[q]]);
      if (!near_wall) continue;
      // a's own pressure gradient, renormalised over its material neighbours; only where that support is well
      // spread (condition number below about 10): in a film one or two particles thick it would be noise
      const Vec own = sph::material_gradient(s, static_cast<std::size_t>(a), ps.p);
      for (std::size_t q = P.offset[a]; q < P.offset[a + 1]; ++q) {
        const Index w = P.j[q];
        if (is_material(ps.kind[w])) continue;
        Vec nw = normal[w];
        if (nw.squaredNorm() == 0.0 && P.r[q] > 0.0) nw = -P.xab[q] / P.r[q];
        const Vec G = own - own.dot(nw) * nw + (ps.rho[a] * (ps.v[a] - ps.v[w]).dot(nw) / dt) * nw;
        wall_dp_[q] = -G.dot(P.xab[q]);  // x_w - x_a = -x_ab
      }
    }
  }
  std::uint64_t ordering_counter_ = 1;
  bool surface_half_layer_ = true;
  bool remainder_explicit_ = false, remainder_transpose_ = false;  ///< stress.remainder, read once at set-up
  bool surface_overburden_ = false;  // stress.surface_pressure = overburden: Dirichlet value in the PPE
  std::vector<std::pair<std::size_t, Real>> friction_saved_;
  bool per_pair_walls_ = false;
  /// walls outside the PPE whose boundary provides "wall_normal": their pressure is evaluated per material-wall pair
  bool walls_pressure_per_pair() const {
    return !boundary->pressure_in_ppe() && s.particles.has_vector("wall_normal");
  }
  bool no_tension_ = false;
  static constexpr Real kWallShareLagged = 0.5, kWallShareImplicit = 0.7;
  std::vector<Real> wall_dp_;  // per pair: p_w|a - p_a for (material a, wall w)
  static constexpr Real kFirstOrderGain = 0.25;

  void solve_pressure() {
    auto t = times.time("pressure_solve");
    auto& ps = s.particles;
    SolveStats st = solver->solve(A, rhs, ps.p);
    ++ppe_solves;
    ppe_iterations_total += st.iterations;
    ppe_iterations_max = std::max(ppe_iterations_max, st.iterations);
    last_iterations = st.iterations;
    last_residual = st.residual;
    worst_residual = std::max(worst_residual, st.residual);
    solver_setup_s += st.setup_seconds;
    solver_solve_s += st.solve_seconds;
    if (!st.converged) {
      ++ppe_nonconverged;
      if (!(st.residual <= proj_p.real("max_residual")))
        throw RunError("pressure solve did not converge at step " + std::to_string(s.step) + " (t = " + fmt(s.time) +
                       " s): " + std::to_string(st.iterations) + " iterations, relative residual " +
                       fmt(st.residual) + " > projection.max_residual = " + fmt(proj_p.real("max_residual")) +
                       (st.message.empty() ? "" : "; " + st.message));
    }
    if (complementarity_) solve_complementarity();
    if (no_tension_)
      for (std::size_t i = 0; i < ps.size(); ++i)
        if (is_material(ps.kind[i]) && ps.p[i] < 0.0) ps.p[i] = 0.0;
    for (std::size_t i = 0; i < ps.size(); ++i)
      if (!std::isfinite(ps.p[i]))
        throw RunError("pressure is not finite at step " + std::to_string(s.step) + " (particle id " +
                       std::to_string(ps.id[i]) + ")");
  }

  /// projection.no_tension_method = complementarity: the linear complementarity problem p >= 0, w = A p - b >= 0,
  /// p w = 0 on the material unknowns (A an M-matrix: eq. 19 has c_ab < 0 off the diagonal), by the primal-dual active
  /// set method (Hintermueller, Ito & Kunisch 2002): the active set F holds the particles at p = 0 whose row is
  /// dropped (the material there may dilate); a particle enters F when its solved pressure is negative and leaves it
  /// when its own row, evaluated with the current pressures, asks for compression (w_a < 0). F's rows and columns are
  /// replaced by p_a = 0 (the system stays symmetric), and the solve is repeated, warm-started, until F is unchanged or
  /// projection.complementarity_iterations is reached. The clamp (p = max(p, 0)) of the caller then only acts on what
  /// the last iteration left.
  void solve_complementarity() {
    auto& ps = s.particles;
    const std::size_t n = ps.size();
    candidate_.assign(n, 0);
    for (std::size_t a = 0; a < n; ++a) candidate_[a] = unknown_[a] && is_material(ps.kind[a]);
    const detail::ComplementarityStats st = detail::solve_complementarity(
        A, rhs, ps.p, candidate_, complementarity_max_,
        [this](const SparseSystem& sys, std::span<const Real> b, std::span<Real> x) {
          return solver->solve(sys, b, x);
        },
        [this] { return ++values_counter_; }, active_);
    ppe_solves += st.solves;
    complementarity_solves_ += st.solves;
    ppe_iterations_total += st.iterations;
    solver_setup_s += st.setup_seconds;
    solver_solve_s += st.solve_seconds;
    if (st.failed) {
      ++ppe_nonconverged;
      if (!(st.last.residual <= proj_p.real("max_residual")))
        throw RunError("pressure solve (no-tension active set, solve " + std::to_string(st.solves) +
                       ") did not converge at step " + std::to_string(s.step) + " (t = " + fmt(s.time) +
                       " s): relative residual " + fmt(st.last.residual));
    }
    if (!st.finished) ++complementarity_unfinished_;
    complementarity_active_max_ = std::max(complementarity_active_max_, st.active);
    last_active_ = st.active;
  }
  bool complementarity_ = false;
  int complementarity_max_ = 8;
  std::vector<std::uint8_t> candidate_, active_;
  std::size_t complementarity_solves_ = 0, complementarity_unfinished_ = 0, complementarity_active_max_ = 0;
  std::size_t last_active_ = 0;  // rows held at p = 0 by the last step's active set (diagnostics)

  /// Eqs. 15-16, 20-21: v^{n+1} = v* - dt sum_b m_b (p_b/rho_b^2 + p_a/rho_a^2) gradW_c_ab; x^{n+1} from the mean.
  void correct(Real dt) {
    auto t = times.time("corrector");
    const bool per_pair = per_pair_walls_;
    auto& ps = s.particles;
    const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(ps.size());
#pragma omp parallel for schedule(static)
    for (std::ptrdiff_t a = 0; a < n; ++a) {
      if (!is_material(ps.kind[a])) continue;
      const Vec f = pressure_acceleration(static_cast<std::size_t>(a), per_pair);
      ps.v[a] = vstar[a] - dt * f;
      ps.x[a] = x0[a] + 0.5 * dt * (v0[a] + ps.v[a]);
      s.domain.wrap(ps.x[a]);
    }
  }

  /// grad p_a / rho_a as the corrector applies it (eq. 16 or the difference form, corrected gradients, pairs at x*).
  Vec pressure_acceleration(std::size_t a, bool per_pair) const {
    const auto& ps = s.particles;
    const auto& P = s.pairs;
    Vec f = Vec::Zero();
    if (symmetric_pressure_gradient_) {
      const Real pa = ps.p[a] / (ps.rho[a] * ps.rho[a]);
      for (std::size_t q = P.offset[a]; q < P.offset[a + 1]; ++q) {
        const Index b = P.j[q];
        const Real pb = per_pair && !is_material(ps.kind[b]) ? ps.p[a] + wall_dp_[q] : ps.p[b];
        f.noalias() += ps.m[b] * (pb / (ps.rho[b] * ps.rho[b]) + pa) * P.gradW_c[q];
      }
      return f;
    }
    for (std::size_t q = P.offset[a]; q < P.offset[a + 1]; ++q) {
      const Index b = P.j[q];
      const Real dp = per_pair && !is_material(ps.kind[b]) ? wall_dp_[q] : ps.p[b] - ps.p[a];
      f.noalias() += (ps.m[b] / ps.rho[b]) * dp * P.gradW_c[q];
    }
    return f / ps.rho[a];
  }

  /// stress.pressure_iterations: one block Gauss-Seidel sweep of the coupled viscous-pressure step. With the
  /// pressure p^k just solved: v' from the viscous step forced with (v^n + dt g + explicit terms) - dt grad p^k / rho,
  /// v* = v' + dt grad p^k / rho, and the pressure equation again with that v* (same x*, flags and matrix pattern).
  /// At the fixed point v^{n+1} = v* - dt grad p / rho = v' satisfies the viscous step with the step's own pressure
  /// gradient and the projection's divergence condition together.
  void couple_pressure(Real dt) {
    auto& ps = s.particles;
    const std::size_t n = ps.size();
    const bool per_pair = per_pair_walls_;
    gp_.assign(n, Vec::Zero());
    {
      auto t = times.time("corrector");
      const std::ptrdiff_t nn = static_cast<std::ptrdiff_t>(n);
#pragma omp parallel for schedule(static)
      for (std::ptrdiff_t a = 0; a < nn; ++a)
        if (is_material(ps.kind[a]))
          gp_[a] = pressure_acceleration(static_cast<std::size_t>(a), per_pair);
    }
    {
      auto t = times.time("implicit_stress");
      for (std::size_t a = 0; a < n; ++a)
        if (is_material(ps.kind[a])) rhs_v[a] = rhs_base_[a] - dt * gp_[a];
      viscous_solve_once(dt, sph_p.real("laplacian_regularisation") * s.h * s.h);
      for (std::size_t a = 0; a < n; ++a)
        if (is_material(ps.kind[a])) vstar[a] += dt * gp_[a];
    }
    if (side_wall_width_ > 0.0) side_wall_friction(dt);
    for (std::size_t a = 0; a < n; ++a)
      if (is_material(ps.kind[a])) ps.v[a] = vstar[a];
    // The pressure equation of the iteration solves for the change of pressure (incremental form): its source is
    // div(v')/dt (+ the density term) + L p^k, v' = v* - dt grad p^k / rho, so that at the fixed point div v' is
    // what the source asks (0, or the density term's) whatever the mismatch between eq. 19's L and the divergence of
    // the corrector's gradient. The viscous part of the Schur complement (Cahouet & Chabard 1988: S^-1 ~ (rho/dt)
    // L^-1 + eta) then moves the pressure by -c eta div(v') as well, where the viscosity dominates; it vanishes at the
    // fixed point.
    increment_ = incremental_iterations_;
    assemble_pressure_equation(dt);
    increment_ = false;
    solve_pressure();
    const Real c_eta = viscous_term_;
    if (c_eta > 0.0)
      for (std::size_t a = 0; a < n; ++a)
        if (is_material(ps.kind[a]) && unknown_[a]) {
          ps.p[a] -= c_eta * ps.eta[a] * divergence[a];
          if (no_tension_ && ps.p[a] < 0.0) ps.p[a] = 0.0;
        }
  }
  bool increment_ = false;  // couple_pressure's assembly: the incremental source
  bool incremental_iterations_ = true;  // stress.pressure_iteration_form = incremental, read once at set-up
  Real viscous_term_ = 1.0;             // stress.pressure_iteration_viscous_term, read once at set-up

  std::vector<Vec> gp_, rhs_base_;
  int pressure_iterations_ = 0;               // stress.pressure_iterations (implicit stress only)
  bool symmetric_pressure_gradient_ = false;  // sph.pressure_gradient = symmetric (eq. 16), read once at set-up

  /// stress.pressure_anderson_depth = m: Anderson mixing (type II) of the coupling sweeps x -> G(x) on the material
  /// pressures. f_k = G(x_k) - x_k; with the differences dF, dG of the last m pairs (f, G), gamma = argmin
  /// |f_k - dF gamma| and x_{k+1} = G(x_k) - dG gamma. The last sweep is kept as it is, so that the corrector's v* and p
  /// belong to one sweep.
  void anderson_mix(int k, bool last) {
    auto& ps = s.particles;
    const std::size_t n = ps.size();
    if (k == 0) anderson_f_.clear(), anderson_g_.clear();
    Eigen::VectorXd f(static_cast<Eigen::Index>(n)), g(static_cast<Eigen::Index>(n));
    for (std::size_t a = 0; a < n; ++a) {
      const bool use = is_material(ps.kind[a]) && unknown_[a];
      g[static_cast<Eigen::Index>(a)] = use ? ps.p[a] : 0.0;
      f[static_cast<Eigen::Index>(a)] = use ? ps.p[a] - p_in_[a] : 0.0;
    }
    anderson_f_.push_back(f);
    anderson_g_.push_back(g);
    if (anderson_f_.size() > static_cast<std::size_t>(anderson_depth_) + 1)
      anderson_f_.erase(anderson_f_.begin()), anderson_g_.erase(anderson_g_.begin());
    const Eigen::Index m = static_cast<Eigen::Index>(anderson_f_.size()) - 1;
    if (last || m == 0) return;
    Eigen::MatrixXd dF(static_cast<Eigen::Index>(n), m), dG(static_cast<Eigen::Index>(n), m);
    for (Eigen::Index j = 0; j < m; ++j) {
      dF.col(j) = anderson_f_[j + 1] - anderson_f_[j];
      dG.col(j) = anderson_g_[j + 1] - anderson_g_[j];
    }
    const Eigen::VectorXd gamma = dF.colPivHouseholderQr().solve(f);
    if (!gamma.allFinite()) return;
    const Eigen::VectorXd x = g - dG * gamma;
    for (std::size_t a = 0; a < n; ++a) {
      if (!(is_material(ps.kind[a]) && unknown_[a])) continue;
      ps.p[a] = x[static_cast<Eigen::Index>(a)];
      if (no_tension_ && ps.p[a] < 0.0) ps.p[a] = 0.0;
    }
  }
  std::vector<Real> p_in_;  // the material pressure a coupling sweep started from
  std::vector<Eigen::VectorXd> anderson_f_, anderson_g_;

  /// The relative change |p - p_in| / |p| the last coupling sweep made (2-norms over the material unknowns): the
  /// fixed-point residual of the coupled step, 0 at convergence (stress.pressure_iteration_tolerance).
  Real coupling_change() const {
    const auto& ps = s.particles;
    double d2 = 0.0, p2 = 0.0;
    for (std::size_t a = 0; a < ps.size(); ++a)
      if (is_material(ps.kind[a]) && unknown_[a]) {
        const double d = ps.p[a] - p_in_[a];
        d2 += d * d;
        p2 += ps.p[a] * ps.p[a];
      }
    if (!(d2 > 0.0)) return 0.0;
    return p2 > 0.0 ? std::sqrt(d2 / p2) : std::numeric_limits<Real>::infinity();
  }
  Real coupling_tolerance_ = 0.0;  // stress.pressure_iteration_tolerance
  Real last_coupling_change_ = 0.0;
  int last_coupling_iterations_ = 0, coupling_iterations_max_ = 0;
  long long coupling_iterations_total_ = 0;
  std::vector<Real> coupling_changes_;  // per step, for the summary's median
  int anderson_depth_ = 0;  // stress.pressure_anderson_depth

  /// projection.density_correction = position: the second projection of Hu & Adams (2007), on positions only.
  /// With the pairs, kernel and summation density at x* (those of the PPE just solved): A_psi psi = alpha eps_a / dt^2
  /// on the material unknowns, A_psi = A of eq. 19 without the wall pairs (zero flux through the walls: psi_w = psi_a),
  /// psi = 0 on the free surface; then x_a -= dt^2 / rho_a sum_b V_b (psi_b - psi_a) gradW_c_ab over material b.
  /// Linearised, the displacement has divergence alpha eps_a, i.e. it removes the fraction alpha of the density error
  /// within the step, and it leaves v and p as they are. The solve is warm-started from the previous step's psi
  /// (particle field psi_density, carried with the particles).
  void correct_density_by_position(Real dt) {
    if (!position_correction_) return;
    auto t = times.time("density_correction");
    auto& ps = s.particles;
    const auto& P = s.pairs;
    const std::size_t n = ps.size();
    const Real eta2 = sph_p.real("laplacian_regularisation") * s.h * s.h;
    auto& psi = ps.has_scalar("psi_density") ? ps.scalar("psi_density") : ps.add_scalar("psi_density");
    if (Apsi_.pattern_id != A.pattern_id || Apsi_.n != A.n) {  // A's pattern, copied only when it changed
      Apsi_.n = A.n;
      Apsi_.row_ptr = A.row_ptr;
      Apsi_.col = A.col;
    }
    Apsi_.pattern_id = A.pattern_id;
    Apsi_.ordering_id = A.ordering_id;
    Apsi_.val = A.val;
    rhs_psi_.assign(n, 0.0);
    const std::vector<std::uint8_t>& unknown = unknown_;
    bool any = false;
    for (std::size_t a = 0; a < n; ++a) {
      if (!unknown[a] || !is_material(ps.kind[a])) {
        psi[a] = 0.0;
        continue;
      }
      Real diag = 0.0;
      for (std::size_t q = P.offset[a]; q < P.offset[a + 1]; ++q) {
        const Index b = P.j[q];
        if (!is_material(ps.kind[b])) continue;  // wall: psi_w = psi_a, no flux
        diag -= laplacian_coefficient(a, q, eta2);
      }
      Apsi_.val[diag_slot[a]] = diag > 0.0 ? diag : 1.0;
      rhs_psi_[a] = diag > 0.0 ? density_alpha_ * corrected_density_error(a) / (dt * dt) : 0.0;
      any = any || rhs_psi_[a] != 0.0;
    }
    if (!any) return;
    Apsi_.values_id = ++values_counter_;
    const SolveStats st = solver->solve(Apsi_, rhs_psi_, psi);
    ++density_correction_solves_;
    density_correction_iterations_ += st.iterations;
    solver_setup_s += st.setup_seconds;
    solver_solve_s += st.solve_seconds;
    if (!st.converged && !(st.residual <= proj_p.real("max_residual")))
      throw RunError("density-correction solve did not converge at step " + std::to_string(s.step) + " (t = " +
                     fmt(s.time) + " s): relative residual " + fmt(st.residual));
    const Real max_dr = proj_p.real("max_correction") * s.dx;
    const std::ptrdiff_t nn = static_cast<std::ptrdiff_t>(n);
    std::size_t capped = 0;
    Real largest = 0.0;
#pragma omp parallel for schedule(static) reduction(+ : capped) reduction(max : largest)
    for (std::ptrdiff_t a = 0; a < nn; ++a) {
      if (!is_material(ps.kind[a])) continue;
      Vec g = Vec::Zero();
      for (std::size_t q = P.offset[a]; q < P.offset[a + 1]; ++q) {
        const Index b = P.j[q];
        if (!is_material(ps.kind[b])) continue;
        g.noalias() += (ps.m[b] / ps.rho[b]) * (psi[b] - psi[a]) * P.gradW_c[q];
      }
      Vec dr = -(dt * dt / ps.rho[a]) * g;
      const Real len = dr.norm();
      largest = std::max(largest, len);
      if (len > max_dr) dr *= max_dr / len, ++capped;
      ps.x[a] += dr;
      s.domain.wrap(ps.x[a]);
    }
    density_correction_capped_ += capped;
    density_correction_largest_ = std::max(density_correction_largest_, largest / s.dx);
  }
  bool position_correction_ = false;
  SparseSystem Apsi_;
  std::vector<Real> rhs_psi_;
  std::size_t density_correction_solves_ = 0, density_correction_iterations_ = 0, density_correction_capped_ = 0;
  Real density_correction_largest_ = 0.0;

  /// Particle shifting (Lind, Xu, Stansby & Rogers 2012; Skillen, Lind, Stansby & Rogers 2013), after the corrector:
  ///   dr_a = -D grad C_a,  grad C_a = sum_b V_b (1 + R (W_ab / W(dx))^n) grad_a W_ab,
  /// D = diffusion h^2 (lind2012) or D = A h |v_a| dt (skillen2013), |dr_a| <= max_shift dx. Free-surface particles and
  /// material particles within the support of one are shifted along the surface only (normal n = L_a sum_b V_b grad W,
  /// Marrone et al. 2010). Velocity and pressure are carried to the new position, f += dr . grad f. The sums use the
  /// pair data at x*, which differs from x^{n+1} by dt^2 |grad p| / (2 rho) (5e-6 m for the hydrostatic column).
  void shift_particles(Real dt) {
    if (!shift_enabled_) return;
    auto t = times.time("shifting");
    auto& ps = s.particles;
    const auto& P = s.pairs;
    const std::size_t n = ps.size();
    const std::ptrdiff_t nn = static_cast<std::ptrdiff_t>(n);
    near_surface_.assign(n, 0);
    shift_dr_.resize(n);
    const Real support2 = support * support;
    for (std::size_t a = 0; a < n; ++a) {
      if (!is_material(ps.kind[a]) || !ps.free_surface[a]) continue;
      near_surface_[a] = 1;
      for (std::size_t q = P.offset[a]; q < P.offset[a + 1]; ++q)
        if (P.r[q] * P.r[q] < support2) near_surface_[P.j[q]] = 1;
    }
    const bool lind = shift_model_ == "lind2012";
    const Real max_dr = shift_max_ * s.dx;
#pragma omp parallel for schedule(static)
    for (std::ptrdiff_t a = 0; a < nn; ++a) {
      shift_dr_[a].setZero();
      if (!is_material(ps.kind[a])) continue;
      if (near_surface_[a] && shift_surface_ == 0) continue;  // surface: none
      Vec gc = Vec::Zero(), nrm = Vec::Zero();
      for (std::size_t q = P.offset[a]; q < P.offset[a + 1]; ++q) {
        const Index b = P.j[q];
        const Real Vb = ps.m[b] / ps.rho[b];
        const Real w = P.W[q] / shift_w_dx_;
        Real wn = w;
        for (int k = 1; k < shift_n_; ++k) wn *= w;  // (W_ab / W(dx))^n, n small
        gc.noalias() += Vb * (1.0 + shift_r_ * wn) * P.gradW[q];
        nrm.noalias() += Vb * P.gradW_c[q];
      }
      const Real D = lind ? shift_d_ * s.h * s.h : shift_a_ * s.h * ps.v[a].norm() * dt;
      Vec dr = -D * gc;
      if (near_surface_[a] && shift_surface_ == 1) {  // tangential
        const Real nn2 = nrm.squaredNorm();
        if (nn2 > 0) dr -= (dr.dot(nrm) / nn2) * nrm;
      }
      const Real len = dr.norm();
      if (len > max_dr) dr *= max_dr / len;
      shift_dr_[a] = dr;
    }
    if (shift_taylor_) {
      shift_v_.resize(n);
      shift_p_.resize(n);
#pragma omp parallel for schedule(static)
      for (std::ptrdiff_t a = 0; a < nn; ++a) {
        shift_v_[a] = ps.v[a];
        shift_p_[a] = ps.p[a];
        if (!is_material(ps.kind[a]) || shift_dr_[a].isZero()) continue;
        // velocity gradient over the shear participants, renormalised over the same set; pressure over all
        Mat G = Mat::Zero(), Bv = Mat::Zero();
        Vec gp = Vec::Zero();
        for (std::size_t q = P.offset[a]; q < P.offset[a + 1]; ++q) {
          const Index b = P.j[q];
          const Real Vb = ps.m[b] / ps.rho[b];
          const Real dp = per_pair_walls_ && !is_material(ps.kind[b]) ? wall_dp_[q] : ps.p[b] - ps.p[a];
          gp.noalias() += Vb * dp * P.gradW_c[q];
          if (!shear_use[b]) continue;
          G.noalias() += Vb * (ps.v[b] - ps.v[a]) * P.gradW[q].transpose();
          Bv.noalias() -= Vb * P.xab[q] * P.gradW[q].transpose();
        }
        const Real det = Bv.determinant();
        if (std::abs(det) > 1e-3 * 0.5 * Bv.squaredNorm()) shift_v_[a] += G * Bv.inverse() * shift_dr_[a];
        if (!ps.free_surface[a]) shift_p_[a] += gp.dot(shift_dr_[a]);
      }
    }
    for (std::size_t a = 0; a < n; ++a) {
      if (!is_material(ps.kind[a])) continue;
      ps.x[a] += shift_dr_[a];
      s.domain.wrap(ps.x[a]);
      if (shift_taylor_) ps.v[a] = shift_v_[a], ps.p[a] = shift_p_[a];
    }
  }
  bool shift_enabled_ = false, shift_taylor_ = true;
  std::string shift_model_;
  int shift_surface_ = 1;  // 0 none, 1 tangential, 2 full
  Real shift_d_ = 0, shift_a_ = 0, shift_r_ = 0, shift_max_ = 0, shift_w_dx_ = 1;
  int shift_n_ = 4;
  std::vector<std::uint8_t> near_surface_;
  std::vector<Vec> shift_dr_, shift_v_;
  std::vector<Real> shift_p_;

  void setup_shifting() {
    shift_enabled_ = shift_p.boolean("enabled");
    shift_model_ = shift_p.string("model");
    shift_d_ = shift_p.real("diffusion");
    shift_a_ = shift_p.real("shift_number");
    shift_r_ = shift_p.real("tensile_r");
    shift_n_ = static_cast<int>(shift_p.integer("tensile_n"));
    shift_max_ = shift_p.real("max_shift");
    const std::string& surf = shift_p.string("surface");
    shift_surface_ = surf == "none" ? 0 : surf == "tangential" ? 1 : 2;
    shift_taylor_ = shift_p.boolean("taylor_correction");
    Real r = s.dx, w = 0, dw = 0;
    kernel->evaluate(std::span<const Real>(&r, 1), s.h, std::span<Real>(&w, 1), std::span<Real>(&dw, 1));
    shift_w_dx_ = w > 0 ? w : 1.0;
  }

  void check_state() {
    auto& ps = s.particles;
    const auto& P = s.pairs;
    std::vector<std::uint8_t> keep;
    const Real support2 = support * support;
    for (std::size_t i = 0; i < ps.size(); ++i) {
      if (!is_material(ps.kind[i])) continue;
      if (!ps.v[i].allFinite() || !ps.x[i].allFinite())
        throw RunError("velocity or position is not finite at step " + std::to_string(s.step) + " (t = " +
                       fmt(s.time) + " s, particle id " + std::to_string(ps.id[i]) + "): the run diverged");
      bool outside = false;
      for (int k = 0; k < kDim; ++k)
        outside = outside || (!s.domain.periodic[k] &&
                              (ps.x[i][k] < s.domain.lower[k] - support || ps.x[i][k] > s.domain.upper[k] + support));
      if (!outside) continue;
      // detached: no material neighbour within the kernel support (pairs of this step)
      bool detached = i < P.n();
      for (std::size_t q = detached ? P.offset[i] : 0; detached && q < P.offset[i + 1]; ++q)
        detached = !(is_material(ps.kind[P.j[q]]) && P.r[q] * P.r[q] < support2);
      const std::string where = "particle id " + std::to_string(ps.id[i]) + " left the domain at t = " + fmt(s.time) +
                                " s, position (" + fmt(ps.x[i][0]) + ", " + fmt(ps.x[i][1]) + ") m";
      if (!remove_escaped_ || !detached)
        throw RunError(where + (detached ? "" : " together with its neighbours") +
                       ": it crossed a wall or the domain is too small");
      if (keep.empty()) keep.assign(ps.size(), 1);
      keep[i] = 0;
      ++escaped_particles_;
      escaped_mass_ += ps.m[i];
      if (escaped_log_.size() < 20) escaped_log_.push_back(where);
    }
    if (!keep.empty()) {
      ps.compact(keep);
      need_rebuild = true;
      ++ordering_counter_;
    }
  }
  bool remove_escaped_ = true;
  std::size_t escaped_particles_ = 0;
  Real escaped_mass_ = 0.0;
  std::vector<std::string> escaped_log_;

  /// Static/flowing flag per particle for the VTK frames (output.flowing_speed).
  void mark_flowing() {
    const Real vmin = out_p.real("flowing_speed");
    if (!(vmin > 0.0)) return;
    auto& ps = s.particles;
    auto& f = ps.has_scalar("flowing") ? ps.scalar("flowing") : ps.add_scalar("flowing");
    for (std::size_t i = 0; i < ps.size(); ++i) f[i] = is_material(ps.kind[i]) && ps.v[i].norm() > vmin ? 1.0 : 0.0;
  }

  /// One ISPH step.
  void advance() {
    bool changed = boundary->update(s);
    changed = scene->update(s) || changed;
    if (changed) need_rebuild = true, ++ordering_counter_;  // the particle set changed: rows may mean other particles
    update_neighbours();
    mark_shear_participants();
    refresh_geometry(shear_use);         // kernel at x^t, correction over the shear participants
    compute_strain_rate();               // eq. 23
    compute_stress();                    // eqs. 1-4 (rheology plug-in)
    const Real dt = stable_time_step();  // CFL, viscous, body force
    s.dt = dt;
    predict(dt);                         // eqs. 11-14
    refresh_geometry({});                // kernel and correction at x*
    {
      auto t = times.time("free_surface");
      sph::summation_density(s, kernel->value_at_zero(s.h));
      free_surface->detect(s);           // eq. 24 (or the selected criterion)
    }
    assemble_pressure_equation(dt);      // eqs. 17-19
    solve_pressure();
    for (int k = 0; k < pressure_iterations_; ++k) {  // optional: stress.pressure_iterations
      p_in_ = s.particles.p;
      couple_pressure(dt);
      last_coupling_change_ = coupling_change();
      last_coupling_iterations_ = k + 1;
      const bool converged = last_coupling_change_ < coupling_tolerance_;
      if (anderson_depth_ > 0) anderson_mix(k, converged || k + 1 == pressure_iterations_);
      if (converged) break;
    }
    if (pressure_iterations_ > 0) {
      coupling_iterations_total_ += last_coupling_iterations_;
      coupling_iterations_max_ = std::max(coupling_iterations_max_, last_coupling_iterations_);
      coupling_changes_.push_back(last_coupling_change_);
    }
    correct(dt);                         // eqs. 15-16, 20-21
    correct_density_by_position(dt);     // optional: projection.density_correction = position
    shift_particles(dt);                 // optional: Lind et al. 2012 / Skillen et al. 2013
    boundary->constrain(s);              // e.g. dummy_particles' penetration = clamp
    s.time += dt;
    ++s.step;
    dt_history.push_back(dt);
    check_state();
  }

  // ---------------------------------------------------------------------------------------------- diagnostics
  std::vector<std::string> diag_columns() {
    std::vector<std::string> c{"time", "step", "dt", "kinetic_energy", "potential_energy", "max_speed",
                               "free_surface_particles", "ppe_iterations", "ppe_residual", "dt_cfl", "dt_viscous",
                               "dt_force", "material_area", "density_error_mean", "density_error_max"};
    if (complementarity_) c.push_back("no_tension_active");
    if (pressure_iterations_ > 0) c.push_back("coupling_iterations"), c.push_back("coupling_change");
    Columns sc;
    scene->diagnostics(s, sc);
    for (auto& [k, v] : sc) c.push_back(k);
    return c;
  }

  std::vector<double> diag_row() {
    const auto& ps = s.particles;
    double ke = 0, pe = 0, vmax = 0;
    std::size_t nfs = 0;
    for (std::size_t i = 0; i < ps.size(); ++i) {
      if (!is_material(ps.kind[i])) continue;
      ke += 0.5 * ps.m[i] * ps.v[i].squaredNorm();
      pe -= ps.m[i] * s.gravity.dot(ps.x[i]);
      vmax = std::max(vmax, ps.v[i].norm());
      nfs += ps.free_surface[i];
    }
    auto fin = [](Real v) { return std::isfinite(v) ? v : 0.0; };
    const DensityStats d = density_stats();
    std::vector<double> r{s.time, static_cast<double>(s.step), s.dt, ke, pe, vmax, static_cast<double>(nfs),
                          static_cast<double>(last_iterations), last_residual, fin(last_dt_cfl), fin(last_dt_visc),
                          fin(last_dt_force), d.area, d.mean_error, d.max_error};
    if (complementarity_) r.push_back(static_cast<double>(last_active_));
    if (pressure_iterations_ > 0) {
      r.push_back(static_cast<double>(last_coupling_iterations_));
      r.push_back(last_coupling_change_);  // inf: the sweep changed a pressure that vanished
    }
    Columns sc;
    scene->diagnostics(s, sc);
    for (auto& [k, v] : sc) r.push_back(v);
    return r;
  }

  /// Material area sum_a m_a / rho*_a [m^2 per m] and the mean and largest relative summation-density error
  /// (rho*_a - rho_ref) / rho_ref over the material particles off the free surface, with rho* the summation density
  /// at the intermediate positions of the last step (before the first step: the scene's density). The area counts
  /// the surface particles' kernel deficit too, so it sits above the nominal area by a constant at rest; its drift
  /// is what measures compression.
  struct DensityStats {
    double area = 0, mean_error = 0, max_error = 0;
  };
  DensityStats density_stats() const {
    const auto& ps = s.particles;
    DensityStats d;
    std::size_t n = 0;
    for (std::size_t i = 0; i < ps.size(); ++i) {
      if (!is_material(ps.kind[i]) || !(ps.rho_sum[i] > 0)) continue;
      d.area += ps.m[i] / ps.rho_sum[i];
      if (ps.free_surface[i]) continue;
      const double e = (ps.rho_sum[i] - rho_ref_) / rho_ref_;
      d.mean_error += e, d.max_error = n ? std::max(d.max_error, e) : e, ++n;
    }
    if (n) d.mean_error /= static_cast<double>(n);
    return d;
  }

  // ------------------------------------------------------------------------------------------------ output dir
  fs::path prepare_output_dir() {
    fs::path dir = options.output_dir;
    if (dir.empty()) dir = fs::path("results") / fs::path(input.file()).stem();
    std::error_code ec;
    if (fs::exists(dir) && !fs::is_empty(dir, ec)) {
      if (!options.overwrite)
        throw InputError("output directory " + dir.string() +
                         " exists and is not empty; results are not overwritten. Use --overwrite to replace them "
                         "or --output DIR to write elsewhere");
      if (!fs::exists(dir / "summary.json") && !fs::exists(dir / "scene.yaml"))
        throw InputError("--overwrite refused: " + dir.string() +
                         " does not look like a Talus result directory (no summary.json or scene.yaml); "
                         "remove it yourself or choose another --output");
      fs::remove_all(dir);
    }
    fs::create_directories(dir / "frames");
    return dir;
  }

  json summary_json(const std::string& status, const std::string& reason, double wall, const Columns& results) {
    json j;
    j["talus_version"] = TALUS_VERSION_STRING;
    j["scene_file"] = input.file();
    j["status"] = status;
    j["reason"] = reason;
    j["modules"] = modules_json;
    const auto& ps = s.particles;
    j["particles"] = {{"material", ps.count(Kind::material)},
                      {"wall", ps.count(Kind::wall)},
                      {"gate", ps.count(Kind::gate)},
                      {"total", ps.size()},
                      {"initial_material", initial_material}};
    double mass = 0;
    for (std::size_t i = 0; i < ps.size(); ++i)
      if (is_material(ps.kind[i])) mass += ps.m[i];
    j["mass"] = {{"initial", initial_mass}, {"final", mass}};
    j["escaped"] = {{"particles", escaped_particles_}, {"mass", escaped_mass_},
                    {"mass_fraction", initial_mass > 0 ? escaped_mass_ / initial_mass : 0.0}, {"first", escaped_log_}};
    json bc = json::object();
    for (const auto& [k, v] : boundary->counters()) bc[k] = std::isfinite(v) ? json(v) : json(nullptr);
    j["boundary"] = bc;
    j["discretisation"] = {{"dx", s.dx}, {"h", s.h}, {"rho0", s.rho0}, {"support_radius", support}};
    j["steps"] = s.step;
    j["simulated_time"] = s.time;
    j["end_time"] = end_time;
    json wt = {{"total", wall}};
    for (const auto& [k, v] : times.all()) wt["stages"][k] = v;
    wt["stages"]["preconditioner_setup"] = solver_setup_s;
    wt["stages"]["solver_iterations"] = solver_solve_s;
    j["wall_time"] = wt;
    j["steps_per_second"] = wall > 0 ? s.step / wall : 0.0;
    j["particle_steps_per_second"] = wall > 0 ? s.step * static_cast<double>(ps.size()) / wall : 0.0;
    json dt;
    if (!dt_history.empty()) {
      std::vector<Real> d = dt_history;
      std::sort(d.begin(), d.end());
      dt = {{"min", d.front()}, {"median", d[d.size() / 2]}, {"max", d.back()}};
    }
    dt["binding_limit_counts"] = dt_limit_count;
    j["time_step"] = dt;
    j["pressure_solver"] = {{"solves", ppe_solves},
                            {"mean_iterations", ppe_solves ? double(ppe_iterations_total) / ppe_solves : 0.0},
                            {"max_iterations", ppe_iterations_max},
                            {"not_converged", ppe_nonconverged},
                            {"worst_residual", worst_residual}};
    if (position_correction_)
      j["pressure_solver"]["density_correction"] = {
          {"solves", density_correction_solves_},
          {"mean_iterations",
           density_correction_solves_ ? double(density_correction_iterations_) / density_correction_solves_ : 0.0},
          {"capped_displacements", density_correction_capped_},
          {"largest_displacement_dx", density_correction_largest_}};
    if (complementarity_)
      j["pressure_solver"]["no_tension_active_set"] = {{"extra_solves", complementarity_solves_},
                                                       {"steps_unfinished", complementarity_unfinished_},
                                                       {"largest_set", complementarity_active_max_}};
    const DensityStats dst = density_stats();
    j["density"] = {{"reference", rho_ref_},
                    {"material_area", dst.area},
                    {"error_mean", dst.mean_error},
                    {"error_max", dst.max_error}};
    j["neighbour_rebuilds"] = rebuilds;
    if (implicit_stress)
      j["implicit_stress"] = {{"solves", implicit_solves},
                              {"mean_iterations", implicit_solves ? double(implicit_iterations) / implicit_solves : 0.0},
                              {"not_converged", implicit_nonconverged}};
    if (pressure_iterations_ > 0) {
      std::vector<Real> c = coupling_changes_;
      Real median = 0.0, largest = 0.0;
      if (!c.empty()) {
        largest = *std::max_element(c.begin(), c.end());
        std::nth_element(c.begin(), c.begin() + static_cast<std::ptrdiff_t>(c.size() / 2), c.end());
        median = c[c.size() / 2];
      }
      const double steps = static_cast<double>(coupling_changes_.size());
      j["coupled_step"] = {{"iterations_max_per_step", pressure_iterations_},
                           {"tolerance", coupling_tolerance_},
                           {"mean_iterations", steps > 0 ? double(coupling_iterations_total_) / steps : 0.0},
                           {"largest_iterations", coupling_iterations_max_},
                           {"median_last_change", median},
                           {"largest_last_change",
                            std::isfinite(largest) ? json(largest) : json(nullptr)}};
    }
    json r = json::object();
    for (const auto& [k, v] : results) r[k] = std::isfinite(v) ? json(v) : json(nullptr);
    j["results"] = r;
    return j;
  }

  std::size_t csv_frame_count = 0;
  void write_csv_frame(const fs::path& dir) {
    std::ostringstream o;
    o << "id,kind,x,y,vx,vy,p,rho_sum,free_surface,shear_rate,eta\n" << std::setprecision(9);
    const auto& ps = s.particles;
    for (std::size_t i = 0; i < ps.size(); ++i)
      o << ps.id[i] << ',' << int(ps.kind[i]) << ',' << ps.x[i][0] << ',' << ps.x[i][1] << ',' << ps.v[i][0] << ','
        << ps.v[i][1] << ',' << ps.p[i] << ',' << ps.rho_sum[i] << ',' << int(ps.free_surface[i]) << ','
        << norm2(ps.strain_rate[i]) << ',' << ps.eta[i] << '\n';
    char name[64];
    std::snprintf(name, sizeof name, "particles_%05zu.csv", csv_frame_count++);
    write_file_atomic(dir / "frames" / name, o.str());
  }

  RunOutcome run() {
    const auto wall0 = Clock::now();
    fs::path dir = prepare_output_dir();
    write_file_atomic(dir / "scene.yaml", "# scene as run (overrides applied) from " + input.file() + "\n" + input.text());
    std::string status = "completed", reason;
    Columns results;
    std::unique_ptr<VtkSeries> vtk;
    std::unique_ptr<CsvSeries> csv;
    std::unique_ptr<Progress> progress;
    auto write_summary = [&](const std::string& st, const std::string& why) {
      const double wall = std::chrono::duration<double>(Clock::now() - wall0).count();
      write_file_atomic(dir / "summary.json", summary_json(st, why, wall, results).dump(2) + "\n");
    };
    try {
      build();
      if (out_p.boolean("vtk")) vtk = std::make_unique<VtkSeries>(dir / "frames", "particles");
      csv = std::make_unique<CsvSeries>(dir / "diagnostics.csv", diag_columns());
      if (!options.quiet) progress = std::make_unique<Progress>(end_time, options.plain_progress);
      const Real frame_dt = out_p.real("interval");
      const Real diag_dt = out_p.real("diagnostics_interval");
      Real next_frame = frame_dt, next_diag = diag_dt;
      {
        auto t = times.time("output");
        if (vtk) mark_flowing(), vtk->write(s);
        if (out_p.boolean("csv_frames")) write_csv_frame(dir);
        csv->row(diag_row());
      }
      const std::size_t max_steps = static_cast<std::size_t>(time_p.integer("max_steps"));
      std::string why;
      while (s.time < end_time * (1 - 1e-12)) {
        if (s.step >= max_steps) {
          status = "finished", reason = "time.max_steps reached";
          break;
        }
        advance();
        const bool done = scene->finished(s, why);
        auto t = times.time("output");
        if ((diag_dt > 0 ? s.time >= next_diag : s.step % 10 == 0) || done) {
          csv->row(diag_row());
          if (diag_dt > 0) next_diag += diag_dt * std::max(1.0, std::floor((s.time - next_diag) / diag_dt) + 1);
        }
        if (vtk && frame_dt > 0 && s.time >= next_frame) {
          mark_flowing(), vtk->write(s);
          if (out_p.boolean("csv_frames")) write_csv_frame(dir);
          next_frame += frame_dt * std::max(1.0, std::floor((s.time - next_frame) / frame_dt) + 1);
        }
        if (progress) {
          std::string what = "limit " + last_limit + ", ppe " + std::to_string(last_iterations) + " it";
          if (pressure_iterations_ > 0) what += ", coupling " + std::to_string(last_coupling_iterations_) + " sweeps";
          progress->update(s.time, s.step, s.dt, what);
        }
        if (done) {
          status = "finished", reason = why;
          break;
        }
      }
      if (reason.empty()) reason = "reached end time " + fmt(end_time) + " s";
      {
        auto t = times.time("output");
        if (vtk) mark_flowing(), vtk->write(s);
        if (out_p.boolean("csv_frames")) write_csv_frame(dir);
        csv->row(diag_row());
      }
      scene->results(s, results, dir);
      if (progress) progress->finish(status + ": " + reason);
    } catch (const RunError& e) {
      status = "failed";
      reason = e.what();
      if (progress) progress->finish("failed: " + reason);
      try {
        if (vtk) mark_flowing(), vtk->write(s);
        if (out_p.boolean("csv_frames")) write_csv_frame(dir);  // the state at failure, for diagnosis
        if (csv) csv->row(diag_row());
      } catch (...) {
      }
      try {
        scene->results(s, results, dir);
      } catch (...) {
      }
    }
    if (escaped_particles_ > 0)
      reason += "; " + std::to_string(escaped_particles_) +
                " detached particle(s) left the domain and were removed (mass fraction " +
                fmt(initial_mass > 0 ? escaped_mass_ / initial_mass : 0.0) + ", see escaped in summary.json)";
    write_summary(status, reason);
    return {status, reason, dir};
  }
};

Simulation::Simulation(const SceneInput& input, const Registry& registry, RunOptions options)
    : impl_(std::make_unique<Impl>(input, registry, std::move(options))) {
  impl_->create_modules();
}
Simulation::~Simulation() = default;
RunOutcome Simulation::run() { return impl_->run(); }

}  // namespace talus

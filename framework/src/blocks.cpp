// The framework's own scene-file blocks (sph, time, output, projection, stress), the module blocks, and the keys that
// moved to a module block.
#include "talus/simulation.hpp"

#include "talus/body_force.hpp"
#include "talus/boundary.hpp"
#include "talus/kernel.hpp"
#include "talus/pressure_solver.hpp"
#include "talus/rheology.hpp"
#include "talus/scene.hpp"
#include "talus/scheme.hpp"
#include "talus/shifting.hpp"

namespace talus {

const std::vector<ModuleBlock>& module_blocks() {
  static const std::vector<ModuleBlock> b{
      {"scene", Scene::family, ""},
      {"scheme", Scheme::family, "isph"},
      {"kernel", Kernel::family, "cubic_spline"},
      {"rheology", Rheology::family, "newtonian"},
      {"boundary", Boundary::family, "dummy_particles"},
      {"free_surface", FreeSurface::family, "free_surface_density"},
      {"pressure_solver", PressureSolver::family, "eigen"},
      {"shifting", Shifting::family, "skillen2013"},
      {"body_force", BodyForce::family, "none"},
      {"distribution", Distribution::family, "serial"}};
  return b;
}

const std::vector<MovedKey>& moved_keys() {
  static const std::vector<MovedKey> m{
      {"stress", "pressure_iterations", "scheme: {type: isph_coupled, iterations: ...}"},
      {"stress", "pressure_iteration_form", "scheme: {type: isph_coupled, form: ...}"},
      {"stress", "pressure_iteration_viscous_term", "scheme: {type: isph_coupled, viscous_term: ...}"},
      {"stress", "pressure_anderson_depth", "scheme: {type: isph_coupled, anderson_depth: ...}"},
      {"stress", "pressure_iteration_tolerance", "scheme: {type: isph_coupled, tolerance: ...}"},
      {"stress", "side_wall_width", "body_force: {type: side_wall_friction, width: ...}"},
      {"stress", "side_wall_friction_angle", "body_force: {type: side_wall_friction, friction_angle: ...}"},
      {"shifting", "enabled", "shifting: {type: none} (off) or shifting: {type: skillen2013} (on)"},
      {"shifting", "model", "shifting: {type: lind2012} or shifting: {type: skillen2013}"},
      {"boundary", "free_slip_walls", "boundary: {walls: {NAME: free_slip}}"}};
  return m;
}

std::vector<std::pair<std::string, ParamDecl>> framework_blocks() {
  std::vector<std::pair<std::string, ParamDecl>> b;
  ParamDecl sph;
  sph.real("smoothing_ratio", 1.3, "-", Range::closed(0.8, 3.0), "smoothing length over particle spacing, h/dx")
      .real("neighbour_skin", 0.05, "-", Range::closed(0.0, 1.0),
            "Verlet skin as a fraction of the kernel support; the neighbour list is rebuilt when a particle moved "
            "half of it (docs/performance.md)")
      .integer("sort_interval", 20, Range::closed(1, 1e9), "re-sort particles by cell every this many list rebuilds")
      .boolean("gradient_correction", true, "use the corrected kernel gradient L_a grad W_ab (eqs. 7-8)")
      .choice("escape", "remove_detached", {"remove_detached", "fail"},
              "a material particle outside the domain: remove_detached removes it if it has no material neighbour "
              "within the kernel support (a grain ejected from the flow, e.g. off the end of the bed) and counts it "
              "in summary.json (escaped: particles, mass, mass_fraction); fail stops the run. A particle that leaves "
              "together with its neighbours always stops the run")
      .real("correction_floor", 0.25, "-", Range::closed(0.0, 1.0),
            "eigenvalues of the correction matrix B (eq. 8) below this are raised to it, so L = B^-1 amplifies a "
            "gradient at most ~1/floor; 0 = eq. 8 as it stands")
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
      .real("cfl", 0.3, "-", Range::open_closed(0.0, 1.0), "CFL number: dt <= cfl h / max|v|")
      .real("viscous_number", 0.125, "-", Range::open_closed(0.0, 1.0),
            "viscous limit: dt <= viscous_number rho h^2 / eta_max (explicit stress)")
      .real("force_number", 0.25, "-", Range::open_closed(0.0, 1.0),
            "acceleration limit: dt <= force_number sqrt(h/a), a the larger of |g| and the material's largest "
            "acceleration |v^n - v^(n-1)|/dt over the last step (pressure, stress and body force together)")
      .real("dt_initial", 1e-5, "s", Range::positive(),
            "the first step after particles were added or removed (a gate removed, also at t = 0; a release stage): "
            "the acceleration of a new free surface is not known before the step (a column's toe: about g H/dx); "
            "later steps grow by at most dt_growth")
      .real("dt_growth", 1.25, "-", Range::closed(1.0, 1e3),
            "largest ratio of a step to the one before (from dt_initial up to the other limits)")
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
            "such field")
      .real("checkpoint_interval", 0.0, "s", Range::non_negative(),
            "simulated time between checkpoints (checkpoint.bin, for talus run --resume); 0 = only the wall-time "
            "interval and the stops")
      .real("checkpoint_wall_interval", 600.0, "s", Range::non_negative(),
            "wall time between checkpoints; 0 = none on wall time. A checkpoint is also written at every stop but "
            "a failure (interrupted, at rest, end time)")
      .real("density_error_bound", 0.1, "-", Range::closed(0.0, 1.0),
            "largest mean relative summation-density error of the material (diagnostics.csv density_error_mean) at "
            "the end of a run for which its results count as final; above it summary.json (results_final, "
            "warnings) and the console say they are not; 0 = no check")
      .string("error_estimates", "",
              "a convergence study's estimates file (JSON, relative to the scene file; `scripts/talus-tools "
              "converge` writes docs/convergence_estimates.json): when one of its cases was run with this run's "
              "configuration (every module's parameters but scene.perturbation, scene.seed and this block), "
              "summary.json's error_estimate and the console give that case's discretisation error; \"\" = none");
  b.emplace_back("output", out);
  ParamDecl ppe;
  ppe.real("max_residual", 1e-4, "-", Range::open(0.0, 1.0),
           "a non-converged pressure solve is accepted (and counted) if its relative residual is below this; "
           "above it the run stops with a diagnosis")
      .boolean("no_tension", false,
               "clamp negative material pressures to 0 after each solve (as MPS, Koshizuka & Oka 1996): dry grains "
               "carry no tension; off keeps the projection exact")
      .choice("no_tension_method", "clamp", {"clamp", "complementarity"},
              "how no_tension is imposed: clamp: negative pressures set to 0 after the solve; complementarity: the "
              "unilateral problem p >= 0, A p - b >= 0, p (A p - b) = 0 (Narain, Golas & Lin 2010) by a primal-dual "
              "active set, re-solved until the set is unchanged")
      .integer("complementarity_iterations", 8, Range::closed(1, 100),
               "largest number of extra solves of no_tension_method = complementarity per step; the clamp is "
               "applied to what remains negative after the last")
      .choice("source", "divergence", {"divergence", "mixed"},
              "source S of the pressure Poisson equation L p = S (L = div(grad p / rho), eq. 19): divergence: "
              "S = div(v*) / dt (eq. 18); mixed: S = div(v*) / dt - alpha eps_a / dt^2 (Asai, Aly, Sonoda & Sakai "
              "2012, J. Appl. Math. 2012:139583), eps_a = (rho*_a - rho_ref) / rho_ref the error of the summation "
              "density at the intermediate positions, rho_ref that of a full lattice of spacing dx: a relaxed "
              "density-invariance condition, so that density errors do not accumulate")
      .choice("density_correction", "none", {"none", "position"},
              "position: after the corrector, the density error (the part density_relaxation of it) is removed by "
              "moving particles, not by a pressure (Hu & Adams 2007, J. Comput. Phys. 227:264, second projection); "
              "velocity and pressure are left as the projection made them. Needs source: divergence and walls "
              "outside the pressure equation")
      .real("max_correction", 0.1, "dx", Range::open_closed(0.0, 1.0),
            "density_correction = position: largest displacement of a particle per step, in particle spacings")
      .real("density_relaxation", 0.05, "-", Range::open_closed(0.0, 1.0),
            "alpha of source = mixed and of density_correction = position: about the fraction of the density error "
            "corrected per step (relaxation time about dt / alpha)")
      .choice("density_error", "compression", {"compression", "signed"},
              "which density errors the density term corrects: compression: eps_a > 0 only; signed: eps_a of either "
              "sign (Asai et al. 2012 as written), which also pulls in unflagged surface particles whose support the "
              "free surface cuts");
  b.emplace_back("projection", ppe);
  ParamDecl stress;
  stress.choice("integration", "explicit", {"explicit", "implicit"},
                "explicit: eq. 14 as it stands, dt limited by the viscous number; implicit: the diffusive part "
                "div(eta grad v) backward Euler with eta frozen over the step, the rest of eq. 14 explicit "
                "(needed for granular static regions, where eta = mu p / |gamma_dot| is huge)")
      .choice("remainder", "transpose", {"explicit", "none", "transpose"},
              "implicit only: transpose: add div(eta (grad v)^T) explicitly (v^n, the step's eta; difference-form "
              "divergence with corrected gradients), so that implicit and explicit parts together are the continuum "
              "div(eta gamma_dot) of eq. 14; none: generalised-Newtonian div(eta grad v) only; explicit: add eq. 14 "
              "minus the Morris operator (both with v^n), so the converged operator is eq. 14's SPH form")
      .real("max_residual", 1e-4, "-", Range::open(0.0, 1.0), "implicit solve: accepted relative residual")
      .choice("balance_at_walls", "difference", {"difference", "material_gradient"},
              "implicit_forcing = pressure_balanced only, the lagged pressure gradient of particles with wall "
              "neighbours: difference: the corrector's difference form with the dummy pressures; material_gradient: "
              "the gradient from the material neighbours alone, renormalised over them")
      .integer("picard_iterations", 0, Range::closed(0, 10),
               "implicit only: after the backward-Euler solve with eta frozen at its start-of-step value, re-evaluate "
               "the strain rate and the rheology from the solved velocity (less the lagged pressure impulse) and "
               "solve again, this many times (Picard iterations on eta(v^{n+1})); 0: eta lagged one step")
      .real("solver_tolerance", 1e-6, "-", Range::open(0.0, 1.0),
            "implicit only: relative residual at which the viscous solve stops (replaces the pressure solver's "
            "tolerance for that solve; the pressure solve keeps its own)")
      .choice("implicit_forcing", "gravity", {"gravity", "pressure_balanced"},
              "implicit only, the forcing of the backward-Euler viscous solve: gravity: v + dt g (the pressure comes "
              "after, in the projection); pressure_balanced: v + dt (g - grad p^n / rho), the lagged pressure "
              "gradient added back after the solve (incremental splitting, Goda 1979)")
      .choice("surface_pressure", "half_layer", {"half_layer", "zero", "overburden"},
              "pressure the rheology sees on free-surface particles: half_layer: max(p, rho0 |g| dx / 2), the "
              "overburden at the centre of a surface particle, whose Dirichlet p = 0 sits dx / 2 below the true "
              "surface; zero: the PPE's p = 0 as it stands; overburden: the PPE's Dirichlet value on a free-surface "
              "particle is rho0 max(0, -g.n) dx / 2 (n its outward normal), so that p = 0 holds at the surface and "
              "every pressure carries that overburden");
  b.emplace_back("stress", stress);
  return b;
}

}  // namespace talus

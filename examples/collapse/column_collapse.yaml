# Unidirectional collapse of a granular column onto a horizontal bed (He & Liang Table 1, a = 1.999):
# d_i = 0.083 m, h_i = 0.1663 m, 8192 particles at the paper's resolution (64 across the width), gate removed at t = 0,
# mu(I) with the paper's single parameter set. Runout is compared with Lube et al. (2005).
#   talus run examples/collapse/column_collapse.yaml
#   talus run examples/collapse/column_collapse.yaml --set column.height=0.4 --set bed.angle=15
#   talus run examples/collapse/column_collapse.yaml --set rheology.type=mohr_coulomb   (friction_angle default 31)
#   talus run examples/collapse/column_collapse.yaml --set body_force.type=side_wall_friction --set body_force.width=0.2 --set body_force.friction_angle=20
#       (the two side walls of a channel 0.2 m wide, wall friction 20 deg; plane strain without: docs/boundaries.md, side walls)
#   talus run examples/collapse/column_collapse.yaml --set scene.gate_lift_speed=1
#       (the gate lifted at 1 m/s instead of removed at t = 0; smooth unless scene.gate_surface=as_walls: docs/boundaries.md)
scene:
  type: column_collapse
  column: {width: 0.083, height: 0.1663}
  release: unidirectional
  bed: {angle: 0}
  resolution: 64
  density: 1600   # bulk density [kg/m3]: sand at solid fraction 0.6, grains 2600 (the paper gives none; docs/validation.md, bulk density)
  rest: {kinetic_energy_fraction: 1.0e-4, duration: 0.1}
  end_time: 3.0
# mu(I) with its defaults, which are the paper's single parameter set: friction_angle_static 31, friction_angle_limit 41,
# I0_over_ds_sqrt_rhos 1 (`talus params mu_i`). Only the type is written here so that `--set rheology.type=mohr_coulomb`
# (friction_angle 31 by default) switches the formulation without leftover keys.
rheology: {type: mu_i}
# Walls as in the experiments (slip: rough_bed, the default): a rough bed (no-slip, the material's own friction acts
# there), a Coulomb back wall and gate with phi_w = 17 deg (`talus params dummy_particles`; docs/boundaries.md).
# --set boundary.slip=no_slip gives the paper's no-slip everywhere.
boundary: {type: dummy_particles, layers: 3, slip: rough_bed}
stress: {integration: implicit}   # static regions have eta = mu p/|gamma_dot| ~ 1e4 Pa s: explicit would need dt ~ 1e-8 s
free_surface: {type: free_surface_density, beta: 0.99}
# dry grains carry no tension: negative projection pressures are clamped to 0 after each solve (measured on the
# a = 7 mu(I) collapse at 1183 particles: max speed 5.0 m/s, above the 3.4 m/s free fall of the column top, and 2
# particles ejected off the bed without; 2.25 m/s and none with it; a = 2 runout 2.50 -> 2.53)
projection: {no_tension: true}
pressure_solver: {type: eigen}
# the discretisation error of the runout at this run's resolution, from the convergence study (docs/convergence.md)
output: {interval: 0.05, error_estimates: ../../docs/convergence_estimates.json}

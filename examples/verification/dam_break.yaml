# Dam break (Koshizuka & Oka 1996 geometry): water column a = 0.146 m wide, 2a high, released at t = 0.
# Front position against Martin & Moyce 1952 and Koshizuka & Oka 1996 (the data: scripts/talus_tools/reference.py).
#   talus run examples/verification/dam_break.yaml
#   talus run examples/verification/dam_break.yaml --set scene.gate_lift_speed=2   # held by a gate lifted at 2 m/s
#     (default 0: released at once, as the experiments are idealised; docs/verification.md, "A gate lifted ...")
scene: {type: dam_break, width: 0.146, resolution: 40, tank_length: 5, end_time_normalised: 3.5}
rheology: {type: newtonian, viscosity: 1.0e-3}
boundary: {type: dummy_particles, layers: 3, slip: free_slip}
free_surface: {type: free_surface_density, beta: 0.9}   # paper 0.99; 0.9 at h = 1.3 dx (docs/verification.md)
# no shift into the bed below its first row (docs/verification.md); another model: --set 'shifting={type: none}'
shifting: {type: skillen2013, walls: tangential}
pressure_solver: {type: eigen}
output: {interval: 0.02}

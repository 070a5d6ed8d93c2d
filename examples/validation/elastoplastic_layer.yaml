# A granular layer on a slope below its friction angle, elasto-plastic Mohr-Coulomb (rheology: elastoplastic):
# periodic in x, depth 0.01 m, 25 deg < 31 deg. An infinite layer at rest is statically determinate in its shear and
# normal stress: tau_xy = rho g sin(theta) (h - y), sigma_yy = -rho g cos(theta) (h - y); the incompressible elastic
# solid strained in simple shear only has s_xx = 0, so p = rho g cos(theta) (h - y) and mu_eff = |tau| / p = tan(theta)
# everywhere, below tan(phi): it stands still. A viscoplastic law cannot (its deviatoric stress needs a shear rate;
# it creeps). Above the friction angle (--set scene.angle=35) the same layer slides away.
#   talus run examples/validation/elastoplastic_layer.yaml
#   talus run examples/validation/elastoplastic_layer.yaml --set scene.angle=35
scene: {type: inclined_layer, depth: 0.01, angle: 25, resolution: 10, period: 2, density: 1600, end_time: 0.5}
rheology: {type: elastoplastic, friction_angle: 31}
boundary: {type: dummy_particles, slip: no_slip}
stress: {integration: explicit, surface_pressure: overburden}
output: {interval: 0.05, csv_frames: true}

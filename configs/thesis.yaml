# The thesis model (MSc thesis, University of Twente): a 10 cm Eco-Flex 00-10 rod, 9 mm radius,
# clamped at its base, four pneumatic actuators at the tip. Every value is validated on load.
rod:
  n_elements: 30
  length: 0.1            # m
  radius: 0.009          # m
  density: 1040.5979     # kg/m^3
  youngs_modulus: 50000.0  # Pa
  # shear_modulus: absent -> E/3 (Poisson ratio 0.5)
  start: [0.0, 0.0, 0.0]
  direction: [0.0, 0.0, 1.0]
  normal: [0.0, 1.0, 0.0]
time:
  dt_factor: 0.05        # dt = a L / n = 1.6667e-4 s; or give `dt` in seconds instead
damping:
  constant: 0.1          # AnalyticalLinearDamper damping_constant (1/s)
actuation:
  layout: thesis         # thesis (4 at 90 deg) | three_chamber (3 at 120 deg) | custom (+ angles_deg)
  lever_arm: 0.5         # fraction of the current radius
  rate_per_step: 1.0e-5  # N per simulation step for a command of +-1
  max_force: 0.6         # N
  steps_per_control: 1000

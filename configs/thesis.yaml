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
env:                     # the RL environment (thesis MDP); every field defaults to the thesis value
  max_episode_steps: 60  # control steps per episode (10 s)
  reward:
    scenario: 3          # 1: -d (eq. 4.1) | 2: -d + (d_prev - d) (eq. 4.2) | 3: -d + bonus near the target (eq. 4.3)
    blowup_penalty: -500.0        # reward of a control step that blows up; the episode ends
    bonus_radius: 0.0013          # scenario 3: bonus when d <= 1.3 mm ...
    bonus_max_acceleration: 0.0035  # ... and |a_tip| < 0.0035 m/s^2
    acceleration_weight: 0.1      # scenario 3: bonus = (d0 - d) - 0.1 |a_tip|
  target:
    mode: fixed          # fixed (position) | sampled (drawn at reset from reachable tips)
    position: [0.0592, 0.0, 0.0783]  # m; the reward-design runs used [0.0, -0.0836, 0.0462]
    pool_size: 256       # sampled: cached workspace points
    max_ramp_steps: 20   # sampled: each actuator raised for k ~ U{0..20} control steps, then held
    pool_seed: 0         # sampled: seed of the pool

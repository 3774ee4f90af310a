rod:
  n_elements: 30
  length: 0.1
  radius: 0.009
  density: 1040.5979
  youngs_modulus: 50000.0
  start:
  - 0.0
  - 0.0
  - 0.0
  direction:
  - 0.0
  - 0.0
  - 1.0
  normal:
  - 0.0
  - 1.0
  - 0.0
time:
  dt_factor: 0.05
damping:
  constant: 0.1
actuation:
  layout: thesis
  lever_arm: 0.5
  rate_per_step: 0.00001
  max_force: 0.6
  steps_per_control: 1000
env:
  max_episode_steps: 60
  reward:
    scenario: 3
    blowup_penalty: -500.0
    bonus_radius: 0.0013
    bonus_max_acceleration: 0.0035
    acceleration_weight: 0.1
  target:
    mode: sampled
    position:
    - 0.0592
    - 0.0
    - 0.0783
    pool_size: 1000000
    max_ramp_steps: 60
    pool_seed: 0
    exclude_heldout: true
    path_pool_size: 256
    path_waypoints: 8
    path_step: 4
    path_speed: 0.005
    path_seed: 1
  observation:
    forces: true
    time: true
    error: true
    goal_lattice: true
    goal_lead: 9
ppo:
  n_steps: 60
  batch_size: 240
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  clip_range:
    linear: 0.1
  learning_rate:
    linear: 0.00003
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  normalize_advantage: true
  target_kl: null
  adam_eps: 0.00001
  policy_net:
  - 128
  - 128
  value_net:
  - 128
  - 128
  log_std_init: 0.0
  total_timesteps: 0
  seed: 0
  normalize_observations: true
  clip_observations: 10.0
  bootstrap_truncation: true
train:
  n_envs: 8
  checkpoint_every: 0
  eval_every: 0
  imitation:
    rounds: 12
    episodes_per_round: 256
    epochs: 4
    batch_size: 256
    learning_rate: 0.001
    vf_coef: 0.5
    beta: 0.5
    demonstrations: 0
    demo_epochs: 10
    expert: encoder
  moving_envs: 4

# One policy for every target: goal-conditioned reaching and tracking (docs/training.md,
# "Goal-conditioned"). Targets are drawn from reachable tips over the whole force range (lattice
# ramps up to 60 control steps, 0.6 N), never one of the held-out set's lattice classes; 4 of
# the 8 envs draw moving targets instead. The policy sees its forces, the time, the error vector
# and the goal encoding (the force steps the whole-range lattice table's inverse model asks for,
# aimed at where a moving target will be 1.5 s on: the tip lags its forces; the lead was chosen
# on training paths, examples/probes/tracking_lead). Training: DAgger rounds against the expert
# that steps toward the encoded forces (round 0 the expert alone); no PPO (PPO fine-tuning from
# this policy made it worse: docs/training.md).
env:
  target:
    mode: sampled
    pool_size: 1000000             # ~ every episode a new target (each computed on first use)
    max_ramp_steps: 60             # the whole force range
    exclude_heldout: true          # data/heldout_targets.csv stays unseen
  observation:
    forces: true
    time: true
    error: true                    # target - tip
    goal_lattice: true             # (0.01 N k - F) / F_max, k from the goal encoder
    goal_lead: 9                   # ... of a moving target 9 control steps (1.5 s) ahead
ppo:
  normalize_observations: true
  policy_net: [128, 128]
  value_net: [128, 128]
  learning_rate: {linear: 3.0e-5}
  clip_range: {linear: 0.1}
  ent_coef: 0.0
  n_steps: 60
  batch_size: 240
  total_timesteps: 0               # no PPO updates: the imitation policy is the final one
train:
  n_envs: 8
  moving_envs: 4                   # envs 0-3 follow moving targets (env.target.path_*)
  checkpoint_every: 0
  imitation:
    expert: encoder                # toward the encoded forces (beyond 0.2 N the drawn vector is
                                   # finer than the table the observation holds)
    rounds: 12                     # DAgger rounds, the expert mixed in with p = beta^round
    episodes_per_round: 256
    epochs: 4
    beta: 0.5
    batch_size: 256
    learning_rate: 1.0e-3

# One policy for every target: goal-conditioned reaching (docs/training.md, "Goal-conditioned").
# Targets are drawn from reachable tips (lattice ramps, forces up to 0.2 N), never one of the
# held-out set's lattice classes; the policy also sees its forces, the time and the error vector.
# Training: a DAgger warm start from the lattice expert, then PPO from that policy.
env:
  target:
    mode: sampled
    pool_size: 1000000             # ~ every episode a new target (each computed on first use)
    exclude_heldout: true          # data/heldout_targets.csv stays unseen
  observation:
    forces: true
    time: true
    error: true                    # target - tip
ppo:
  normalize_observations: true
  policy_net: [128, 128]
  value_net: [128, 128]
  learning_rate: {linear: 3.0e-5}
  clip_range: {linear: 0.1}
  ent_coef: 0.0
  n_steps: 60
  batch_size: 240
  total_timesteps: 120000
train:
  n_envs: 8
  checkpoint_every: 0
  imitation:
    demonstrations: 6000           # hindsight ramp plans (one episode each)
    demo_epochs: 10
    rounds: 40                     # DAgger rounds on pool targets, the expert mixed in with p = beta^round
    episodes_per_round: 256
    epochs: 4
    beta: 0.5
    batch_size: 256
    learning_rate: 1.0e-3

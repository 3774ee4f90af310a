# softrod's tuned PPO recipe for the thesis MDP (docs/training.md: how it was chosen, per-seed results).
# Its keys are applied over a thesis run's settings (reward scenario, target, n_steps 60, episodes),
# so `softrod train --config configs/ppo_tuned.yaml --set ...` and `reproduce_thesis` train the same.
env:
  observation:                     # appended to the thesis' 40 values (the dynamics and reward are the thesis')
    forces: true                   # F_i / F_max: the force level is part of the state the policy acts on
    time: true                     # k / K: the time limit is part of the state too
ppo:
  normalize_observations: true     # VecNormalize: running mean / variance, clip 10, frozen at evaluation
  learning_rate: {linear: 3.0e-4}  # 3e-4, decayed linearly to 0 over the run
  clip_range: {linear: 0.2}        # 0.2, decayed linearly to 0
  ent_coef: 0.01                   # keeps exploring until the decay freezes the policy (SB3 default 0)
  batch_size: 60                   # 4 minibatches of the 240-step rollout
train:
  n_envs: 4                        # 4 episodes per update (n_steps 60 each), stepped in parallel

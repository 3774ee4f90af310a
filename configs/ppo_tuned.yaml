# softrod's tuned PPO recipe for the thesis MDP (docs/training.md says how it was chosen).
# Merged over the thesis run's settings (reward scenario, target, n_steps 60, batch size), so
# `softrod train --config configs/ppo_tuned.yaml --set ...` and `reproduce_thesis` use the same.
ppo:
  normalize_observations: true     # VecNormalize: running mean / variance, clip 10, frozen at evaluation
  learning_rate: {linear: 3.0e-4}  # 3e-4 decayed linearly to 0 over the run
  clip_range: {linear: 0.2}        # 0.2 decayed linearly to 0

# Run 4 trained to the thesis' 0.3 mm in a third of the tuned recipe's episodes: the whole job,
# `softrod train --config configs/ppo_fast.yaml --out DIR`. The MDP is run 4's (scenario 3,
# target B, 60-step episodes, the thesis model); the observation appends the actuator forces and
# the episode progress, as configs/ppo_tuned.yaml does. The PPO settings come from an Optuna
# search (scripts/optimize_ppo.py: TPE, median pruner, 1500 episodes, seeds 100-101), its best
# trials checked on seeds 200-204, this file at 1500 episodes on 300-304 and at 2000 (its
# budget) on 400-404 (docs/training.md, "The fast recipe").
env:
  reward:
    scenario: 3
  target:
    position: [0.0592, 0.0, 0.0783]
  observation:
    forces: true
    time: true
ppo:
  total_timesteps: 120000          # 2000 episodes of 60 steps
  normalize_observations: true     # VecNormalize: running mean / variance, clip 10, frozen at evaluation
  learning_rate: {linear: 1.2e-3}  # decayed linearly to 0 over the run
  clip_range: {linear: 0.2}
  ent_coef: 0.0033
  gamma: 0.9                       # a 10-step horizon: the scenario-3 reward is dense
  gae_lambda: 0.8
  n_epochs: 20
  batch_size: 30                   # 8 minibatches of the 240-step rollout
  max_grad_norm: 5.0
train:
  n_envs: 4                        # 4 episodes per update, stepped in parallel

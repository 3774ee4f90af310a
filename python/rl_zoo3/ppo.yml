# rl-zoo3 hyperparameters for softrod's run 4 (configs/ppo_fast.yaml's PPO settings in
# Stable-Baselines3's names), for the env id the Python package registers with the recipe's
# observation (run 4's MDP; the actuator forces and the episode progress appended):
#
#   pip install rl_zoo3 "softrod @ ./python"
#   python -m rl_zoo3.train --algo ppo --env softrod/Thesis-run4-recipe-v0 --gym-packages softrod \
#       --conf-file python/rl_zoo3/ppo.yml --eval-freq -1 --seed 0
#
# SB3's PPO is not softrod's bit for bit (float32 networks, PyTorch's initialisation streams), so
# its seeds are other draws of the same recipe; softrod's own numbers are in docs/training.md.
softrod/Thesis-run4-recipe-v0:
  n_envs: 4
  n_timesteps: !!float 1.2e5        # 2000 episodes of 60 steps
  policy: 'MlpPolicy'               # 64-64 tanh, separate policy and value networks
  normalize: "{'norm_obs': True, 'norm_reward': False}"
  n_steps: 60
  batch_size: 30
  n_epochs: 20
  gamma: 0.9
  gae_lambda: 0.8
  learning_rate: lin_0.0012
  clip_range: lin_0.2
  ent_coef: 0.0033
  vf_coef: 0.5
  max_grad_norm: 5.0

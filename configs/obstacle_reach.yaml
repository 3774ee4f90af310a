# The obstacle task (docs/contact.md, "The obstacle task"): the thesis MDP (run 4's target, reward
# scenario 3) with 1-3 random cylinders and spheres on the straight way to the target, half of them
# oscillating, a third of them vulnerable; the policy sees the forces, the time and 4 obstacles.
# Over the tuned PPO recipe: `softrod train --config configs/obstacle_reach.yaml`. The Python id
# softrod/ObstacleReach-v0 is this env (python/tests/test_contact.py checks they agree).
env:
  observation:
    forces: true
    time: true
  obstacles:
    count: [1, 3]
    kinds: [cylinder, sphere]
    radius: [0.004, 0.008]
    moving_probability: 0.5
    amplitude: [0.005, 0.015]
    period: [2.0, 6.0]
    vulnerable_probability: 0.33
    observe: 4
    # The thesis reward is -d per control step (d in m, ~0.06 at the start), so the penalties are
    # on that scale: 0.2 N of contact costs what 10 mm of error does, a vulnerable touch what
    # 100 mm does. Weights of 1 and 10 (contact dominating the distance 20- to 200-fold) taught
    # the policy to stay still (report/obstacle_reach.md).
    contact_weight: 0.05           # per N of peak contact force in the control step
    vulnerable_penalty: 0.1        # per control step touching a vulnerable obstacle
ppo:
  normalize_observations: true
  learning_rate: {linear: 3.0e-4}
  clip_range: {linear: 0.2}
  ent_coef: 0.01
  batch_size: 60
train:
  n_envs: 4

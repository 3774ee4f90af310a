"""Stable-Baselines3's PPO on softrod.ThesisEnv, one run: the like-for-like check of softrod's own PPO.

    python benchmarks/sb3_ppo.py --run 4 --recipe thesis --seed 0 --out OUT

- ``thesis``: the thesis' settings: SB3's defaults (MlpPolicy 64-64 tanh, lr 3e-4, 10 epochs,
  gamma 0.99, GAE 0.95, clip 0.2) with n_steps 60, the run's batch size and episode count, 1 env.
- ``tuned``: softrod's tuned recipe (configs/ppo_tuned.yaml) in SB3 terms: 4 envs (DummyVecEnv),
  VecNormalize (observations only, clip 10), linear decay of the learning rate and the clip range,
  ent_coef 0.01, batch 60, and the force and time observations.

Writes OUT/result.json (final tip error of the deterministic policy from reset(seed=0), its
return, the mean return of the last 100 training episodes, wall time) and
OUT/learning_curve.csv (episode, return), as ``softrod train`` + ``softrod eval`` do.
"""

import argparse
import csv
import json
import os
import time

import numpy as np
import torch

import softrod


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("--run", default="4", choices=sorted(softrod.THESIS_RUNS))
    p.add_argument("--recipe", default="thesis", choices=["thesis", "tuned"])
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--episodes", type=int, default=None, help="default: the thesis run's")
    p.add_argument("--out", required=True)
    a = p.parse_args()
    torch.set_num_threads(1)
    from stable_baselines3 import PPO
    from stable_baselines3.common.monitor import Monitor
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    run = softrod.THESIS_RUNS[a.run]
    episodes = a.episodes or run["episodes"]
    os.makedirs(a.out, exist_ok=True)
    extras = {}
    if a.recipe == "tuned":
        extras = {"env__observation__forces": True, "env__observation__time": True}
    n_envs = 4 if a.recipe == "tuned" else 1
    monitors = []

    def make(i):
        def f():
            m = Monitor(softrod.ThesisEnv(run=a.run, **extras))
            monitors.append(m)
            return m

        return f

    venv = DummyVecEnv([make(i) for i in range(n_envs)])
    if a.recipe == "tuned":
        venv = VecNormalize(venv, norm_obs=True, norm_reward=False, clip_obs=10.0)
        kw = dict(learning_rate=lambda f: 3e-4 * f, clip_range=lambda f: 0.2 * f, ent_coef=0.01, batch_size=60)
    else:
        kw = dict(batch_size=run["batch_size"])
    model = PPO("MlpPolicy", venv, n_steps=60, seed=a.seed, device="cpu", verbose=0, **kw)
    start = time.time()
    model.learn(total_timesteps=60 * episodes)
    wall = time.time() - start

    # Episode returns in the order they ended (all envs), as softrod's learning_curve.csv.
    ends = sorted((t, r) for m in monitors for r, t in zip(m.get_episode_rewards(), np.cumsum(m.get_episode_lengths())))
    returns = [r for _, r in ends]
    with open(os.path.join(a.out, "learning_curve.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["episode", "return"])
        for i, r in enumerate(returns):
            w.writerow([i + 1, r])

    env = softrod.ThesisEnv(run=a.run, **extras)
    obs, info = env.reset(seed=0)
    total, done = 0.0, False
    while not done:
        o = obs[None, :]
        if a.recipe == "tuned":
            venv.training = False
            o = venv.normalize_obs(o)
        action, _ = model.predict(o, deterministic=True)
        obs, r, term, trunc, info = env.step(action[0])
        total += r
        done = term or trunc
    result = {
        "run": a.run,
        "recipe": a.recipe,
        "seed": a.seed,
        "episodes": len(returns),
        "final_tip_error_mm": 1e3 * info["tip_error"],
        "return": total,
        "mean_return_last100": float(np.mean(returns[-100:])),
        "wall_s": wall,
        "sb3": __import__("stable_baselines3").__version__,
        "torch": torch.__version__,
    }
    with open(os.path.join(a.out, "result.json"), "w") as f:
        json.dump(result, f, indent=1)
    print(json.dumps(result))


if __name__ == "__main__":
    main()

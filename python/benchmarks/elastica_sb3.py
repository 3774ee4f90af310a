"""Stable-Baselines3's PPO (its defaults) on softrod's Elastica arm, through the Python package:
the same cases as examples/elastica_benchmark.rs, Stable-Baselines' monitor.csv, and the final
deterministic policy on 10 episodes (seeds 1000-1009).

    pip install ./python stable-baselines3
    python python/benchmarks/elastica_sb3.py --case obstacle --seed 0 --timesteps 500000 --out runs/sb3/obstacle_seed0
    ... --backend port   # the same on gym-softrobot's own env (PyElastica), for the wall time
    ... --case original_obstacle --recipe ppo1 --batch 16000   # SB2 PPO1's settings (the paper's)
"""

import argparse
import json
import os
import time

import gymnasium as gym
import numpy as np

import softrod  # noqa: F401  (registers the ids)

IDS = {
    "tracking": "ElasticaArmTracking-v0",
    "reach": "ElasticaArmReach-v0",
    "obstacle": "ElasticaArmObstacle-v0",
    "obstacle_random": "ElasticaArmObstacleRandom-v0",
    "original_tracking": "ElasticaArmTrackingOriginal-v0",
    "original_reaching": "ElasticaArmReachOriginal-v0",
    "original_obstacle": "ElasticaArmObstacleOriginal-v0",
    "original_obstacle_random": "ElasticaArmObstacleRandomOriginal-v0",
}


def ppo1_kwargs(batch):
    """Stable-Baselines 2's PPO1 defaults in SB3's terms (the paper's PPO): rollouts of `batch`
    steps (timesteps_per_actorbatch), 4 epochs of minibatches of 64, Adam at 1e-3 and clip 0.2
    both annealed linearly to 0, entropy 0.01, value weight 1, no gradient clipping, gamma 0.99,
    lambda 0.95, 64-64 tanh networks."""
    linear = lambda v: (lambda remaining: v * remaining)  # noqa: E731
    return dict(n_steps=batch, batch_size=64, n_epochs=4, learning_rate=linear(1e-3), clip_range=linear(0.2), ent_coef=0.01, vf_coef=1.0, max_grad_norm=1e10, gamma=0.99, gae_lambda=0.95)


def main():
    from stable_baselines3 import PPO
    from stable_baselines3.common.monitor import Monitor

    p = argparse.ArgumentParser()
    p.add_argument("--case", default="obstacle", choices=sorted(IDS))
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--timesteps", type=int, default=500_000)
    p.add_argument("--out", required=True)
    p.add_argument("--backend", default="softrod", choices=["softrod", "port"], help="softrod's env, or gym-softrobot's own (pip install gym-softrobot==0.3.0)")
    p.add_argument("--recipe", default="sb3", choices=["sb3", "ppo1"], help="SB3's PPO defaults, or SB2 PPO1's (the paper's)")
    p.add_argument("--batch", type=int, default=16000, help="the ppo1 recipe's rollout length")
    a = p.parse_args()
    if a.backend == "port":
        import gym_softrobot  # noqa: F401  (registers the port's ids)
    env_id = ("softrod/" if a.backend == "softrod" else "") + IDS[a.case]
    os.makedirs(a.out, exist_ok=True)
    env = Monitor(gym.make(env_id), os.path.join(a.out, "monitor.csv"))
    kwargs = ppo1_kwargs(a.batch) if a.recipe == "ppo1" else {}
    model = PPO("MlpPolicy", env, seed=a.seed, device="cpu", verbose=0, **kwargs)
    t = time.perf_counter()
    model.learn(total_timesteps=a.timesteps)
    train_s = time.perf_counter() - t
    model.save(os.path.join(a.out, "policy"))
    lines, finals = [], []
    blowups = 0
    test = gym.make(env_id)
    for ep in range(10):
        obs, _ = test.reset(seed=1000 + ep)
        ret, n, last = 0.0, 0, None
        while True:
            action, _ = model.predict(obs, deterministic=True)
            obs, r, term, trunc, info = test.step(action)
            ret += r
            if term:
                blowups += 1
                break
            n, last = n + 1, info["tip_target_distance"]
            if trunc:
                break
        if last is not None:
            finals.append(last)
        lines.append(json.dumps({"seed": 1000 + ep, "return": ret, "actions": n, "final_distance_m": last}))
    # A temporary, then a rename: a failed run leaves an earlier eval.jsonl as it was.
    path = os.path.join(a.out, "eval.jsonl")
    with open(path + ".tmp", "w") as f:
        f.write("\n".join(lines) + "\n")
    os.replace(path + ".tmp", path)
    print(f"{a.case} sb3 ({a.recipe}) on {a.backend} seed {a.seed}: {a.timesteps} steps in {train_s:.1f} s; final policy on 10 episodes: {blowups} blow-ups, median final distance {np.median(finals) if finals else float('nan'):.4f} m")


if __name__ == "__main__":
    main()

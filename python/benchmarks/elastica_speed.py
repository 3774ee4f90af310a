"""Episode wall time of the Elastica RL benchmark's four cases: gym-softrobot 0.3.0 (PyElastica
1.0 + numba) against softrod's ElasticaArmEnv (Rust, through Python), the same actions, one
process, one core. Needs both packages in one environment:

    python3 -m venv /tmp/gsr && /tmp/gsr/bin/pip install gym-softrobot==0.3.0 ./python
    /tmp/gsr/bin/python python/benchmarks/elastica_speed.py [--episodes 3]
"""

import argparse
import time
import warnings

import numpy as np

warnings.filterwarnings("ignore")
import gymnasium as gym  # noqa: E402
import gym_softrobot  # noqa: E402,F401
import softrod  # noqa: E402,F401

CASES = ["ElasticaArmTracking-v0", "ElasticaArmReach-v0", "ElasticaArmObstacle-v0", "ElasticaArmObstacleRandom-v0"]


def walk(n, dim, seed):
    g = np.random.default_rng(seed)
    a, cur = np.zeros((n, dim)), np.zeros(dim)
    for k in range(n):
        cur = np.clip(cur + 0.05 * g.standard_normal(dim), -0.7, 0.7)
        a[k] = cur
    return a


def episode_time(env_id, episodes):
    env = gym.make(env_id)
    dim = env.action_space.shape[0]
    times = []
    for ep in range(episodes + 1):
        acts = walk(500, dim, ep)
        t = time.perf_counter()
        env.reset(seed=ep)
        for a in acts:
            _, _, term, trunc, _ = env.step(a)
            if term or trunc:
                break
        if ep > 0:  # the first episode compiles numba's kernels
            times.append(time.perf_counter() - t)
    return float(np.median(times))


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--episodes", type=int, default=3)
    args = p.parse_args()
    print("| case | gym-softrobot 0.3.0 (s) | softrod (ms) | ratio |\n|---|---|---|---|")
    for case in CASES:
        port = episode_time(case, args.episodes)
        ours = episode_time("softrod/" + case, args.episodes)
        print(f"| {case} | {port:.3f} | {ours * 1e3:.1f} | {port / ours:.0f}x |", flush=True)


if __name__ == "__main__":
    main()

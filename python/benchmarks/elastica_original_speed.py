"""Time one episode of the Elastica benchmark's case 1, 2 or 3 as the original code runs it: the
repository's own environment (GazzolaLab/Elastica-RL-control on PyElastica 0.1.0.post5, numba),
or softrod's `softrod/ElasticaArm{TrackingOriginal,ReachOriginal,ObstacleOriginal}-v0` through Python, in this
process on one core, under the same random walk of control points (the median of --repeats
episodes, after one warm-up episode that compiles numba's kernels).

    /tmp/pe01/bin/python python/benchmarks/elastica_original_speed.py --backend original --repo /tmp/erl --case 1
    python python/benchmarks/elastica_original_speed.py --backend softrod --case 1

(the venv of validation/reference/elastica_original/generate.py for the original; the Python
package for softrod). Prints one JSON line: backend, case, actions, seconds per episode.
"""

import argparse
import json
import os
import statistics
import sys
import time

import numpy as np


def walk(dim, n, seed):
    g = np.random.default_rng(seed)
    a, cur = np.zeros((n, dim)), np.zeros(dim)
    for k in range(n):
        cur = np.clip(cur + 0.05 * g.uniform(-1, 1, dim), -0.8, 0.8)
        a[k] = cur
    return a


def original_env(repo, case):
    here = os.path.dirname(os.path.abspath(__file__))
    sys.path.insert(0, os.path.join(here, "..", "..", "validation", "reference", "elastica_original"))
    import generate

    generate.shims()
    Environment = generate.environment(repo, case)
    stdout, sys.stdout = sys.stdout, open(os.devnull, "w")
    try:
        env = generate.make_env(Environment, case)
    finally:
        sys.stdout = stdout

    def episode(actions):
        stdout, sys.stdout = sys.stdout, open(os.devnull, "w")
        try:
            env.reset()
            for a in actions:
                _, _, done, _ = env.step(a)
                if done:
                    break
        finally:
            sys.stdout = stdout

    return episode, env.total_learning_steps, env.action_space.shape[0]


def softrod_env(case):
    import gymnasium as gym
    import softrod  # noqa: F401

    ids = {1: "TrackingOriginal", 2: "ReachOriginal", 3: "ObstacleOriginal"}
    env = gym.make(f"softrod/ElasticaArm{ids[case]}-v0").unwrapped

    def episode(actions):
        env.reset(seed=0)
        for a in actions:
            _, _, terminated, truncated, _ = env.step(a)
            if terminated or truncated:
                break

    return episode, env.max_episode_steps, env.action_space.shape[0]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--backend", choices=["original", "softrod"], required=True)
    ap.add_argument("--repo", help="a clone of GazzolaLab/Elastica-RL-control (original backend)")
    ap.add_argument("--case", type=int, choices=[1, 2, 3], default=1)
    ap.add_argument("--repeats", type=int, default=3)
    a = ap.parse_args()
    episode, n, dim = original_env(a.repo, a.case) if a.backend == "original" else softrod_env(a.case)
    actions = walk(dim, n, 7)
    episode(actions)
    times = []
    for _ in range(a.repeats):
        t = time.perf_counter()
        episode(actions)
        times.append(time.perf_counter() - t)
    print(json.dumps({"backend": a.backend, "case": a.case, "actions": n, "seconds_per_episode": statistics.median(times), "all": times}))


if __name__ == "__main__":
    main()

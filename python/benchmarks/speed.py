"""Env steps per second from Python against the Rust env directly and a PyElastica env of the
same MDP (the speed table of docs/python.md). One process, numbers measured in the same run.

    python benchmarks/speed.py [--episodes 20] [--pyelastica] --out speed.json

An env step is one control step: 1000 simulation steps of the thesis rod (n = 30). The actions
are random, drawn before timing. Vector envs count N env steps per vector step.
"""

import argparse
import json
import platform
import time

import numpy as np

import softrod
from softrod import _native
from softrod._config import resolve


def rate(fn, env_steps):
    fn()  # warm-up (pools, caches), not timed
    best = float("inf")
    for _ in range(3):
        t = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t)
    return env_steps / best


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--episodes", type=int, default=10, help="episodes (60 env steps each) per timing")
    p.add_argument("--envs", type=int, default=4)
    p.add_argument("--pyelastica", action="store_true", help="also time the PyElastica env (needs pyelastica 0.3.3)")
    p.add_argument("--out", default=None)
    a = p.parse_args()
    T = 60 * a.episodes
    rng = np.random.default_rng(0)
    text, source, sets = resolve(None, None, {})
    rows = []

    acts1 = rng.integers(0, 3, size=(T, 1, 4)).astype(np.uint8)
    rust1 = rate(lambda: _native.reference_vec_rollout(text, source, sets, 0, acts1, 1), T)
    rows.append(("Rust env, no Python in the loop", 1, 1, rust1))

    env = softrod.ThesisEnv()

    def single():
        env.reset(seed=0)
        for t in range(T):
            _, _, term, trunc, _ = env.step(acts1[t, 0])
            if term or trunc:
                env.reset()

    py1 = rate(single, T)
    rows.append(("softrod.ThesisEnv (Python)", 1, 1, py1))

    n = a.envs
    actsn = rng.integers(0, 3, size=(T, n, 4)).astype(np.uint8)
    vec = {}
    for threads in (1, 2):
        rustn = rate(lambda: _native.reference_vec_rollout(text, source, sets, 0, actsn, threads), T * n)
        v = softrod.ThesisVectorEnv(n, num_threads=threads)

        def vector():
            v.reset(seed=0)
            for t in range(T):
                v.step(actsn[t])

        pyn = rate(vector, T * n)
        vec[threads] = (rustn, pyn)
        rows.append(("Rust VecEnv, no Python in the loop", n, threads, rustn))
        rows.append(("softrod.ThesisVectorEnv (Python)", n, threads, pyn))

    if a.pyelastica:
        from pyelastica_env import PyElasticaThesisEnv

        pe = PyElasticaThesisEnv()
        pe.reset(seed=0)
        pe.step([0, 0, 0, 0])  # numba compiles every kernel on the first steps (not timed)

        def pyel():
            pe.reset(seed=0)
            for t in range(60):
                pe.step(acts1[t, 0])

        rows.append(("PyElastica 0.3.3 env of the same MDP (Python)", 1, 1, rate(pyel, 60)))

    result = {
        "cpu": platform.processor() or platform.machine(),
        "arithmetic": softrod.arithmetic(),
        "rows": [{"env": r[0], "envs": r[1], "threads": r[2], "env_steps_per_s": r[3]} for r in rows],
        "python_overhead_us_per_step_single": 1e6 * (1 / py1 - 1 / rust1),
        "python_overhead_us_per_vector_step": {str(k): 1e6 * n * (1 / pv - 1 / rv) for k, (rv, pv) in vec.items()},
    }
    for r in result["rows"]:
        print(f"{r['env']:50s} envs {r['envs']} threads {r['threads']}: {r['env_steps_per_s']:9.1f} env steps/s")
    print(json.dumps({k: v for k, v in result.items() if k != "rows"}))
    if a.out:
        with open(a.out, "w") as f:
            json.dump(result, f, indent=1)


if __name__ == "__main__":
    main()

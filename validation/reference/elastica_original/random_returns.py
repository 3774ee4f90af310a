"""Returns of the untrained policy in the original cases (GazzolaLab/Elastica-RL-control at
1e708f8 on PyElastica 0.1.0.post5), to set beside softrod's (`cargo run --release --example
original_random_returns`) and beside the first episodes of the paper's released training logs.

An untrained PPO1 policy samples N(~0, 1) per action entry and SB2 clips it to [-1, 1]. Here the
normal is Irwin-Hall's sum of 12 SplitMix64 uniforms minus 6 (variance 1; only additions and
multiplications, so softrod makes the same actions bit for bit), clipped to [-1, 1], a fresh
one every action. Episode e of case c uses action seed 1000 c + e and np.random seed e.

    /tmp/pe01/bin/python validation/reference/elastica_original/random_returns.py --repo /tmp/erl \
        --cases 3 --episodes 20 --out returns_original.csv

Writes one row per episode: case, episode, actions taken, return (repr), blown up (0/1).
"""

import argparse
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import generate  # noqa: E402  (its shims, env factory and SplitMix64)


def clipped_normals(seed, dim):
    g = generate.SplitMix64(seed)
    while True:
        a = []
        for _ in range(dim):
            s = 0.0
            for _ in range(12):
                s += g.next_f64()
            a.append(min(1.0, max(-1.0, s - 6.0)))
        yield np.array(a)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repo", required=True)
    ap.add_argument("--cases", default="1,2,3,4")
    ap.add_argument("--episodes", type=int, default=20)
    ap.add_argument("--out", required=True)
    ap.add_argument("--knots", default=None, help="the inner control points' positions as fractions of the arm, e.g. 0.4,0.9 (the repository's code before 2020-11-02); default: the code's evenly spaced ones")
    args = ap.parse_args()
    generate.shims()
    rows = []
    for case in [int(c) for c in args.cases.split(",")]:
        Environment = generate.environment(args.repo, case)
        knots = [float(x) for x in args.knots.split(",")] if args.knots else None
        for e in range(args.episodes):
            np.random.seed(e)
            stdout, sys.stdout = sys.stdout, open(os.devnull, "w")
            try:
                with generate.knots_at(Environment, knots):
                    env = generate.make_env(Environment, case)
                    np.random.seed(e)
                    env.reset()
                    stream = clipped_normals(1000 * case + e, env.action_space.shape[0])
                    total, k, done = 0.0, 0, False
                    while not done:
                        _, reward, done, info = env.step(next(stream))
                        total += reward
                        k += 1
            finally:
                sys.stdout.close()
                sys.stdout = stdout
            blown = int(k < round(env.total_learning_steps)) if hasattr(env, "total_learning_steps") else 0
            rows.append(f"{case},{e},{k},{total!r},{blown}\n")
            print(rows[-1], end="", flush=True)
            tmp = args.out + ".tmp"
            with open(tmp, "w") as f:
                f.write("case,episode,actions,return,blown_up\n" + "".join(rows))
            os.replace(tmp, args.out)


if __name__ == "__main__":
    main()

"""Ray RLlib's PPO on softrod's native vector env: the scale-out path (an existing distributed
engine, not one of softrod's own).

    python benchmarks/rllib_ppo.py --runners 2 --envs-per-runner 4 --iterations 5 --out rllib.jsonl

Each env runner holds one ``softrod.ThesisVectorEnv`` (``vector_entry_point``: N robots stepped
in Rust, next-step auto-reset as RLlib expects). On a multi-machine Ray cluster the same script
runs unchanged with ``ray.init(address="auto")`` (``--address auto``) after ``ray start`` on each
machine, and ``--runners`` set to the cluster's cores. Writes one JSON line per iteration: env
steps sampled, env steps/s, mean episode return, wall time.
"""

import argparse
import json
import time

import ray
from gymnasium.vector import AutoresetMode
from ray.rllib.algorithms.ppo import PPOConfig
from ray.tune.registry import register_env


def make_env(ctx):
    import softrod

    run = ctx.get("run", "4")
    n = ctx.get("num_envs")
    if n is None:
        return softrod.ThesisEnv(run=run)
    return softrod.ThesisVectorEnv(int(n), run=run, num_threads=int(ctx.get("threads", 1)), autoreset_mode=AutoresetMode.NEXT_STEP)


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("--runners", type=int, default=2)
    p.add_argument("--envs-per-runner", type=int, default=4)
    p.add_argument("--iterations", type=int, default=5)
    p.add_argument("--run", default="4")
    p.add_argument("--address", default=None, help="a running Ray cluster ('auto'); default: a local one")
    p.add_argument("--fragment", type=int, default=600, help="env steps per env per sample (600: 10 episodes)")
    p.add_argument("--dump-keys", action="store_true")
    p.add_argument("--out", default=None)
    a = p.parse_args()
    ray.init(address=a.address, num_cpus=None if a.address else max(a.runners, 1) + 1, include_dashboard=False, log_to_driver=True)
    register_env("softrod-thesis", make_env)
    fragment = a.fragment
    batch = fragment * a.envs_per_runner * max(a.runners, 1)
    config = (
        PPOConfig()
        .environment("softrod-thesis", env_config={"run": a.run})
        .env_runners(
            num_env_runners=a.runners,
            num_envs_per_env_runner=a.envs_per_runner,
            gym_env_vectorize_mode="vector_entry_point",
            rollout_fragment_length=fragment,
            num_cpus_per_env_runner=1,
            sample_timeout_s=600.0,
        )
        .training(train_batch_size_per_learner=batch, minibatch_size=60, num_epochs=10, lr=3e-4, gamma=0.99, lambda_=0.95, clip_param=0.2)
    )
    algo = config.build_algo()
    out = open(a.out, "w") if a.out else None
    start = time.time()
    last_steps, last_t = 0, start
    for it in range(1, a.iterations + 1):
        r = algo.train()
        if a.dump_keys and it == 1:
            def walk(d, pre=""):
                for k, v in d.items():
                    if isinstance(v, dict):
                        walk(v, pre + k + "/")
                    else:
                        print(pre + k, v if isinstance(v, (int, float)) else type(v).__name__)
            walk(r)
        now = time.time()
        steps = r["env_runners"]["num_env_steps_sampled_lifetime"]
        row = {
            "iteration": it,
            "runners": a.runners,
            "envs_per_runner": a.envs_per_runner,
            "env_steps": int(steps),
            "env_steps_per_s": (steps - last_steps) / (now - last_t),
            "episode_return_mean": r["env_runners"].get("episode_return_mean"),
            # the sampling alone (env runners stepping envs and the policy), without the update
            "sampling_s": r.get("timers", {}).get("env_runner_sampling_timer"),
            "wall_s": now - start,
        }
        last_steps, last_t = steps, now
        print(json.dumps(row), flush=True)
        if out:
            out.write(json.dumps(row) + "\n")
            out.flush()
    algo.stop()
    ray.shutdown()


if __name__ == "__main__":
    main()

"""Hyperparameter search for run 4 (the thesis MDP: scenario 3, target B, 60-step episodes) with
Optuna, as rl-zoo3's `-optimize` runs one: a TPE sampler, a median pruner, several seeds a trial.

The objective is how close the final policy gets within a fixed budget of episodes: per seed
log10(max(e, 0.03 mm) / 0.3 mm), e the final deterministic policy's final tip error, averaged
over the trial's seeds (negative: within the thesis' 0.3 mm). Each trial trains its seeds half
way (`softrod train --stop-after-updates`), reports the mean to the pruner, and resumes to the
end (the learning-rate and clip schedules run over the whole budget, so a resumed run is the run).
The recipe is applied over configs/ppo_tuned.yaml; the MDP is not touched.

    python3 -m venv /tmp/opt && /tmp/opt/bin/pip install optuna
    /tmp/opt/bin/python scripts/optimize_ppo.py --out runs/hpo --trials 40 --episodes 1500 --seeds 100,101

Writes OUT/study.db (Optuna's storage: the study continues where it stopped), OUT/trials.csv (one
row per finished or pruned trial: its parameters, per-seed errors, value, wall time) and, per
trial, its runs under OUT/trial<k>/ (removed when the trial ends unless --keep).
"""

import argparse
import csv
import math
import os
import re
import shutil
import subprocess
import time
from concurrent.futures import ThreadPoolExecutor

import optuna

THESIS_RUN4 = ["--set", "env.reward.scenario=3", "--set", "env.target.position=[0.0592,0.0,0.0783]"]
STEPS = 60  # control steps an episode


def recipe(trial):
    """The search space, around the tuned recipe (docs/training.md)."""
    n_envs = trial.suggest_categorical("n_envs", [2, 4, 8])
    return {
        "train.n_envs": n_envs,
        "ppo.learning_rate": "{linear: %g}" % trial.suggest_float("learning_rate", 1e-4, 3e-3, log=True),
        "ppo.clip_range": "{linear: %g}" % trial.suggest_categorical("clip_range", [0.1, 0.2, 0.3]),
        "ppo.batch_size": trial.suggest_categorical("batch_size", [30, 60, 120]),
        "ppo.n_epochs": trial.suggest_categorical("n_epochs", [5, 10, 20]),
        "ppo.ent_coef": trial.suggest_float("ent_coef", 1e-4, 0.05, log=True),
        "ppo.gamma": trial.suggest_categorical("gamma", [0.9, 0.95, 0.98, 0.99]),
        "ppo.gae_lambda": trial.suggest_categorical("gae_lambda", [0.8, 0.9, 0.95, 0.98]),
        "ppo.max_grad_norm": trial.suggest_categorical("max_grad_norm", [0.5, 1.0, 5.0]),
    }


def sets(params, episodes, seed):
    out = list(THESIS_RUN4)
    for k, v in params.items():
        out += ["--set", f"{k}={v}"]
    return out + ["--set", f"ppo.total_timesteps={episodes * STEPS}", "--set", f"ppo.seed={seed}", "--set", "train.checkpoint_every=0"]


def train(binary, out, args, stop_after=None, resume=False):
    cmd = [binary, "train", "--config", "configs/ppo_tuned.yaml", "--out", out] + args
    if resume:
        cmd += ["--resume", os.path.join(out, "final.ckpt")]
    if stop_after is not None:
        cmd += ["--stop-after-updates", str(stop_after)]
    env = dict(os.environ, RAYON_NUM_THREADS="1")
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env=env)


def final_error_mm(binary, out):
    text = subprocess.run([binary, "eval", "--checkpoint", os.path.join(out, "final.ckpt")], check=True, capture_output=True, text=True).stdout
    return float(re.search(r"final tip error: ([0-9.]+) mm", text).group(1))


def score(errors):
    return sum(math.log10(max(e, 0.03) / 0.3) for e in errors) / len(errors)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", required=True)
    ap.add_argument("--trials", type=int, default=40)
    ap.add_argument("--episodes", type=int, default=1500, help="the budget a trial trains (episodes)")
    ap.add_argument("--seeds", default="100,101", help="seeds a trial trains, in parallel (one thread each)")
    ap.add_argument("--binary", default="target/release/softrod")
    ap.add_argument("--keep", action="store_true")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    seeds = [int(s) for s in a.seeds.split(",")]
    study = optuna.create_study(
        study_name="run4",
        storage=f"sqlite:///{os.path.abspath(a.out)}/study.db",
        load_if_exists=True,
        direction="minimize",
        sampler=optuna.samplers.TPESampler(seed=0, n_startup_trials=8),
        pruner=optuna.pruners.MedianPruner(n_startup_trials=5),
    )
    # The tuned recipe first: the point the search has to beat.
    if not study.trials:
        study.enqueue_trial({"n_envs": 4, "learning_rate": 3e-4, "clip_range": 0.2, "batch_size": 60, "n_epochs": 10, "ent_coef": 0.01, "gamma": 0.99, "gae_lambda": 0.95, "max_grad_norm": 0.5})
    table = os.path.join(a.out, "trials.csv")

    def record(trial, state, errors, value, wall):
        new = not os.path.exists(table)
        with open(table, "a", newline="") as f:
            w = csv.writer(f)
            if new:
                w.writerow(["trial", "state", "value", "errors_mm", "within_0.3mm", "wall_s"] + sorted(trial.params))
            w.writerow([trial.number, state, "" if value is None else f"{value:.4f}", " ".join(f"{e:.3f}" for e in errors), sum(e <= 0.3 for e in errors), f"{wall:.0f}"] + [trial.params[k] for k in sorted(trial.params)])

    def train_all(runs, params, stop_after=None, resume=False):
        """The trial's seeds trained in parallel (to `stop_after` updates, or resumed to the end); their final errors."""
        with ThreadPoolExecutor(len(seeds)) as pool:
            list(pool.map(lambda rs: train(a.binary, rs[0], sets(params, a.episodes, rs[1]), stop_after=stop_after, resume=resume), zip(runs, seeds)))
            return list(pool.map(lambda r: final_error_mm(a.binary, r), runs))

    def objective(trial):
        params = recipe(trial)
        start = time.time()
        runs = [os.path.join(a.out, f"trial{trial.number}", f"seed{s}") for s in seeds]
        half = a.episodes // 2 // params["train.n_envs"]
        try:
            errors = train_all(runs, params, stop_after=half)
            trial.report(score(errors), step=a.episodes // 2)
            if trial.should_prune():
                record(trial, "pruned", errors, None, time.time() - start)
                raise optuna.TrialPruned()
            errors = train_all(runs, params, resume=True)
            value = score(errors)
            trial.set_user_attr("errors_mm", errors)
            record(trial, "complete", errors, value, time.time() - start)
            return value
        finally:
            if not a.keep:
                shutil.rmtree(os.path.join(a.out, f"trial{trial.number}"), ignore_errors=True)

    left = a.trials - len([t for t in study.trials if t.state.is_finished()])
    if left > 0:
        study.optimize(objective, n_trials=left)
    best = study.best_trial
    print(f"best trial {best.number}: value {best.value:.4f}, errors {best.user_attrs.get('errors_mm')}, params {best.params}")


if __name__ == "__main__":
    main()

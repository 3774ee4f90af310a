"""softrod's PPO on the Elastica benchmark's four cases as the original code ran them, over the
paper's released PPO curves (GazzolaLab/Elastica-RL-control, supplementary_data/Case1/log_PPO_3d-
tracking_id-<batch>-0.98_<seed>_tanh_64_64/, Case2/log_PPO_3d-orientation-v2_id-<batch>-... and
Case3/Case3_paper_data/log_PPO_Case3-refined_id-<batch>-... and Case4/log_PPO_nested_regular_id-
1-2_75_30_1000000.0_<batch>_5_<seed>, monitor.csv; Stable-Baselines 2's PPO1 with the same batch): the return per episode smoothed
over 50 episodes (as Stable-Baselines' plot_results), against environment steps and against
wall-clock time. Prints, and writes as a markdown table to --table, each run's final score (the
mean return of its last 50 episodes) and wall time.

    python python/benchmarks/elastica_original_curves.py RUNS_DIR REPO OUT.png [--batch 16000] [--table T.md] \
        [--variant DIR LABEL ...]

RUNS_DIR/original_b<batch>_seed<k>/, original_reach_..., original_obstacle_... and
original_obstacle_random_b<batch>_seed<k>/monitor.csv are examples/elastica_benchmark.rs's runs
(--case original_tracking / original_reaching / original_obstacle / original_obstacle_random
--batch <batch>); REPO a clone of GazzolaLab/Elastica-RL-control (its logs are read from there, not copied).
--variant DIR LABEL (repeatable): more softrod runs, named as in RUNS_DIR, drawn and tabled as
LABEL where DIR has them (e.g. the runs with --knots 0.4,0.9).
"""

import argparse
import csv
import os
import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def read(path):
    rows = [r for r in csv.reader(l for l in path.open() if not l.startswith("#"))][1:]
    r = np.array([float(x[0]) for x in rows])
    steps = np.cumsum([int(x[1]) for x in rows])
    t = np.array([float(x[2]) for x in rows])
    return steps, r, t


def smooth(r, w=50):
    w = min(w, len(r))
    return np.convolve(r, np.ones(w) / w, "valid"), w


CASES = [
    ("case 1 (tracking)", "original_b{b}_seed*", "Case1", "log_PPO_3d-tracking_id-{b}-0.98_*_tanh_64_64"),
    ("case 2 (reaching)", "original_reach_b{b}_seed*", "Case2", "log_PPO_3d-orientation-v2_id-{b}-0.98_*_tanh_64_64"),
    ("case 3 (fixed nest)", "original_obstacle_b{b}_seed*", "Case3/Case3_paper_data", "log_PPO_Case3-refined_id-{b}-0.98_*_tanh_64_64"),
    ("case 4 (random nest)", "original_obstacle_random_b{b}_seed*", "Case4", "log_PPO_nested_regular_id-1-2_75_30_1000000.0_{b}_5_*"),
]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("runs")
    ap.add_argument("repo")
    ap.add_argument("out")
    ap.add_argument("--batch", type=int, default=16000)
    ap.add_argument("--table")
    ap.add_argument("--variant", nargs=2, action="append", default=[], metavar=("DIR", "LABEL"))
    a = ap.parse_args()
    present = [c for c in CASES if sorted(pathlib.Path(a.runs).glob(c[1].format(b=a.batch) + "/monitor.csv"))]
    fig, axes = plt.subplots(len(present), 2, figsize=(10, 3.6 * len(present)), squeeze=False)
    table = ["| case | run | seeds | final score per seed (mean return of the last 50 episodes) | range | wall time a run |", "|---|---|---|---|---|---|"]
    for (title, ours_glob, folder, theirs_glob), (ax, bx) in zip(present, axes):
        runs = lambda d: sorted(pathlib.Path(d).glob(ours_glob.format(b=a.batch) + "/monitor.csv"))  # noqa: E731
        theirs = sorted((pathlib.Path(a.repo) / "supplementary_data" / folder).glob(theirs_glob.format(b=a.batch) + "/monitor.csv"))
        sets = [(theirs, "paper (SB2 PPO1, PyElastica 0.1)", "tab:gray"), (runs(a.runs), "softrod PPO1", "tab:blue")]
        sets += [(runs(d), label, color) for (d, label), color in zip(a.variant, ["tab:orange", "tab:green", "tab:red"])]
        for files, label, color in sets:
            finals, hours = [], []
            for i, m in enumerate(files):
                steps, r, t = read(m)
                s, w = smooth(r)
                kw = dict(color=color, lw=1, alpha=0.8, label=label if i == 0 else None)
                ax.plot(steps[w - 1 :], s, **kw)
                bx.plot(t[w - 1 :] / 3600.0, s, **kw)
                finals.append(r[-50:].mean())
                hours.append(t[-1] / 3600.0)
                print(f"{title:18s} {label[:34]:34s} {m.parent.name:52s} final score {r[-50:].mean():9.1f}  steps {steps[-1]:9d}  wall {t[-1] / 3600:6.2f} h")
            if files:
                wall = f"{min(hours):.1f}-{max(hours):.1f} h" if min(hours) >= 1 else f"{min(hours) * 60:.1f}-{max(hours) * 60:.1f} min"
                table.append(f"| {title} | {label} | {len(files)} | {', '.join(f'{v:.0f}' for v in finals)} | {min(finals):.0f} to {max(finals):.0f} | {wall} |")
        ax.set_xlabel("environment steps")
        bx.set_xlabel("wall-clock time (h)")
        bx.set_xscale("log")
        for x in (ax, bx):
            x.set_ylabel("episode return (50-episode mean)")
            x.legend(fontsize=7, loc="lower right")
        ax.set_title(f"{title}, original MDP, batch {a.batch}")
        bx.set_title("the same against wall time")
    fig.tight_layout()
    # Each file written to a temporary beside it, then renamed: a failed run leaves the old one.
    out = pathlib.Path(a.out)
    tmp = out.with_name(out.name + ".tmp" + out.suffix)
    fig.savefig(tmp, dpi=110)
    os.replace(tmp, out)
    if a.table:
        t = pathlib.Path(a.table)
        tmp = t.with_name(t.name + ".tmp")
        tmp.write_text("\n".join(table) + "\n")
        os.replace(tmp, t)


if __name__ == "__main__":
    main()

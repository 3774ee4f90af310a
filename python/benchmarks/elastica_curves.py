"""Learning curves of the Elastica benchmark runs (examples/elastica_benchmark.rs writes one
monitor.csv per run: r, l, t per episode): the return per episode against environment steps,
smoothed over 50 episodes as Stable-Baselines' plot_results does, one line per seed.

    python python/benchmarks/elastica_curves.py RUNS_DIR OUT.png   # RUNS_DIR/<case>_seed<k>/monitor.csv
"""

import csv
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

CASES = [("tracking", "case 1: tracking"), ("reach", "case 2: reach"), ("obstacle", "case 3: fixed nest"), ("obstacle_random", "case 4: random nest")]


def read(path):
    rows = [r for r in csv.reader(l for l in path.open() if not l.startswith("#"))][1:]
    r = np.array([float(x[0]) for x in rows])
    steps = np.cumsum([int(x[1]) for x in rows])
    return steps, r


def main():
    runs, out = pathlib.Path(sys.argv[1]), sys.argv[2]
    present = [(c, t) for c, t in CASES if sorted(runs.glob(f"{c}_seed*/monitor.csv"))]
    fig, axes = plt.subplots(1, len(present), figsize=(4.5 * len(present), 3.4), squeeze=False)
    for ax, (case, title) in zip(axes[0], present):
        for m in sorted(runs.glob(f"{case}_seed*/monitor.csv")):
            steps, r = read(m)
            w = min(50, len(r))
            smooth = np.convolve(r, np.ones(w) / w, "valid")
            ax.plot(steps[w - 1 :], smooth, lw=1, label=m.parent.name.split("_seed")[1])
        ax.set_title(title)
        ax.set_xlabel("environment steps")
        ax.set_ylabel("episode return (50-episode mean)")
        ax.legend(title="seed", fontsize=7)
    fig.tight_layout()
    fig.savefig(out, dpi=110)


if __name__ == "__main__":
    main()

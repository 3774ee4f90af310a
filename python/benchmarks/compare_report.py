"""Tables and the learning-curve figure of the SB3-vs-softrod comparison, from the runs that
benchmarks/sb3_compare.sh writes.

    python benchmarks/compare_report.py RUNS_DIR --data report/sb3_vs_softrod --md report/sb3_vs_softrod.md

Copies each run's summary and learning curve into --data (small CSV / JSON, committed), then
writes the markdown table and report/sb3_vs_softrod.png from --data alone, so the report can be
rebuilt without the runs (``--from-data``).
"""

import argparse
import csv
import glob
import json
import os
import shutil

import numpy as np

CELLS = [("4", "thesis"), ("1B", "thesis"), ("1B", "tuned"), ("4", "tuned")]


def collect(runs, data):
    os.makedirs(data, exist_ok=True)
    for run, recipe in CELLS:
        # softrod: scripts/sweep.sh's results.tsv + seedS/learning_curve.csv
        tsv = os.path.join(runs, f"softrod_run{run}_{recipe}", "results.tsv")
        if os.path.isfile(tsv):
            for line in open(tsv):
                f = line.split()
                s = f[0]
                row = {"impl": "softrod", "run": run, "recipe": recipe, "seed": int(s), "final_tip_error_mm": float(f[1]),
                       "return": float(f[2]), "mean_return_last100": float(f[3]), "episodes": int(f[4]), "wall_s": float(f[5])}
                d = os.path.join(data, f"softrod_run{run}_{recipe}_seed{s}")
                os.makedirs(d, exist_ok=True)
                json.dump(row, open(os.path.join(d, "result.json"), "w"), indent=1)
                shutil.copy(os.path.join(runs, f"softrod_run{run}_{recipe}", f"seed{s}", "learning_curve.csv"), d)
        for res in sorted(glob.glob(os.path.join(runs, f"sb3_run{run}_{recipe}*", "seed*", "result.json"))):
            r = json.load(open(res))
            r["impl"] = "sb3"
            d = os.path.join(data, f"sb3_run{run}_{recipe}_seed{r['seed']}")
            os.makedirs(d, exist_ok=True)
            json.dump(r, open(os.path.join(d, "result.json"), "w"), indent=1)
            shutil.copy(os.path.join(os.path.dirname(res), "learning_curve.csv"), d)


def load(data):
    rows = []
    for res in sorted(glob.glob(os.path.join(data, "*", "result.json"))):
        r = json.load(open(res))
        curve = [float(x["return"]) for x in csv.DictReader(open(os.path.join(os.path.dirname(res), "learning_curve.csv")))]
        r["curve"] = curve
        rows.append(r)
    return rows


def table(rows):
    out = ["| run | recipe | implementation | seeds | final tip error, mm (per seed) | within 0.3 mm | median, mm | mean return of the last 100 episodes | wall per run, s |",
           "|---|---|---|---|---|---|---|---|---|"]
    for run, recipe in CELLS:
        for impl in ("softrod", "sb3"):
            rs = sorted((r for r in rows if r["run"] == run and r["recipe"] == recipe and r["impl"] == impl), key=lambda r: r["seed"])
            if not rs:
                continue
            tips = [r["final_tip_error_mm"] for r in rs]
            means = [r["mean_return_last100"] for r in rs]
            walls = [r["wall_s"] for r in rs]
            name = "softrod PPO" if impl == "softrod" else "SB3 PPO on softrod.ThesisEnv"
            out.append(
                f"| {run} | {recipe} | {name} | {','.join(str(r['seed']) for r in rs)} | "
                + " / ".join(f"{t:.3g}" for t in tips)
                + f" | {sum(t <= 0.3 for t in tips)} / {len(tips)} | {np.median(tips):.3g} | "
                + f"{min(means):.2f} to {max(means):.2f} | {np.median(walls):.0f} |"
            )
    return "\n".join(out)


def figure(rows, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    cells = [c for c in CELLS if any(r["run"] == c[0] and r["recipe"] == c[1] for r in rows)]
    fig, axes = plt.subplots(1, len(cells), figsize=(5 * len(cells), 4), squeeze=False)
    for ax, (run, recipe) in zip(axes[0], cells):
        for impl, color in (("softrod", "tab:blue"), ("sb3", "tab:orange")):
            for r in (r for r in rows if r["run"] == run and r["recipe"] == recipe and r["impl"] == impl):
                c = np.asarray(r["curve"])
                k = min(100, len(c))
                smooth = np.convolve(c, np.ones(k) / k, mode="valid")
                ax.plot(np.arange(k, len(c) + 1), smooth, color=color, alpha=0.7, lw=1,
                        label=("softrod PPO" if impl == "softrod" else "SB3 PPO") if r["seed"] == min(x["seed"] for x in rows if x["impl"] == impl and x["run"] == run and x["recipe"] == recipe) else None)
        ax.set_title(f"run {run}, {recipe} recipe")
        ax.set_xlabel("episode")
        ax.set_ylabel("episode return (mean of the last 100)")
        ax.legend(loc="lower right")
        ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main():
    p = argparse.ArgumentParser()
    p.add_argument("runs", nargs="?")
    p.add_argument("--data", default="report/sb3_vs_softrod")
    p.add_argument("--md", default="report/sb3_vs_softrod.md")
    p.add_argument("--png", default="report/sb3_vs_softrod.png")
    a = p.parse_args()
    if a.runs:
        collect(a.runs, a.data)
    rows = load(a.data)
    figure(rows, a.png)
    md = open(a.md).read() if os.path.isfile(a.md) else ""
    begin, end = "<!-- table: begin -->", "<!-- table: end -->"
    t = f"{begin}\n{table(rows)}\n{end}"
    md = md[: md.index(begin)] + t + md[md.index(end) + len(end):] if begin in md else md + "\n" + t + "\n"
    open(a.md, "w").write(md)
    print(table(rows))


if __name__ == "__main__":
    main()

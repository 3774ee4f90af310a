"""Tables and the learning-curve figure of the SB3-vs-softrod comparison, from the runs that
benchmarks/sb3_compare.sh writes.

    python benchmarks/compare_report.py RUNS_DIR --data report/sb3_vs_softrod --md report/sb3_vs_softrod.md

Collects every run's summary and learning curve into --data as two tables (committed):
``results.csv`` (one row per run) and ``learning_curves.csv.gz`` (one row per training episode:
implementation, run, recipe, seed, episode, return, as the runs wrote them). It then writes the
markdown table and report/sb3_vs_softrod.png from --data alone, so the report can be rebuilt
without the runs (no RUNS_DIR).
"""

import argparse
import csv
import glob
import gzip
import io
import json
import os

import numpy as np

CELLS = [("4", "thesis"), ("1B", "thesis"), ("1B", "tuned"), ("4", "tuned")]
# results.csv's columns (a run's result.json; sb3, torch and paused_s are SB3's only).
RESULT_FIELDS = ["impl", "run", "recipe", "seed", "episodes", "final_tip_error_mm", "return", "mean_return_last100", "wall_s", "paused_s", "sb3", "torch"]
NUMBERS = {"seed": int, "episodes": int, "final_tip_error_mm": float, "return": float, "mean_return_last100": float, "wall_s": float, "paused_s": int}
CURVE_FIELDS = ["impl", "run", "recipe", "seed", "episode", "return"]


def curve_of(path):
    """A learning curve's returns as written (text), episode order."""
    return [x["return"] for x in csv.DictReader(open(path))]


def collect(runs):
    """Every run under RUNS_DIR: its result (dict) with its returns as "curve" (text)."""
    rows = []
    for run, recipe in CELLS:
        # softrod: scripts/sweep.sh's results.tsv + seedS/learning_curve.csv
        tsv = os.path.join(runs, f"softrod_run{run}_{recipe}", "results.tsv")
        if os.path.isfile(tsv):
            for line in open(tsv):
                f = line.split()
                s = f[0]
                row = {"impl": "softrod", "run": run, "recipe": recipe, "seed": int(s), "final_tip_error_mm": float(f[1]),
                       "return": float(f[2]), "mean_return_last100": float(f[3]), "episodes": int(f[4]), "wall_s": float(f[5])}
                row["curve"] = curve_of(os.path.join(runs, f"softrod_run{run}_{recipe}", f"seed{s}", "learning_curve.csv"))
                rows.append(row)
        for res in sorted(glob.glob(os.path.join(runs, f"sb3_run{run}_{recipe}*", "seed*", "result.json"))):
            r = json.load(open(res))
            r["impl"] = "sb3"
            r["curve"] = curve_of(os.path.join(os.path.dirname(res), "learning_curve.csv"))
            rows.append(r)
    return rows


def write_data(rows, data):
    """The two tables of --data: results.csv and learning_curves.csv.gz (gzip with no name or
    time stamp, so the same runs give the same bytes)."""
    os.makedirs(data, exist_ok=True)
    key = lambda r: (r["impl"], r["run"], r["recipe"], int(r["seed"]))
    rows = sorted(rows, key=key)
    with open(os.path.join(data, "results.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, RESULT_FIELDS, lineterminator="\n")
        w.writeheader()
        for r in rows:
            extra = set(r) - set(RESULT_FIELDS) - {"curve"}
            assert not extra, f"result fields without a column: {extra}"
            w.writerow({k: r.get(k, "") for k in RESULT_FIELDS})
    text = io.StringIO()
    w = csv.writer(text, lineterminator="\n")
    w.writerow(CURVE_FIELDS)
    for r in rows:
        for i, ret in enumerate(r["curve"], 1):
            w.writerow([r["impl"], r["run"], r["recipe"], r["seed"], i, ret])
    with open(os.path.join(data, "learning_curves.csv.gz"), "wb") as f:
        with gzip.GzipFile(filename="", mode="wb", fileobj=f, mtime=0, compresslevel=9) as z:
            z.write(text.getvalue().encode())


def load(data):
    """The runs of --data, each a dict of its result with "curve" (its returns, floats)."""
    rows = []
    for r in csv.DictReader(open(os.path.join(data, "results.csv"))):
        rows.append({k: NUMBERS.get(k, str)(v) for k, v in r.items() if v != ""})
    curves = {}
    with gzip.open(os.path.join(data, "learning_curves.csv.gz"), "rt", newline="") as f:
        for x in csv.DictReader(f):
            curves.setdefault((x["impl"], x["run"], x["recipe"], int(x["seed"])), []).append(float(x["return"]))
    for r in rows:
        r["curve"] = curves[(r["impl"], r["run"], r["recipe"], r["seed"])]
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
        write_data(collect(a.runs), a.data)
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

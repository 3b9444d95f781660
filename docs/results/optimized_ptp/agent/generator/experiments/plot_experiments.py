"""The scratch experiments' validation scores (20 episodes, seeds 2,000,000 on) from their logs,
as one figure: python plot_experiments.py (writes experiments.png beside it)."""

from __future__ import annotations

import ast
import re
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

HERE = Path(__file__).parent
RUNS = [  # (log, line prefix, label)
    ("quick40.log", "Variant(kind='linear', ridge=10.0, size=40, guard_m=None)", "regression, 40 plans,\nunguarded"),
    (
        "quick40.log",
        "Variant(kind='linear', ridge=10.0, size=40, guard_m=0.02)",
        "regression, 40 plans,\nshrink guard 2 cm",
    ),
    ("quick2.log", "shrink 0.0 ", "regression, 40 plans,\nshrink guard 0 cm"),
    ("quick2.log", "repair 0.02 ", "regression, 40 plans,\npush guard 2 cm"),
    ("amort60.log", "ridge ", "regression, 60 plans,\npush guard"),
    ("amort60.log", "amortised ", "cost fit: 60 ep., 5 cm,\n100 it."),
    ("e1.log", "100_100_300_linear_0.05_10 {", "cost, linear: 100 ep.,\n5 cm, 300 it."),
    ("e3.log", "100_100_300_linear_0.03_10 {", "cost, linear: 100 ep.,\n3 cm, 300 it."),
    ("e2.log", "100_400_300_linear_0.05_10 {", "cost, linear: 400 ep.,\n5 cm, 300 it."),
    ("e6.log", "100_100_800_linear_0.025_10 {", "cost, linear: 100 ep.,\n2.5 cm, 800 it."),
    ("e5.log", "100_100_300_quadratic_0.03_10 {", "cost, quadratic: 100 ep.,\n3 cm, 300 it."),
    ("e4.log", "100_400_300_quadratic_0.03_10 {", "cost, quadratic: 400 ep.,\n3 cm, 300 it."),
]


def scores(log: str, prefix: str) -> tuple[dict, list[float]]:
    line = next(line for line in (HERE / log).read_text().splitlines() if line.startswith(prefix))
    summary = ast.literal_eval(re.search(r"\{.*?\}", line).group(0))
    peaks = ast.literal_eval(line[line.rindex("[") :])
    return summary, peaks


def main() -> None:
    fig, ax = plt.subplots(figsize=(14, 5.5))
    for k, (log, prefix, _) in enumerate(RUNS):
        summary, peaks = scores(log, prefix)
        ax.plot([k] * len(peaks), peaks, "o", color="0.6", ms=3)
        ax.plot(k, summary["mean_peak_deg"], "D", color="C0" if summary["success"] == 1.0 else "C3", ms=8)
        ax.annotate(f"{summary['mean_peak_deg']:.2f}\n{summary['success']:.0%}", (k + 0.12, summary["mean_peak_deg"]),
                    fontsize=7)  # fmt: skip
    ax.axhline(1.6, color="k", ls=":", lw=1, label="1.25 x the planner's test mean (1.28 deg)")
    ax.set_xticks(range(len(RUNS)), [label for _, _, label in RUNS], fontsize=7, rotation=30, ha="right")
    ax.set(ylabel="peak base deviation (deg)", yscale="log", title="generator experiments: validation episodes "
           "(grey: each; diamond: mean, red if not every episode succeeded)")  # fmt: skip
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(HERE / "experiments.png", dpi=110)


if __name__ == "__main__":
    main()

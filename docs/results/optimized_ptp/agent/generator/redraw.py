"""Redraw generators.png from generators.csv with the study's own figure code: the run that made
the table drew its bar labels over each other. The per-episode peaks the figure's last panel
needs (not in the csv) are scored again from the kept generators, by the same evaluator on the
same validation episodes (deterministic: the same numbers). Run from the repository root:

    python docs/results/optimized_ptp/agent/generator/redraw.py
"""

from __future__ import annotations

import csv
from pathlib import Path

from rn_gym.agents.plan_generator.generator import PlanGenerator
from rn_gym.agents.plan_generator.study import VALIDATION_EPISODES, _figure, best_row, score_generator
from rn_gym.evaluation.episodes import VALIDATION_SEED

HERE = Path(__file__).parent


def _row(raw: dict[str, str]) -> dict:
    optional = {key: (float(raw[key]) if raw[key] else None) for key in ("guard_m", "cost_margin_m")}
    numbers = {key: float(raw[key]) for key in ("ridge", "success", "contact", "mean_peak_deg", "largest_peak_deg")}
    return {**raw, **optional, **numbers, "plans": int(raw["plans"]), "peaks_deg": []}


def main() -> None:
    with (HERE / "generators.csv").open() as file:
        rows = [_row(raw) for raw in csv.DictReader(file)]
    regression = best_row([r for r in rows if r["cost_margin_m"] is None and r["guard_m"] is not None])
    for row in {id(r): r for r in (regression, best_row(rows))}.values():
        generator = PlanGenerator.load(HERE / "variants" / f"{row['name']}.npz")
        scores = score_generator(generator, VALIDATION_EPISODES, VALIDATION_SEED)
        assert abs(scores["mean_peak_deg"] - row["mean_peak_deg"]) < 1e-9, (scores["mean_peak_deg"], row)
        row["peaks_deg"] = scores["peaks_deg"]
    print(f"wrote {_figure(rows, HERE)}")


if __name__ == "__main__":
    main()

"""The README's two set-up commands head the README, and CI runs its test command verbatim."""

from __future__ import annotations

import json
import re
from pathlib import Path

from tests.readme_blocks import _same, block_names, check_block

ROOT = Path(__file__).resolve().parents[1]


def readme_commands() -> list[str]:
    text = (ROOT / "README.md").read_text()
    setup = text.split("## Set-up on a fresh machine", 1)[1].split("\n## ", 1)[0]
    return re.findall(r"```bash\n(.+?)\n```", setup, flags=re.S)


def test_readme_has_exactly_two_setup_commands() -> None:
    commands = readme_commands()
    assert len(commands) == 2
    assert all("\n" not in c for c in commands)
    assert commands[1].rstrip().endswith("pytest")


def test_ci_runs_the_readme_test_command() -> None:
    ci = (ROOT / ".ci" / "run").read_text()
    assert readme_commands()[1] in ci.splitlines()


def test_every_generated_block_is_checked_by_a_test() -> None:
    """Each block of the README and the docs pages is compared with its command's output by some
    test, on the page that shows it; a block name is on one page only."""
    checked = set()
    for path in (ROOT / "tests").rglob("test_*.py"):
        calls = re.findall(r'check_block\(\s*"([\w-]+)".*?page="([^"]+)"', path.read_text(), flags=re.S)
        checked |= set(calls)
    shown = block_names()
    assert shown and all(len(where) == 1 for where in shown.values()), shown
    assert {(name, where[0]) for name, where in shown.items()} <= checked


def test_block_comparison_catches_a_changed_figure() -> None:
    assert _same("| a | 0.03014 | 95% |", "| a | 0.03015 | 95% |", rel=0.01)
    assert not _same("| a | 0.03014 | 95% |", "| a | 0.03015 | 95% |", rel=0.0)
    assert not _same("| a | 0.03014 | 95% |", "| a | 0.0312 | 95% |", rel=0.01)
    assert not _same("| a | 0.03014 | 95% |", "| b | 0.03014 | 95% |", rel=0.01)


def agents_table(results: dict) -> str:
    """The learned-agents table of the README, from ``docs/results/agents.json``."""

    def row(env: str, policy: str, mode: str, steps: str, summary: dict) -> str:
        error_key = next(k for k in summary if k.startswith("mean_final_"))
        return (
            f"| {env} | {policy} | {mode} | {steps} | {summary['success_rate']:.0%} | "
            f"{summary['collision_rate']:.0%} | {summary['mean_peak_base_deviation_deg']:.2g} +- "
            f"{summary['std_peak_base_deviation_deg']:.1g} | {summary['mean_length']:.4g} | "
            f"{summary[error_key]:.3g} ({error_key.removeprefix('mean_final_')}) |"
        )

    lines = [
        "| env | policy | action mode | training steps | success | collision | peak base deviation (deg, "
        "mean +- std) | episode length (steps) | final task error |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    lines += [
        row(
            key.split(":")[0].removeprefix("rn_gym/"),
            f"`{key.split(':')[1]}` (analytic)",
            "joint_velocity",
            "-",
            summary,
        )
        for key, summary in results["analytic"].items()
    ]
    for name, agent in results["agents"].items():
        mode = name.split("_", 1)[1]
        env = agent["run"].split("_", 1)[0]
        lines.append(row(env, "PPO", mode, f"{results['timesteps'][name] // 1000}k", agent["random"]))
    return "\n".join(lines)


def test_readme_shows_the_learned_agents_results() -> None:
    check_block(
        "agents", agents_table(json.loads((ROOT / "docs/results/agents.json").read_text())), page="docs/site/agents.md"
    )


def saved_output(name: str) -> str:
    return "```\n" + (ROOT / f"docs/results/{name}.txt").read_text().strip() + "\n```"


def test_readme_shows_the_saved_benchmark_outputs() -> None:
    """The bench blocks are `rn-gym speed` outputs saved under docs/results/ (machine figures: the
    files are the record, the README shows them as they are)."""
    check_block("bench-model", saved_output("bench_model"), page="docs/site/speed.md")
    check_block("bench-env", saved_output("bench_env"), page="docs/site/speed.md")
    check_block("bench-train", saved_output("bench_train"), page="docs/site/speed.md")
    check_block("bench-evaluate", saved_output("bench_evaluate"), page="docs/site/speed.md")


def test_readme_shows_the_model_error_comparison() -> None:
    """The table of ``rn-gym model-error --compare``, written from its committed JSON."""
    from rn_gym.agents.scoring.model_error_comparison import comparison_table

    rows = json.loads((ROOT / "docs/results/model_error_comparison/model_error_comparison.json").read_text())
    check_block("model-error-comparison", comparison_table(rows), page="docs/site/model-error.md")


def test_readme_shows_ptp_through_the_held_mode() -> None:
    """The table of PTP through the held null_space mode, from the committed evaluations."""
    lines = [
        "| policy through the held mode | episodes | success | final worst-joint error (deg, mean) "
        "| peak base deviation (deg, mean) | collision |",
        "|---|---|---|---|---|---|",
    ]
    for path in sorted((ROOT / "docs/results/ptp_null_space").glob("*.json"), reverse=True):
        summary = json.loads(path.read_text())
        assert summary["env_id"] == "rn_gym/PTP-v1" and summary["env_kwargs"] == {"action_mode": "null_space"}
        lines.append(
            f"| `{summary['policy']}` | {summary['episodes']} from {summary['first_seed']} | "
            f"{summary['success_rate']:.0%} | {summary['mean_final_joint_error_deg']:.3g} | "
            f"{summary['mean_peak_base_deviation_deg']:.2g} | {summary['collision_rate']:.0%} |"
        )
    check_block("ptp-null-space", "\n".join(lines), page="docs/site/agents.md")


def test_the_readme_videos_exist_and_stay_small() -> None:
    """Every GIF the README shows is committed and at most 2 MB, one per task."""
    shown = re.findall(r"!\[\w+\]\((docs/results/videos/[\w-]+\.gif)\)", (ROOT / "README.md").read_text())
    assert sorted(Path(path).stem for path in shown) == ["deploy", "inspect", "ptp"]
    for path in shown:
        assert 10_000 < (ROOT / path).stat().st_size <= 2_000_000, path

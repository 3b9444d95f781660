"""Reaction analysis of the paper's Figs. 3 and 4, and the joint partition it recommends.

Fig. 3: at q = 0 with each joint alone at 1 rad/s, the norm of the interference angular
momentum ||M~wm e_i|| (N m s). Fig. 4: joints 1 and 2 together at 1 rad/s, the rotational and
translational-moment parts of eq. (6).
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from rn_gym.evaluation.figures import save_figures
from rn_gym.physics.model import SpaceRobotModel
from rn_gym.util.files import write_text_whole

N_DEPENDENT = 3  # eq. (5) needs at least 3 dependent joints to cancel a 3-D reaction


@dataclass(frozen=True)
class ReactionAnalysis:
    q_deg: list[float]
    interference_norm_per_joint: list[float]  # Fig. 3, N m s at 1 rad/s
    split_joints: list[int]  # 1-based joints driven at 1 rad/s for Fig. 4
    rotational_norm: float  # Fig. 4, N m s
    translational_norm: float
    rotational_xyz: list[float]
    translational_xyz: list[float]
    dependent_joints: list[int]  # recommended compensating joints, 1-based
    independent_joints: list[int]

    @property
    def translational_to_rotational(self) -> float:
        return self.translational_norm / self.rotational_norm


def analyze(
    model: SpaceRobotModel, q: np.ndarray | None = None, split_joints: tuple[int, ...] = (1, 2)
) -> ReactionAnalysis:
    """Figs. 3 and 4 at ``q`` (default zero). The recommended dependent joints are the
    ``N_DEPENDENT`` joints of largest reaction: they cancel a reaction with the least motion."""
    q = np.zeros(model.dof) if q is None else q
    _, m_wm = model.interference_inertia(q)
    norms = np.linalg.norm(m_wm, axis=0)
    rotational, translational = model.interference_split(q)
    qdot = np.zeros(model.dof)
    qdot[[j - 1 for j in split_joints]] = 1.0
    rot, trans = rotational @ qdot, translational @ qdot
    order = np.argsort(-norms, kind="stable")
    dependent = sorted(int(j) + 1 for j in order[:N_DEPENDENT])
    return ReactionAnalysis(
        q_deg=np.degrees(q).tolist(),
        interference_norm_per_joint=norms.tolist(),
        split_joints=list(split_joints),
        rotational_norm=float(np.linalg.norm(rot)),
        translational_norm=float(np.linalg.norm(trans)),
        rotational_xyz=rot.tolist(),
        translational_xyz=trans.tolist(),
        dependent_joints=dependent,
        independent_joints=[j for j in range(1, model.dof + 1) if j not in dependent],
    )


def format_table(result: ReactionAnalysis) -> str:
    """The analysis as a printable table."""
    lines = ["Fig. 3: interference angular momentum per joint at 1 rad/s, q = 0", "joint  ||M~wm e_i|| (N m s)"]
    lines += [f"{i:5d}  {n:10.3f}" for i, n in enumerate(result.interference_norm_per_joint, start=1)]
    joints = "+".join(str(j) for j in result.split_joints)
    lines += [
        "",
        f"Fig. 4: joints {joints} at 1 rad/s, eq. (6) split (N m s)",
        f"  rotational (link rotation)        {result.rotational_norm:10.3f}",
        f"  translational (moment of momentum) {result.translational_norm:10.3f}",
        f"  ratio translational / rotational   {result.translational_to_rotational:10.1f}",
        "",
        f"recommended dependent (compensating) joints: {result.dependent_joints}",
        f"independent joints: {result.independent_joints}",
    ]
    return "\n".join(lines)


def markdown_summary(result: ReactionAnalysis) -> str:
    """The analysis as markdown: Fig. 3 as a table, Fig. 4 and the recommended partition in a line."""
    joints = range(1, len(result.interference_norm_per_joint) + 1)
    split = "+".join(str(j) for j in result.split_joints)
    return "\n".join(
        [
            "| joint | " + " | ".join(str(j) for j in joints) + " |",
            "|---|" + "---|" * len(result.interference_norm_per_joint),
            "| `||M~wm e_i||` (N m s) | " + " | ".join(f"{n:.3g}" for n in result.interference_norm_per_joint) + " |",
            "",
            f"Fig. 4, joints {split} at 1 rad/s: translational moment {result.translational_norm:.4g} N m s, "
            f"rotational {result.rotational_norm:.3g} N m s ({result.translational_to_rotational:.3g}x). "
            f"Recommended dependent joints {result.dependent_joints}, independent {result.independent_joints}.",
        ]
    )


def plot(result: ReactionAnalysis, out: Path) -> list[Path]:
    """Bar charts of Figs. 3 and 4 as PNG files in ``out``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    joints = np.arange(1, len(result.interference_norm_per_joint) + 1)
    fig3, ax = plt.subplots(figsize=(5, 3.2))
    colours = ["tab:red" if j in result.dependent_joints else "tab:blue" for j in joints]
    ax.bar(joints, result.interference_norm_per_joint, color=colours)
    ax.set(
        xlabel="joint",
        ylabel="||M~wm e_i|| (N m s)",
        xticks=joints,
        title="Interference angular momentum, 1 rad/s, q = 0\n(red: recommended dependent joints)",
    )
    fig4, ax4 = plt.subplots(figsize=(5, 3.2))
    x = np.arange(3)
    ax4.bar(x - 0.2, result.rotational_xyz, 0.4, label=f"rotational ({result.rotational_norm:.1f})")
    ax4.bar(x + 0.2, result.translational_xyz, 0.4, label=f"translational moment ({result.translational_norm:.1f})")
    ax4.set(
        xticks=x,
        xticklabels=["x", "y", "z"],
        ylabel="N m s (base frame)",
        title=f"Eq. (6) split, joints {result.split_joints} at 1 rad/s",
    )
    ax4.axhline(0, color="k", lw=0.5)
    ax4.legend(fontsize=8)
    return save_figures(
        {fig3: out / "fig3_interference_per_joint.png", fig4: out / "fig4_rotational_vs_translational.png"}, dpi=120
    )


def run(out: Path) -> ReactionAnalysis:
    """`rn-gym analyze`: table to stdout, PNGs, ``analysis.json`` and ``analysis.md`` into ``out``."""
    out.mkdir(parents=True, exist_ok=True)
    result = analyze(SpaceRobotModel.default())
    print(format_table(result))
    record = asdict(result) | {"translational_to_rotational": result.translational_to_rotational}
    write_text_whole(out / "analysis.json", json.dumps(record, indent=2))
    write_text_whole(out / "analysis.md", markdown_summary(result) + "\n")
    for path in plot(result, out):
        print(f"wrote {path}")
    print(f"wrote {out / 'analysis.json'} and {out / 'analysis.md'}")
    return result

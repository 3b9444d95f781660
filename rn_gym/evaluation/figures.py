"""Writing matplotlib figures to PNG files, shared by `rn-gym analyze` and `rn-gym reproduce`, and
a picture of the robot (`rn-gym render`)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any, Literal

from rn_gym.util.files import whole_file


def save_figures(figures: dict[Any, Path], dpi: int) -> list[Path]:
    """Lay out, write (each file whole or not at all) and close each figure at its path; returns
    the paths."""
    import matplotlib.pyplot as plt

    for fig, path in figures.items():
        fig.tight_layout()
        with whole_file(path) as partial:
            fig.savefig(partial, dpi=dpi)
        plt.close(fig)
    return list(figures.values())


def save_robot_picture(
    q_deg: Sequence[float], path: Path, size: tuple[int, int], camera: Literal["external", "hand"]
) -> Path:
    """A picture of the robot at the joint angles ``q_deg`` (degrees), ``size`` (width, height)
    pixels from ``camera``, written to ``path`` whole or not at all; returns the path."""
    import matplotlib.pyplot as plt
    import numpy as np

    from rn_gym.physics.simulator import FreeFloatingSimulator
    from rn_gym.validation import check_vector

    q = np.radians(check_vector(q_deg, 7, "q_deg"))
    with FreeFloatingSimulator() as sim:
        sim.reset(q)
        image = sim.render(*size, camera=camera)
    with whole_file(path) as partial:
        plt.imsave(partial, image)
    return path

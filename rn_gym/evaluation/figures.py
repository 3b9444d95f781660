"""Writing matplotlib figures to PNG files, shared by `rn-gym analyze` and `rn-gym reproduce`."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from rn_gym.files import whole_file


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

"""The paper's scenarios, read from ``configs/scenarios.yaml`` (installed as ``rn_gym.configs``)."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache
from importlib import resources

import numpy as np

from rn_gym.util.yaml_text import load_yaml


@dataclass(frozen=True)
class InspectScenario:
    """Hand-camera inspection (paper 4.1): rotate the tool by ``angle`` about ``axis_base``."""

    q_start: np.ndarray
    axis_base: np.ndarray
    angle: float
    duration: float


@dataclass(frozen=True)
class DeployScenario:
    """Deployment from the stowed configuration (paper 4.2)."""

    q_stowed: np.ndarray
    duration: float


@dataclass(frozen=True)
class PTPScenario:
    """Point-to-point motion (paper 4.3) from ``q_start`` to ``q_goal``."""

    q_start: np.ndarray
    q_goal: np.ndarray
    duration: float


@dataclass(frozen=True)
class PaperScenarios:
    inspect: InspectScenario
    deploy: DeployScenario
    ptp: PTPScenario


@cache
def paper_scenarios() -> PaperScenarios:
    """The paper's three scenarios in radians and seconds."""
    raw = load_yaml(resources.files("rn_gym.configs").joinpath("scenarios.yaml").read_text())
    ins, dep, ptp = raw["inspect"], raw["deploy"], raw["ptp"]
    axis = np.array(ins["axis_base"], dtype=float)
    return PaperScenarios(
        inspect=InspectScenario(
            np.radians(ins["q_start_deg"]),
            axis / np.linalg.norm(axis),
            float(np.radians(ins["angle_deg"])),
            float(ins["duration_s"]),
        ),
        deploy=DeployScenario(np.radians(dep["q_stowed_deg"]), float(dep["duration_s"])),
        ptp=PTPScenario(np.radians(ptp["q_start_deg"]), np.radians(ptp["q_goal_deg"]), float(ptp["duration_s"])),
    )

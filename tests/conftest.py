"""Shared fixtures: one analytic model per session, a fresh simulator per test."""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
import pytest

from rn_gym.physics.model import SpaceRobotModel
from rn_gym.physics.simulator import FreeFloatingSimulator


@pytest.fixture(scope="session")
def model() -> SpaceRobotModel:
    return SpaceRobotModel.default()


@pytest.fixture
def sim_240() -> Iterator[FreeFloatingSimulator]:
    with FreeFloatingSimulator(physics_hz=240.0) as sim:
        yield sim


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20261213)


@pytest.fixture(autouse=True, scope="session")
def minari_datasets_path(tmp_path_factory: pytest.TempPathFactory) -> Iterator[None]:
    """Minari datasets the tests write go to a temporary folder, never to the user's own."""
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv("MINARI_DATASETS_PATH", str(tmp_path_factory.mktemp("minari")))
        yield


@pytest.fixture(autouse=True, scope="session")
def plan_cache_path(tmp_path_factory: pytest.TempPathFactory) -> Iterator[None]:
    """Plans the tests make are cached in a temporary folder shared by the session, never in the
    user's own cache."""
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv("RN_GYM_PLAN_CACHE", str(tmp_path_factory.mktemp("plans")))
        yield

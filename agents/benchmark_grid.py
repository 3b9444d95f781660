"""Moved to :mod:`rn_gym.agents.benchmark.grid`: this path is kept, with a warning, for one version."""

from rn_gym.agents.benchmark.grid import *  # noqa: F403
from rn_gym.agents.deprecated import warn_moved

warn_moved(__name__, "rn_gym.agents.benchmark.grid")

"""Moved to :mod:`rn_gym.agents.training.config`: this path is kept, with a warning, for one version."""

from rn_gym.agents.deprecated import warn_moved
from rn_gym.agents.training.config import *  # noqa: F403

warn_moved(__name__, "rn_gym.agents.training.config")

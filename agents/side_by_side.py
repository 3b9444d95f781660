"""Moved to :mod:`rn_gym.agents.scoring.side_by_side`: this path is kept, with a warning, for one version."""

from rn_gym.agents.deprecated import warn_moved
from rn_gym.agents.scoring.side_by_side import *  # noqa: F403

warn_moved(__name__, "rn_gym.agents.scoring.side_by_side")

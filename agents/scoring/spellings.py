"""The spellings of a policy on the command line (``--policy SPEC``), apart from what resolves
them (:mod:`rn_gym.agents.scoring.resolver`): the CLI builds its parsers from them at every start,
and reading them costs no import of the envs, the agents or SB3."""

CONTROLLER = "controller:"
GENERATOR = "generator:"
POLICY_SPECS = "controller:<name>, zero, random, pretrained:<name>, generator:<file>, a run folder or a model zip"
"""The spellings of a policy (``--policy``)."""

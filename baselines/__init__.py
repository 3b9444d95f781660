"""The paper's analytic controllers (installed as ``rn_gym.baselines``)."""

"""Configuration files shipped with rn-gym (installed as ``rn_gym.configs``)."""

"""What every layer may use, below the physics: files written whole (``files``), YAML as rn-gym
reads it (``yaml_text``), progress bars (``progress``), the kinds of command-line value
(``flags``), the command's first moments (``startup``) and old import paths kept one version
(``deprecated``). Standard library, NumPy, PyYAML and tqdm only; imports nothing of rn_gym
above :mod:`rn_gym.validation`.
"""

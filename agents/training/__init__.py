"""``rn-gym train`` for PPO, SAC and TD3: ``config`` (hyperparameters, checked whole before a run
starts), ``run_folder`` (the files of a run, written whole), ``train`` (train and resume),
``expert_start`` (a run started from a clone, replay preloaded with demonstrations),
``learning_curve`` (a run's curve on fixed validation episodes) and ``curve_figure`` (the curves of
many runs on one figure, ``rn-gym curves``).
"""

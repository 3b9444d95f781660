"""Imitation of the analytic experts into Stable-Baselines3 policies (``rn-gym train --algo bc|dagger``).

``config`` (the run's keys, checked whole), ``regression`` (the actor fitted on the expert's actions,
the standardization folded in), ``rounds`` (the run: demonstrations, DAgger's rounds, the models).

The learner is the actor of a stock ``PPO("MlpPolicy", ...)``: its deterministic action, the mean
of its Gaussian, is regressed (mean square error, Adam) on the expert's actions in [-1, 1]. The
expert is an analytic controller acting on the same env's observations
(:class:`rn_gym.policies.ControllerPolicy`, by default the env task's expert). It is asked on
*every* observation of every episode, whoever acts: the path trackers plan at the episode's start
and keep their state along it.

- ``bc``: behaviour cloning on ``n_demos`` expert episodes collected on the fly, optionally with
  Gaussian action noise ``demo_noise`` executed (the expert's clean action is recorded).
- ``dagger``: the same demonstrations (round 0), then ``n_rounds`` rounds: the mixture policy runs
  ``episodes_per_round`` episodes (at each step the expert's action with probability
  ``beta_i = beta0 * decay**i`` in round ``i = 0, 1, ...``, else the learner's), every visited
  state is labelled with the expert's action, the data are aggregated and the actor is fitted
  again on the aggregate (``epochs`` passes, at most ``max_grad_steps`` gradient steps a round).

With ``normalize`` the actor is fitted on standardized observations (:class:`Normalization`,
fixed from the run's first data) and the standardization is folded into the saved policy's first
layers (:func:`fold_normalization`), so the saved policy still reads raw observations. With
``final_learning_rate`` each fit's rate falls on a cosine from ``learning_rate`` to it.
``expert_options`` go to the expert's constructor (PTP's expert plans to arrive early and holds
the goal harder: ``{duration: 25.0, settle_gain: 8.0}``). ``dataset`` starts the aggregate from
expert-labelled data: a Minari dataset id of ``rn-gym demos``, a ``dataset.npz`` or a run folder.

A run folder as ``rn-gym train`` writes it (:mod:`rn_gym.agents.training.run_folder`): ``config.yaml`` (the
method, env, expert, hyperparameters, seed and versions), ``command.txt``, ``curve.jsonl`` (one
point per round on the fixed validation episodes: ``env_steps`` = every simulated step so far,
demonstrations and rollouts, and ``expert_queries``), ``best_model.zip`` (the round with the best
validation score: success rate, then the lower peak base deviation), ``final_model.zip``
(``interrupted_model.zip`` after a Ctrl-C) and ``dataset.npz``, the aggregate (compressed:
``observations``, the expert's ``actions``, ``episode_starts``, the ``rounds`` that collected
them), rewritten after every round; at the end, with Minari installed, the run's own episodes
(executed actions, the expert's labels in ``infos``) also become the Minari dataset
``rn_gym/<task>/<run folder>-v0``, its id in ``minari_dataset.txt``. The models are stock SB3
zips (``PPO.load(path)``) with the policy's ``log_std`` at ``log_std_init``, low, so that a PPO
fine-tune starts with little exploration noise; ``rn-gym evaluate --model RUN`` scores them like
any run.

Hyperparameters come from ``configs/<method>.yaml`` keyed by env id over a ``default``, with
``-params key:value`` overrides on top (the conventions of :mod:`rn_gym.agents.training.config`); every key
is checked before anything is written, an unknown one refused with the closest names.
"""

from rn_gym.util.deprecated import moved_names

__getattr__ = moved_names(
    __name__,
    {
        "Counts": "rn_gym.agents.imitation.rounds",
        "DEMO_KEYS": "rn_gym.agents.imitation.config",
        "ImitationConfig": "rn_gym.agents.imitation.config",
        "MINARI_ID": "rn_gym.agents.imitation.rounds",
        "Normalization": "rn_gym.agents.imitation.regression",
        "OPTIONAL_KEYS": "rn_gym.agents.imitation.config",
        "ROUND_KEYS": "rn_gym.agents.imitation.config",
        "STD_FLOOR": "rn_gym.agents.imitation.regression",
        "actor_mean": "rn_gym.agents.imitation.regression",
        "bc_loss": "rn_gym.agents.imitation.regression",
        "build_imitation_config": "rn_gym.agents.imitation.config",
        "fit_actor": "rn_gym.agents.imitation.regression",
        "fold_normalization": "rn_gym.agents.imitation.regression",
        "input_layers": "rn_gym.agents.imitation.regression",
        "keys_of": "rn_gym.agents.imitation.config",
        "load_imitation_config": "rn_gym.agents.imitation.config",
        "run_dataset_id": "rn_gym.agents.imitation.rounds",
        "train_imitation": "rn_gym.agents.imitation.rounds",
    },
)
"""The names of the old flat module, served from where they are now, with a warning."""

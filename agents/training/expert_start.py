"""Expert-started reinforcement learning (``rn-gym train --algo ppo|sac|td3 --init RUN``, ``--demos``).

``--init RUN`` starts a new PPO, SAC or TD3 run from the policy of another run (a BC or DAgger
run folder, a model zip in one, or a shipped agent ``pretrained:<name>``) on the same env:

- **PPO**: the actor's layers are copied (the source is a stock PPO zip, as the imitation runs
  save), so the new run's deterministic policy is the source's exactly; its ``log_std`` is set
  to ``init_log_std``: exploration starts small.
- **SAC, TD3**: their actors squash their output with tanh, so they cannot take PPO's layers;
  they are fitted instead (Adam, mean square error) to the source's deterministic actions on the
  observations of ``init_episodes`` episodes the source plays itself. SAC's ``log_std`` head
  then gives ``init_log_std`` everywhere (weights zeroed, bias set).
- **Critic warm-up** (all three): for the first ``critic_warmup_steps`` env steps of the run the
  actor's parameters receive no gradient, so the value function or the critics learn the
  source's returns before the policy moves by them, and fine-tuning does not wreck the clone.

``--demos DATASET_ID`` preloads SAC's or TD3's replay buffer with the transitions of a Minari
dataset of ``rn-gym demos`` (its executed actions; a step that ends the episode by truncation is
stored as not terminal, SB3's ``TimeLimit.truncated``).

The source must act on the same env id in the same action mode, and its actor must have the new
policy's shapes; otherwise a ``ValueError`` names the difference before anything is written.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path
from typing import cast

import gymnasium as gym
import numpy as np
import torch
from stable_baselines3 import PPO, SAC, TD3
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm

from rn_gym.agents.datasets.aggregate import collect_episode
from rn_gym.agents.pretrained import PREFIX, resolve_model
from rn_gym.agents.scoring.evaluate import load_agent
from rn_gym.agents.training.config import TrainConfig
from rn_gym.envs import action_mode_of, make_env
from rn_gym.evaluation.rollout import ExpertMixture

DISTILL_EPOCHS = 30
"""Passes over the source's episodes when fitting a squashed actor (SAC, TD3)."""
DISTILL_BATCH = 256
DISTILL_LEARNING_RATE = 1e-3

PPO_ACTOR = ("mlp_extractor.policy_net.", "action_net.")
"""The state-dict prefixes of a PPO policy's actor (its critic is ``value_net`` and
``mlp_extractor.value_net``)."""


def load_source(source: str, config: TrainConfig) -> PPO:
    """The model ``--init`` names, checked to act on ``config``'s env in its action mode."""
    agent = load_agent(resolve_model(source))
    if agent.env_id != config.env_id:
        raise ValueError(f"--init {source} acts on {agent.env_id}, but this run trains on {config.env_id}")
    theirs, ours = action_mode_of(agent.env_kwargs), action_mode_of(config.env_kwargs)
    if theirs != ours:
        raise ValueError(f"--init {source} acts in action_mode {theirs}, but this run's env is in {ours}")
    model = agent.model
    if not isinstance(model, PPO):
        raise ValueError(f"--init {source} is a {type(model).__name__} model: start from a PPO, BC or DAgger one")
    return model


def _shapes(state: dict[str, torch.Tensor]) -> dict[str, tuple[int, ...]]:
    return {name: tuple(value.shape) for name, value in state.items()}


def _actor_state(policy: torch.nn.Module) -> dict[str, torch.Tensor]:
    return {name: value for name, value in policy.state_dict().items() if name.startswith(PPO_ACTOR)}


def copy_ppo_actor(source: PPO, target: PPO, init_log_std: float) -> None:
    """``target``'s actor made ``source``'s (``ValueError`` when their shapes differ), its
    ``log_std`` set to ``init_log_std``."""
    theirs, ours = _actor_state(source.policy), _actor_state(target.policy)
    if _shapes(theirs) != _shapes(ours):
        raise ValueError(
            f"the --init policy's actor has layers {list(_shapes(theirs).values())}, this run's "
            f"{list(_shapes(ours).values())}: give policy_kwargs the source's net_arch"
        )
    target.policy.load_state_dict(theirs, strict=False)
    with torch.no_grad():
        target.policy.log_std.fill_(init_log_std)


def _squashed_action(model: SAC | TD3, obs: torch.Tensor) -> torch.Tensor:
    """The deterministic action of a SAC or TD3 actor, differentiable."""
    if isinstance(model, SAC):
        return model.actor(obs, deterministic=True)
    return model.actor(obs)


def distill_actor(source: PPO, target: SAC | TD3, env: gym.Env, episodes: int, init_log_std: float, seed: int) -> float:
    """Fit ``target``'s actor to ``source``'s deterministic actions on ``episodes`` episodes the
    source plays on ``env``; returns the final mean square error."""
    rng = np.random.default_rng(seed)
    records = [collect_episode(env, ExpertMixture(source, rng=rng), seed + i) for i in range(episodes)]
    obs = torch.as_tensor(np.concatenate([r.observations for r in records]), dtype=torch.float32)
    labels = torch.as_tensor(np.concatenate([r.expert_actions for r in records]), dtype=torch.float32)
    optimizer = torch.optim.Adam(target.actor.parameters(), lr=DISTILL_LEARNING_RATE)
    loss = torch.zeros(())
    for _ in range(DISTILL_EPOCHS):
        for index in torch.as_tensor(rng.permutation(len(obs))).split(DISTILL_BATCH):
            loss = torch.nn.functional.mse_loss(_squashed_action(target, obs[index]), labels[index])
            optimizer.zero_grad()
            loss.backward()
            optimizer.step()
    if isinstance(target, SAC):
        head = cast("torch.nn.Linear", target.actor.log_std)  # a Linear without gSDE
        with torch.no_grad():
            head.weight.zero_()
            head.bias.fill_(init_log_std)
    else:
        target.actor_target.load_state_dict(target.actor.state_dict())
    return loss.item()


def start_from(model: BaseAlgorithm, config: TrainConfig, seed: int) -> int:
    """Start ``model`` from ``config.init``'s policy (see the module's docstring); returns the env
    steps the source had spent (its saved ``num_timesteps``: an imitation run's demonstrations and
    rollouts), which the new run's learning curve starts after."""
    assert config.init is not None
    source = load_source(config.init, config)
    if isinstance(model, PPO):
        copy_ppo_actor(source, model, config.init_log_std)
    else:
        assert isinstance(model, SAC | TD3)
        env = make_env(config.env_id, config.env_kwargs)
        try:
            distill_actor(source, model, env, config.init_episodes, config.init_log_std, seed)
        finally:
            env.close()
    return int(source.num_timesteps)


def actor_parameters(model: BaseAlgorithm) -> Iterator[torch.nn.Parameter]:
    """The parameters that move the policy: PPO's actor layers and ``log_std``, SAC's and TD3's actor."""
    if isinstance(model, PPO):
        for name, parameter in model.policy.named_parameters():
            if name.startswith(PPO_ACTOR) or name == "log_std":
                yield parameter
    elif isinstance(model, SAC | TD3):
        yield from model.actor.parameters()


class CriticWarmup(BaseCallback):
    """Holds the actor still (no gradient) in the updates before the run has taken ``steps`` env
    steps (SB3 updates after each rollout, once its ``on_rollout_end`` has run)."""

    def __init__(self, steps: int) -> None:
        super().__init__()
        self.steps = steps

    def _hold(self) -> None:
        learning = self.num_timesteps >= self.steps
        for parameter in actor_parameters(self.model):
            parameter.requires_grad_(learning)

    def _on_training_start(self) -> None:
        self._hold()

    def _on_rollout_end(self) -> None:
        self._hold()

    def _on_step(self) -> bool:
        return True


def preload_demos(model: BaseAlgorithm, dataset_id: str, env: gym.Env) -> int:
    """Add every transition of Minari dataset ``dataset_id`` (of ``env``) to ``model``'s replay
    buffer; returns their number."""
    from rn_gym.agents.datasets.minari_demos import check_dataset_of, open_dataset

    if not isinstance(model, OffPolicyAlgorithm):
        raise ValueError(f"--demos fills a replay buffer: {type(model).__name__} has none (use sac or td3)")
    dataset = open_dataset(dataset_id)
    check_dataset_of(dataset, dataset_id, env)
    buffer = model.replay_buffer
    assert buffer is not None
    count = 0
    for episode in dataset.iterate_episodes():
        for t in range(len(episode.actions)):
            truncated = bool(episode.truncations[t]) and not bool(episode.terminations[t])
            buffer.add(
                episode.observations[t][None],
                episode.observations[t + 1][None],
                episode.actions[t][None],
                np.array([episode.rewards[t]]),
                np.array([episode.terminations[t] or episode.truncations[t]]),
                [{"TimeLimit.truncated": truncated}],
            )
            count += 1
    return count


def check_init_source(source: str) -> str:
    """``source`` as recorded: a shipped agent's name as given, a path resolved; ``ValueError``
    where nothing is there."""
    path = resolve_model(source)
    if not path.exists():
        raise ValueError(f"--init {source} does not exist: give a run folder, a model zip or pretrained:<name>")
    return source if source.startswith(PREFIX) else str(Path(source).resolve())

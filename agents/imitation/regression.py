"""The regression of the learner's actor on the expert's actions (mean square error, Adam), and the
observations' standardization folded into the saved policy's first layers."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import torch
from stable_baselines3.common.policies import ActorCriticPolicy
from stable_baselines3.common.torch_layers import FlattenExtractor

STD_FLOOR = 0.05
"""The smallest scale of an observation component under ``normalize`` (observation units): a
component that hardly varies in the first data is not blown up."""


def actor_mean(policy: ActorCriticPolicy, observations: torch.Tensor) -> torch.Tensor:
    """The policy's deterministic action before clipping: the mode (mean) of its Gaussian, what
    ``predict(obs, deterministic=True)`` returns."""
    return policy.get_distribution(observations).mode()


def bc_loss(policy: ActorCriticPolicy, observations: torch.Tensor, actions: torch.Tensor) -> torch.Tensor:
    """Mean square error between the policy's deterministic actions and the expert's."""
    return torch.nn.functional.mse_loss(actor_mean(policy, observations), actions)


def fit_actor(
    policy: ActorCriticPolicy,
    optimizer: torch.optim.Optimizer,
    observations: np.ndarray,
    actions: np.ndarray,
    epochs: int,
    batch_size: int,
    max_grad_steps: int,
    rng: np.random.Generator,
    final_learning_rate: float | None = None,
) -> list[float]:
    """``epochs`` passes over the data in shuffled minibatches, at most ``max_grad_steps``
    gradient steps in all; the mean loss of each pass. Only the actor's parameters receive
    gradients (the value net and ``log_std`` are left as they are). With ``final_learning_rate``
    the optimizer's rate falls on a cosine from its own to that one over the fit's steps."""
    obs = torch.as_tensor(observations, device=policy.device)
    target = torch.as_tensor(actions, device=policy.device)
    losses: list[float] = []
    steps = 0
    total = min(max_grad_steps, epochs * math.ceil(len(obs) / batch_size))
    schedule = None if final_learning_rate is None else _cosine(optimizer, final_learning_rate, total)
    policy.set_training_mode(True)
    for _ in range(epochs):
        order = torch.as_tensor(rng.permutation(len(obs)), device=policy.device)
        batch_losses = []
        for begin in range(0, len(obs), batch_size):
            if steps == max_grad_steps:
                break
            index = order[begin : begin + batch_size]
            loss = bc_loss(policy, obs[index], target[index])
            optimizer.zero_grad()
            loss.backward()
            optimizer.step()
            if schedule is not None:
                schedule.step()
            steps += 1
            batch_losses.append(loss.item())
        if batch_losses:
            losses.append(float(np.mean(batch_losses)))
    policy.set_training_mode(False)
    if schedule is not None:
        for group in optimizer.param_groups:  # the next fit starts from the optimizer's own rate again
            group["lr"] = group["initial_lr"]
    return losses


def _cosine(optimizer: torch.optim.Optimizer, final: float, steps: int) -> torch.optim.lr_scheduler.LRScheduler:
    for group in optimizer.param_groups:
        group.setdefault("initial_lr", group["lr"])
        group["lr"] = group["initial_lr"]
    return torch.optim.lr_scheduler.CosineAnnealingLR(optimizer, T_max=max(steps, 1), eta_min=final)


@dataclass(frozen=True)
class Normalization:
    """``(obs - mean) / scale``, the coordinates the actor is fitted in: fixed for a run from its
    first data, each component's standard deviation floored at :data:`STD_FLOOR`, or the identity.

    The rn-gym observations mix scales (the base deviation of a PTP episode reaches a few hundred
    units of the 0.05 deg tolerance, joint terms stay within 1): fitted on raw observations, the
    first layer is dominated by the large components."""

    mean: np.ndarray
    scale: np.ndarray

    @classmethod
    def of(cls, observations: np.ndarray, normalize: bool) -> Normalization:
        if not normalize:
            return cls(np.zeros(observations.shape[1], np.float32), np.ones(observations.shape[1], np.float32))
        return cls(observations.mean(axis=0), np.maximum(observations.std(axis=0), STD_FLOOR))

    def __call__(self, observations: np.ndarray) -> np.ndarray:
        return ((observations - self.mean) / self.scale).astype(np.float32)


def input_layers(policy: ActorCriticPolicy) -> list[str]:
    """The names of the linear layers that read the observation: the first of the actor's and of
    the critic's branch (their output heads when a branch has no hidden layer)."""
    if not isinstance(policy.features_extractor, FlattenExtractor) or not policy.share_features_extractor:
        raise ValueError("imitation needs the MlpPolicy's own FlattenExtractor, shared by actor and critic")
    extractor = policy.mlp_extractor
    return [
        f"mlp_extractor.{branch}.0" if len(getattr(extractor, branch)) else head
        for branch, head in (("policy_net", "action_net"), ("value_net", "value_net"))
    ]


def fold_normalization(trained: ActorCriticPolicy, target: ActorCriticPolicy, normalization: Normalization) -> None:
    """Load ``trained`` (which reads normalized observations) into ``target``, a policy of the same
    architecture that reads raw observations: each input layer's weights ``W`` become ``W / scale``
    and its bias ``b`` becomes ``b - (W / scale) mean``, so that ``target(obs) = trained(norm(obs))``."""
    state = {name: value.detach().clone() for name, value in trained.state_dict().items()}
    mean = torch.as_tensor(normalization.mean, dtype=torch.float32, device=trained.device)
    scale = torch.as_tensor(normalization.scale, dtype=torch.float32, device=trained.device)
    for layer in input_layers(trained):
        weight = state[f"{layer}.weight"] / scale
        state[f"{layer}.bias"] = state[f"{layer}.bias"] - weight @ mean
        state[f"{layer}.weight"] = weight
    target.load_state_dict(state)

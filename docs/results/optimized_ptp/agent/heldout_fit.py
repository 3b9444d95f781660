"""Can a policy fitted on some episodes' plans predict another episode's? An offline test on an
imitation run's aggregate (observations and the expert's labels): the pool episodes are split,
one in six held out whole, and actors are fitted on the rest (observations standardized on the
training part, Adam at 1e-3 falling on a cosine to 1e-5, batches of 256, one thread).

    python docs/results/optimized_ptp/agent/heldout_fit.py DATASET.npz STEPS VARIANT...

prints each variant's mean square error on the training part and on the held-out episodes,
beside the labels' variance on the held-out episodes (the error of predicting their mean).
"""

from __future__ import annotations

import sys
import time

import numpy as np
import torch

VARIANTS = {
    "tanh256x2": ([256, 256], torch.nn.Tanh),  # the imitation's actor
    "relu256x2": ([256, 256], torch.nn.ReLU),
    "relu256x3": ([256, 256, 256], torch.nn.ReLU),
}


def pool_items(observations: np.ndarray, starts: np.ndarray) -> np.ndarray:
    """Each step's pool episode, told by its episode's first goal error (the last 7 components)."""
    episode = np.cumsum(starts) - 1
    keys = [tuple(np.round(first[-7:], 3)) for first in observations[starts]]
    index = {key: i for i, key in enumerate(dict.fromkeys(keys))}
    return np.array([index[key] for key in keys])[episode]


def actor(inputs: int, arch: list[int], activation: type[torch.nn.Module]) -> torch.nn.Sequential:
    layers: list[torch.nn.Module] = []
    for width in arch:
        layers += [torch.nn.Linear(inputs, width), activation()]
        inputs = width
    return torch.nn.Sequential(*layers, torch.nn.Linear(inputs, 7))


def fit(name: str, data: tuple[torch.Tensor, ...], steps: int) -> None:
    x_train, y_train, x_test, y_test = data
    torch.manual_seed(0)
    model = actor(x_train.shape[1], *VARIANTS[name])
    optimizer = torch.optim.Adam(model.parameters(), 1e-3)
    schedule = torch.optim.lr_scheduler.CosineAnnealingLR(optimizer, steps, 1e-5)
    draws = torch.Generator().manual_seed(0)
    started = time.time()
    for _ in range(steps):
        batch = torch.randint(len(x_train), (256,), generator=draws)
        loss = torch.nn.functional.mse_loss(model(x_train[batch]), y_train[batch])
        optimizer.zero_grad()
        loss.backward()
        optimizer.step()
        schedule.step()
    with torch.no_grad():
        train = torch.nn.functional.mse_loss(model(x_train), y_train).item()
        test = torch.nn.functional.mse_loss(model(x_test), y_test).item()
    seconds = time.time() - started
    print(f"{name}: train mse {train:.4f}, held-out episodes mse {test:.4f} ({seconds:.0f} s)", flush=True)


def main() -> None:
    torch.set_num_threads(1)
    stored = np.load(sys.argv[1])
    observations, actions, starts = stored["observations"], stored["actions"], stored["episode_starts"]
    item = pool_items(observations, starts)
    items = item.max() + 1
    held = np.random.default_rng(0).choice(items, size=max(1, items // 6), replace=False)
    test = np.isin(item, held)
    mean, scale = observations[~test].mean(0), np.maximum(observations[~test].std(0), 1e-3)
    x = torch.tensor((observations - mean) / scale, dtype=torch.float32)
    y = torch.tensor(actions)
    print(
        f"{items} pool episodes, {len(held)} held out; {int((~test).sum())} training steps, "
        f"{int(test.sum())} held out; held-out labels' variance {float(actions[test].var(0).mean()):.4f}",
        flush=True,
    )
    for name in sys.argv[3:]:
        fit(name, (x[~test], y[~test], x[test], y[test]), int(sys.argv[2]))


if __name__ == "__main__":
    main()

"""Watch a policy (``rn-gym enjoy --env ID --policy SPEC --video FILE.gif|FILE.mp4``).

Episodes are rendered offscreen (pybullet's TinyRenderer, no display needed) from the external
camera, the hand camera or both side by side, at the reset and after every step; beside the
picture a panel shows the time, the base deviation (deg, with the 0.05 deg tolerance), the task
error, and their histories so far. Every ``frame_skip``-th frame is kept (the last of each
episode always), so a GIF stays small. GIFs are written by imageio (a core dependency); MP4 needs imageio-ffmpeg
(``pip install "rn-gym[video]"``, which brings moviepy too, for Gymnasium's ``RecordVideo``: that
records one camera and draws no overlay).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from rn_gym.agents.scoring.resolver import resolve_policy
from rn_gym.envs import make_env
from rn_gym.envs.choices import CAMERAS, VIEWS, check_choice
from rn_gym.envs.paper_tasks.task import ATTITUDE_TOLERANCE_DEG
from rn_gym.evaluation.episodes import EVALUATION_SEED, task_error_key
from rn_gym.evaluation.rollout import Step, rollout
from rn_gym.util.files import whole_file
from rn_gym.util.progress import progress_bar
from rn_gym.validation import check_integer

PANEL_WIDTH = 220  # pixels of the text and history panel
PANEL_HEIGHT = 200  # at least: a smaller picture is padded to it
FRAME_SECONDS = 0.05  # shown per kept frame, before frame skipping: real time at 20 Hz


def _check_video(path: Path) -> str:
    suffix = path.suffix.lower()
    if suffix not in (".gif", ".mp4"):
        raise ValueError(f"--video must end in .gif or .mp4, got {path}")
    if suffix == ".mp4":
        try:
            import imageio_ffmpeg  # noqa: F401
        except ImportError as exc:
            raise ValueError('MP4 needs imageio-ffmpeg: pip install "rn-gym[video]", or write a .gif') from exc
    return suffix


def _picture(env: Any, camera: str, width: int, height: int) -> np.ndarray:
    sim = env.unwrapped.sim
    if camera == "both":
        return np.concatenate([sim.render(width, height, camera) for camera in CAMERAS], axis=1)
    return sim.render(width, height, camera)


def _history(
    draw: Any, top: int, box_height: int, series: np.ndarray, scale: tuple[float, float, str, str], color: Any
) -> None:
    """``series`` as a line in the box at ``top``, scaled from ``low`` to ``high`` of ``scale``,
    whose labels are written at the box's top and bottom."""
    low, high, high_label, low_label = scale
    draw.rectangle((8, top, PANEL_WIDTH - 8, top + box_height), outline=(160, 160, 160))
    draw.text((PANEL_WIDTH - 10, top + 2), high_label, fill=(90, 90, 90), anchor="ra")
    draw.text((PANEL_WIDTH - 10, top + box_height - 2), low_label, fill=(90, 90, 90), anchor="rd")
    xs = np.linspace(10, PANEL_WIDTH - 10, max(len(series), 2))[: len(series)]
    ys = top + box_height - (series - low) / max(high - low, 1e-9) * box_height
    draw.line(list(zip(xs.tolist(), ys.tolist(), strict=True)), fill=color, width=2)


def _panel(height: int, t: float, deviation: list[float], error: list[float], error_key: str) -> np.ndarray:
    """The text and the histories (base deviation on a log scale from 1e-8 deg, with the
    tolerance marked, green while every step so far is within it, red once one is not; the task
    error), each box labelled with its scale, drawn with Pillow (matplotlib's dependency)."""
    from PIL import Image, ImageDraw

    image = Image.new("RGB", (PANEL_WIDTH, height), (255, 255, 255))
    draw = ImageDraw.Draw(image)
    green, red = (0, 120, 0), (200, 0, 0)
    draw.text((8, 6), f"t = {t:5.2f} s", fill=(0, 0, 0))
    within = deviation[-1] <= ATTITUDE_TOLERANCE_DEG
    draw.text((8, 22), f"base deviation {deviation[-1]:.2e} deg", fill=green if within else red)
    draw.text((8, 38), f"{error_key} {error[-1]:.3g}", fill=(0, 0, 160))
    box = (height - 80) // 2
    log_deviation = np.log10(np.maximum(deviation, 1e-8))
    high = max(0.0, float(np.ceil(log_deviation.max())))
    history_color = green if max(deviation) <= ATTITUDE_TOLERANCE_DEG else red
    _history(draw, 60, box, log_deviation, (-8.0, high, f"1e{high:.0f} deg", "1e-8 deg"), history_color)
    tolerance = 60 + box - (np.log10(ATTITUDE_TOLERANCE_DEG) + 8.0) / (high + 8.0) * box
    draw.line([(8, tolerance), (PANEL_WIDTH - 8, tolerance)], fill=(120, 120, 120))
    draw.text((12, tolerance - 1), f"{ATTITUDE_TOLERANCE_DEG:g} deg", fill=(90, 90, 90), anchor="ld")
    errors = np.asarray(error, dtype=float)
    low, top = min(0.0, float(errors.min())), float(errors.max())
    _history(draw, 70 + box, box, errors, (low, top, f"{top:.3g}", f"{low:.3g}"), (0, 0, 160))
    return np.asarray(image)


def record_video(
    env_id: str,
    spec: str,
    video: Path,
    episodes: int = 1,
    seed: int = EVALUATION_SEED,
    camera: str = CAMERAS[0],
    env_kwargs: dict[str, Any] | None = None,
    frame_skip: int = 1,
    size: tuple[int, int] = (320, 240),
    progress: bool = False,
) -> int:
    """Render ``episodes`` episodes of policy ``spec`` into ``video``; returns the frames an
    episode has before skipping (the reset's and one per step, per episode)."""
    suffix = _check_video(video)
    check_choice(camera, VIEWS, "camera")
    check_integer(frame_skip, "frame_skip")
    policy = resolve_policy(spec, env_id, seed)
    env = make_env(env_id, {**(env_kwargs or {}), **policy.action_kwargs})
    recorder, instants = FrameRecorder(camera, size, frame_skip), 0
    try:
        predictor = policy.build(env)
        for episode in progress_bar(range(episodes), desc="enjoy", unit="episode", disable=None if progress else True):
            instants += rollout(predictor, env, seed + episode, [recorder]) + 1
    finally:
        env.close()
    _write(video, suffix, recorder.frames, FRAME_SECONDS * frame_skip)
    return instants


class FrameRecorder:
    """The observer that keeps an episode's frames: the reset's and one after every step, every
    ``frame_skip``-th and the last (only those are rendered)."""

    def __init__(self, camera: str, size: tuple[int, int], frame_skip: int) -> None:
        self.camera, self.size, self.frame_skip = camera, size, frame_skip
        self.frames: list[np.ndarray] = []

    def on_reset(self, env: Any, observation: np.ndarray, info: dict[str, Any]) -> None:
        self.error_key = task_error_key(env)
        self.deviation, self.error = [info["base_deviation_deg"]], [info[self.error_key]]
        self.steps = 0
        self._keep(env)

    def on_step(self, env: Any, step: Step) -> None:
        self.steps += 1
        self.deviation.append(step.info["base_deviation_deg"])
        self.error.append(step.info[self.error_key])
        if step.done or self.steps % self.frame_skip == 0:
            self._keep(env)

    def _keep(self, env: Any) -> None:
        self.frames.append(_frame(env, self.camera, self.size, self.deviation, self.error, self.error_key))


def _frame(
    env: Any, camera: str, size: tuple[int, int], deviation: list[float], error: list[float], error_key: str
) -> np.ndarray:
    """The picture, padded to the panel's height, and the panel beside it."""
    picture = _picture(env, camera, *size)
    height = max(picture.shape[0], PANEL_HEIGHT)
    picture = np.pad(picture, ((0, height - picture.shape[0]), (0, 0), (0, 0)), constant_values=255)
    return np.concatenate([picture, _panel(height, env.unwrapped.robot_state.t, deviation, error, error_key)], axis=1)


def _write(video: Path, suffix: str, frames: list[Any], seconds: float) -> None:
    import imageio.v2 as imageio

    with whole_file(video) as partial:
        if suffix == ".gif":
            imageio.mimsave(partial, frames, duration=1000.0 * seconds, loop=0)  # Pillow's GIF takes ms
        else:
            imageio.mimsave(partial, frames, fps=1.0 / seconds)

"""Watching a policy (``rn-gym enjoy``): a frame per step plus the reset's, skipping, refusals."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from rn_gym.agents.scoring import enjoy
from rn_gym.agents.scoring.enjoy import record_video
from rn_gym.envs.paper_tasks.task import ATTITUDE_TOLERANCE_DEG
from tests.cli.test_cli import assert_refused, run_cli

DEPLOY = "rn_gym/Deploy-v1"
SHORT = {"max_base_deviation_deg": 0.02}  # random actions end the episode within a few steps


def _gif_frames(path: Path) -> list[np.ndarray]:
    with Image.open(path) as image:
        frames = []
        for index in range(image.n_frames):
            image.seek(index)
            frames.append(np.asarray(image.convert("RGB")))
    return frames


@pytest.mark.parametrize("frame_skip", [1, 3])
def test_a_video_has_a_frame_per_step_and_the_reset_s_before_skipping(tmp_path: Path, frame_skip: int) -> None:
    from rn_gym.evaluation.episodes import run_policy_episode
    from rn_gym.policies import RandomPolicy

    video = tmp_path / "random.gif"
    rendered = record_video(DEPLOY, "random", video, seed=5, env_kwargs=SHORT, frame_skip=frame_skip, size=(80, 60))
    import gymnasium as gym

    with gym.make(DEPLOY, **SHORT) as env:
        steps = run_policy_episode(RandomPolicy(env.action_space, 5), env, 5).length  # the same seeded actions
    assert rendered == steps + 1
    kept = len(range(0, rendered, frame_skip)) + (1 if (rendered - 1) % frame_skip else 0)
    frames = _gif_frames(video)
    assert len(frames) == kept
    assert frames[0].shape == (200, 80 + 220, 3)  # the picture (padded to the panel's height), then the panel
    assert not np.array_equal(frames[0], frames[-1])


def test_both_cameras_stand_side_by_side(tmp_path: Path) -> None:
    video = tmp_path / "both.gif"
    record_video(DEPLOY, "random", video, seed=5, env_kwargs=SHORT, camera="both", size=(80, 60))
    assert _gif_frames(video)[0].shape == (200, 2 * 80 + 220, 3)


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--video", "{tmp}/a.avi"], "must end in one of .gif, .mp4"),
        (["--video", "{tmp}/a.gif", "--policy", "controller:three_phase"], "three_phase"),
        (["--video", "{tmp}/a.gif", "--frame-skip", "0"], "argument --frame-skip: must be an integer from 1"),
    ],
)
def test_bad_requests_are_refused_in_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], argv: list[str], message: str
) -> None:
    argv = [a.replace("{tmp}", str(tmp_path)) for a in argv]
    base = ["enjoy", "--env", DEPLOY] + ([] if "--policy" in argv else ["--policy", "zero"])
    code, err = run_cli([*base, *argv], capsys)
    assert_refused(code, err, message)
    assert not any(tmp_path.iterdir())


@pytest.mark.skipif(importlib.util.find_spec("imageio_ffmpeg") is not None, reason="imageio-ffmpeg is installed")
def test_mp4_without_ffmpeg_says_what_to_install(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code, err = run_cli(["enjoy", "--env", DEPLOY, "--policy", "zero", "--video", str(tmp_path / "a.mp4")], capsys)
    assert code == 2 and "imageio-ffmpeg" in err


RED = np.array([200, 0, 0])


@pytest.mark.parametrize(("peak", "red"), [(ATTITUDE_TOLERANCE_DEG / 2, False), (ATTITUDE_TOLERANCE_DEG * 2, True)])
def test_the_deviation_history_is_red_only_once_beyond_the_tolerance(peak: float, red: bool) -> None:
    panel = enjoy._panel(200, 1.0, [1e-5, peak, 1e-5], [1.0, 0.5, 0.2], "tool_distance_gain_m")
    assert np.all(panel == RED, axis=-1).any() == red


def test_a_video_cut_short_leaves_no_file(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import imageio.v2 as imageio

    def cut_short(path: Path, *args: object, **kwargs: object) -> None:
        Path(path).write_bytes(b"GIF89a")  # a part of a file, then a Ctrl-C
        raise KeyboardInterrupt

    monkeypatch.setattr(imageio, "mimsave", cut_short)
    with pytest.raises(KeyboardInterrupt):
        record_video(DEPLOY, "zero", tmp_path / "cut.gif", env_kwargs=SHORT, size=(40, 30))
    assert list(tmp_path.iterdir()) == []

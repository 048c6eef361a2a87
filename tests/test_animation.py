"""An episode as a GIF: one frame per shown step, the robot and the moving obstacles moving, a small file."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

from sim import generate_env, run_episode
from sim.animation import animate_episode
from sim.policies import Bug2Policy


def frames(path):
    with Image.open(path) as gif:
        shown = []
        for k in range(gif.n_frames):
            gif.seek(k)
            shown.append(np.asarray(gif.convert("RGB"), dtype=np.int16))
        return shown


@pytest.mark.slow
def test_the_gif_shows_the_episode_frame_by_frame_in_a_few_hundred_kb(tmp_path):
    arena = generate_env(3, level="moving")
    ep = run_episode(Bug2Policy(), arena)
    path = animate_episode(arena, ep.trajectory, tmp_path / "episode.gif", max_frames=30)
    shown = frames(path)
    assert len(shown) == 30
    assert path.stat().st_size < 400_000
    changed = [np.abs(a - b).sum(axis=2) > 0 for a, b in zip(shown, shown[1:])]
    assert all(c.any() for c in changed)  # every frame moves something
    # the robot moved across the picture: the first and last frames differ in many places
    assert (np.abs(shown[0] - shown[-1]).sum(axis=2) > 0).sum() > 200


def test_a_short_episode_has_a_frame_per_step_and_an_empty_one_is_an_error(tmp_path):
    arena = generate_env(3, level="sparse")
    ep = run_episode(Bug2Policy(), arena)
    short = ep.trajectory.iloc[:5]
    assert len(frames(animate_episode(arena, short, tmp_path / "short.gif"))) == 5
    with pytest.raises(ValueError, match="empty"):
        animate_episode(arena, short.iloc[:0], tmp_path / "none.gif")

"""An episode as an animated GIF: the arena, the robot, its sensor cones, its trajectory, the moving obstacles.

The trajectory (``sim.Episode.trajectory``: t, x, y, heading per step) is replayed in the
kinematic world; each frame senses again from the pose it shows, so the cones drawn are the
readings at that pose (without the episode's noise).  matplotlib draws the still picture once and
then, per frame, only what moves over it (blitting: a twelfth of a full redraw); Pillow writes the GIF.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from .arena import Arena
from .kinematic import KinematicWorld
from .plots import plot_episodes
from .robot import KHEPERA3
from .sensors import SensorModel, sensor_model

SHOWN_RANGE_CM = 40.0  # cones are drawn out to at most this (an ultrasonic reading may reach 4 m)


def animate_episode(
    env: Arena,
    trajectory: pd.DataFrame,
    path: str | Path,
    *,
    sensors: SensorModel | None = None,
    max_frames: int = 80,
    fps: int = 8,
    dpi: int = 50,
    title: str = "",
) -> Path:
    """Write the episode as a GIF to ``path`` and return it.

    Parameters
    ----------
    env : the arena the episode ran in.
    trajectory : (T, >= 4) DataFrame with columns t (s), x, y (cm), heading (rad).
    sensors : the sensor model whose cones are drawn (default ``sim.sensor_model()``).
    max_frames : at most this many frames, evenly spaced over the episode (and its last step);
        ``fps`` frames per second; ``dpi`` of a 5-inch-wide figure (80 frames at 50 dpi: about 400 KB,
        under a second).
    """
    from matplotlib import rc_context

    if len(trajectory) == 0:
        raise ValueError("animate_episode: the trajectory is empty")
    with rc_context({"patch.antialiased": False, "lines.antialiased": False}):  # fewer colours: a smaller GIF
        return _animate(env, trajectory, Path(path), sensors or sensor_model(), max_frames, fps, dpi, title)


def _animate(env, trajectory, path, model, max_frames, fps, dpi, title):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.patches import Circle, Wedge
    from PIL import Image

    steps = np.unique(np.linspace(0, len(trajectory) - 1, min(max_frames, len(trajectory))).round().astype(int))
    poses = trajectory[["x", "y", "heading"]].to_numpy(dtype=np.float64)
    times = trajectory["t"].to_numpy(dtype=np.float64)
    world = KinematicWorld([env])
    fig = plot_episodes(env, show_optimal=False)
    fig.set_size_inches(5, 5 * env.height / env.width + 0.4)
    fig.set_dpi(dpi)
    ax = fig.axes[0]
    ax.set_title(title or env.name)
    ax.get_legend().remove()
    radius = KHEPERA3.radius_cm
    half_deg = np.degrees(model.half)
    # opaque, not translucent: few colours, a small GIF; animated: left out of the still picture
    cones = [Wedge((0, 0), radius, 0, 0, color="#bfe6ef", lw=0, animated=True) for _ in model.headings]
    movers = [Circle(m.position(0.0), m.r, color="tab:purple", animated=True) for m in env.moving]
    body = Circle(poses[0, :2], radius, color="tab:red", animated=True)
    for patch in (*cones, *movers, body):
        ax.add_patch(patch)
    (trail,) = ax.plot([], [], color="tab:red", lw=1.5, animated=True)
    (nose,) = ax.plot([], [], color="k", lw=1.5, animated=True)
    moving = [*cones, *movers, trail, body, nose]  # in drawing order: cones under everything

    def pose(k):
        x, y, heading = poses[k]
        world.update_moving(times[k])
        obs, _ = world.observe(poses[k : k + 1], np.zeros(1, dtype=np.int64), model, radius)
        for cone, direction, half, reading in zip(cones, model.headings, half_deg, obs["ranges"][0]):
            centre = np.degrees(heading + direction)
            cone.set_center((x, y))
            cone.set_radius(radius + min(reading, SHOWN_RANGE_CM))
            cone.set_theta1(centre - half)
            cone.set_theta2(centre + half)
        for mover, spec in zip(movers, env.moving):
            mover.set_center(spec.position(times[k]))
        trail.set_data(poses[: k + 1, 0], poses[: k + 1, 1])
        body.set_center((x, y))
        nose.set_data([x, x + radius * np.cos(heading)], [y, y + radius * np.sin(heading)])

    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    still = canvas.copy_from_bbox(fig.bbox)
    shown = []
    for k in steps:
        pose(k)
        canvas.restore_region(still)
        for artist in moving:
            ax.draw_artist(artist)
        shown.append(Image.fromarray(np.asarray(canvas.buffer_rgba())).copy())
    shown[0].save(path, save_all=True, append_images=shown[1:], duration=int(1000 / fps), loop=0)
    return path

"""Figures of arenas and episodes."""

from __future__ import annotations

import numpy as np

from .arena import Arena, ArenaError
from .planner import optimal_path

#: The paper's colours: T1-SFLS green, Fuzzy-WDO red.
PAPER_COLOURS = {"T1-SFLS": "tab:green", "Fuzzy-WDO": "tab:red"}


def box_corners(b) -> np.ndarray:
    """The four corners (4, 2) cm of a `sim.Box`."""
    c, s = np.cos(b.angle), np.sin(b.angle)
    local = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]]) * [b.w / 2, b.h / 2]
    return local @ np.array([[c, s], [-s, c]]) + [b.x, b.y]


def plot_episodes(env: Arena, episodes=(), labels=(), *, colours=(), ax=None, show_optimal: bool = True):
    """Arena, obstacles, moving obstacles' tracks, start, goal, trajectories, optimal path (dashed).

    Parameters
    ----------
    env : Arena
    episodes : sequence of sim.Episode (or DataFrames with x, y columns)
    labels : names for the legend; "T1-SFLS" and "Fuzzy-WDO" get the paper's colours.
    colours : optional matplotlib colours, one per episode (overrides the above).

    Returns
    -------
    matplotlib.figure.Figure
    """
    from matplotlib.figure import Figure
    from matplotlib.patches import Circle as CirclePatch
    from matplotlib.patches import Polygon, Rectangle

    if ax is None:
        fig = Figure(figsize=(6, 6 * env.height / env.width + 0.4))
        fig.subplots_adjust(left=0.12, right=0.97, bottom=0.1, top=0.93)  # fixed: a layout engine doubles the draw
        ax = fig.subplots()
    else:
        fig = ax.figure
    ax.add_patch(Rectangle((0, 0), env.width, env.height, fill=False, lw=2, color="k"))
    for c in env.circles:
        ax.add_patch(CirclePatch((c.x, c.y), c.r, color="0.35"))
    for b in env.boxes:
        ax.add_patch(Polygon(box_corners(b), closed=True, color="0.35"))
    for m in env.moving:
        track = m.path()
        ax.plot(track[:, 0], track[:, 1], ":", color="tab:purple", lw=1)
        ax.add_patch(CirclePatch(m.position(0.0), m.r, color="tab:purple", alpha=0.5))
    if show_optimal:
        try:
            p = optimal_path(env)
            ax.plot(p.points[:, 0], p.points[:, 1], "--", color="k", lw=1, label=f"optimal ({p.length_cm:.0f} cm)")
        except ArenaError:
            pass
    for i, ep in enumerate(episodes):
        traj = getattr(ep, "trajectory", ep)
        label = labels[i] if i < len(labels) else f"episode {i}"
        colour = colours[i] if i < len(colours) else PAPER_COLOURS.get(label)
        ax.plot(traj["x"], traj["y"], color=colour, lw=1.8, label=label)
    sx, sy, sh = env.start
    ax.plot(sx, sy, "ko", ms=6)
    ax.annotate("", (sx + 12 * np.cos(sh), sy + 12 * np.sin(sh)), (sx, sy), arrowprops={"arrowstyle": "->"})
    ax.add_patch(CirclePatch(env.goal[:2], env.goal[2], color="tab:orange", alpha=0.8))
    ax.plot(*env.goal[:2], "*", color="tab:orange", ms=12, label="goal")
    ax.set_xlim(-5, env.width + 5)
    ax.set_ylim(-5, env.height + 5)
    ax.set_aspect("equal")
    ax.set_xlabel("x (cm)")
    ax.set_ylabel("y (cm)")
    ax.set_title(env.name + (f"  ({env.figure})" if env.figure else ""))
    ax.legend(fontsize=8, loc="best")
    return fig

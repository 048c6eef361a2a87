"""A picture of the ceiling: for the first held-out arena of each level, the oracle's space-time plan beside
the path it drives under PyBullet ``khepera_real``.

    python bench/oracle_plans.py   # writes docs/img/oracle_plans.png

Left of each pair, the plan: its path coloured by the time the robot is there, the movers' tracks (grey), and
each mover drawn where it is at the step it comes nearest the robot, with the robot's disc at that step (both
in that step's colour).  Right, the path driven under PyBullet with the ``khepera_real`` profile (its wheels
and motors not quite what the plan assumes), over the first plan (faint); the prints give the replans.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import Circle  # noqa: E402

from sim import KHEPERA3, LEVELS, benchmark_arenas, run_episode  # noqa: E402
from sim.oracle import OraclePolicy, mover_track, plan_route  # noqa: E402
from sim.plots import plot_episodes  # noqa: E402

OUT = Path(__file__).parents[1] / "docs" / "img" / "oracle_plans.png"
DT_S = 0.1


def draw_map(ax, arena) -> None:
    """The static map, the start and the goal."""
    plot_episodes(replace(arena, moving=()), ax=ax, show_optimal=False)
    ax.get_legend().remove()


def plan_panel(ax, arena, plan, cmap) -> None:
    """The plan coloured by time, the movers' tracks and each mover at its closest approach."""
    draw_map(ax, arena)
    times = plan.times_s(DT_S)
    colour = plt.Normalize(0.0, times[-1])
    ax.scatter(plan.poses[:, 0], plan.poses[:, 1], c=times, cmap=cmap, norm=colour, s=2, zorder=3)
    track = mover_track(arena, plan.end_step, DT_S)
    for m, mover in enumerate(arena.moving):
        ax.plot(*np.asarray(mover.waypoints).T, color="0.6", lw=0.8, zorder=1)
        gaps = np.hypot(*(track[: len(plan.poses), m] - plan.poses[:, :2]).T)
        k = int(np.argmin(gaps))
        shade = cmap(colour(times[k]))
        ax.add_patch(Circle(track[k, m], mover.r, facecolor=shade, edgecolor="k", lw=0.5, alpha=0.8, zorder=4))
        ax.add_patch(Circle(plan.poses[k, :2], KHEPERA3.radius_cm, fill=False, edgecolor=shade, lw=1.0, zorder=4))


def main() -> None:
    cmap = plt.get_cmap("viridis")
    fig, axes = plt.subplots(4, 4, figsize=(18, 15))
    for n, level in enumerate(LEVELS):
        arena = benchmark_arenas(level, 1)[0]
        plan = plan_route(arena, dt_s=DT_S)
        policy = OraclePolicy(arena, DT_S)
        episode = run_episode(policy, arena, backend="pybullet", profile="khepera_real", dt_s=DT_S)
        left, right = axes.flat[2 * n], axes.flat[2 * n + 1]
        plan_panel(left, arena, plan, cmap)
        seconds = plan.times_s(DT_S)[-1]
        left.set_title(f"{level}: plan, {seconds:.0f} s on the {plan.tier.cell_cm:g} cm lattice", fontsize=9)
        draw_map(right, arena)
        right.plot(plan.poses[:, 0], plan.poses[:, 1], color="0.75", lw=2)
        traj = episode.trajectory
        right.plot(traj["x"], traj["y"], color="k", lw=0.9)
        outcome = "reached" if episode.metrics["reached"] else "failed"
        right.set_title(f"driven, PyBullet: {outcome}, {policy.plans - 1} replans", fontsize=9)
        print(f"{level}: {arena.name}, plan {seconds:.1f} s, driven {outcome}, replans {policy.plans - 1}")
    for ax in axes.flat:
        ax.set_aspect("equal")
        ax.tick_params(labelsize=7)
    fig.colorbar(plt.cm.ScalarMappable(cmap=cmap), ax=axes, shrink=0.4, label="share of the plan's time")
    OUT.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(OUT, dpi=80, bbox_inches="tight")
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()

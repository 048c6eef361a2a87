"""The harder levels' generators: what their 200 held-out arenas hold, and a picture of one of each.

    python bench/levels.py

Prints, per level (``narrow``, ``office``, ``crowd``), over its held-out arenas: the size, the boxes,
circles and movers, the optimal path against the straight line, for ``narrow`` the widest passage in
robot diameters (``sim.narrow.arena_passage_cm``: on its boxes at 0.5 cm), for ``crowd`` the movers'
speeds, and the time to draw them.  The figure ``docs/img/hard_levels.png`` is the first held-out arena
of each with the shipped fusion navigator's path (kinematic, ``groups`` sensing) and the planner's
optimum.
"""

from __future__ import annotations

import math
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from pipeline.controllers import SHIPPED_DIR, FusionController  # noqa: E402
from sim import KHEPERA3, benchmark_arenas, optimal_path, run_episode  # noqa: E402
from sim.benchmark import OUTCOMES  # noqa: E402
from sim.narrow import arena_passage_cm  # noqa: E402
from sim.plots import plot_episodes  # noqa: E402
from sim.policies import FusionPolicy  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
LEVELS = ("narrow", "office", "crowd")


def spread(values) -> str:
    return f"{np.min(values):.2f} / {np.median(values):.2f} / {np.max(values):.2f}"


def describe(level: str) -> None:
    start = time.perf_counter()
    arenas = benchmark_arenas(level)
    drawn = time.perf_counter() - start
    ratio = [optimal_path(a).length_cm / math.dist(a.start[:2], a.goal[:2]) for a in arenas]
    sizes = f"{spread([a.width for a in arenas])} x {spread([a.height for a in arenas])} cm"
    print(f"{level}: {len(arenas)} arenas of {sizes}, drawn in {drawn:.1f} s")
    print(f"  boxes min / median / max {spread([len(a.boxes) for a in arenas])}")
    print(f"  circles {spread([len(a.circles) for a in arenas])}, movers {spread([len(a.moving) for a in arenas])}")
    print(f"  optimal path / straight line {spread(ratio)}")
    if level == "narrow":
        passages = [arena_passage_cm(a) / (2 * KHEPERA3.radius_cm) for a in arenas]
        print(f"  widest passage in robot diameters {spread(passages)}")
    if level == "crowd":
        print(f"  mover speed cm/s {spread([m.speed for a in arenas for m in a.moving])}")


def main() -> None:
    for level in LEVELS:
        describe(level)
    shipped = FusionController.theta_from_file(SHIPPED_DIR / "fusion_wdo.yaml")
    fig, axes = plt.subplots(1, 3, figsize=(16, 5.2), gridspec_kw={"width_ratios": [1.6, 1, 1]})
    for level, ax in zip(LEVELS, axes):
        arena = benchmark_arenas(level, 1)[0]
        episode = run_episode(FusionPolicy(shipped), arena)
        plot_episodes(arena, [episode], ["fusion_wdo"], ax=ax)
        how = next(k for k in OUTCOMES if episode.metrics[k])
        ax.set_title(f"{level}: {arena.name}, {how}")
    fig.tight_layout()
    out = ROOT / "docs" / "img" / "hard_levels.png"
    fig.savefig(out, dpi=80)
    print(f"wrote {out.relative_to(ROOT)}")


if __name__ == "__main__":
    main()

"""The shipped floor and the fusion navigator's paths across it: ``docs/img/floor_1.png``.

    python bench/floor_figure.py

Drives the shipped ``fusion_wdo`` (kinematic, ``groups`` sensors) over the 20 start / goal pairs of
``conf/maps/floor_1/`` and draws them on the map as RViz shows it (free white, occupied black, unknown
grey): a reached pair's path green, any other red; each pair's start a dot, its goal a star.  Prints
each pair's outcome.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from PIL import Image  # noqa: E402

from pipeline.controllers import SHIPPED_DIR, FusionController  # noqa: E402
from sim import load_env, run_episode  # noqa: E402
from sim.policies import FusionPolicy  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    shipped = FusionController.theta_from_file(SHIPPED_DIR / "fusion_wdo.yaml")
    image = np.asarray(Image.open(ROOT / "conf" / "maps" / "floor_1.pgm"))
    fig, ax = plt.subplots(figsize=(12, 8.4))
    pairs = sorted((ROOT / "conf" / "maps" / "floor_1").glob("pair_*.yaml"))
    arena = None
    for path in pairs:
        arena = load_env(path, check_reachable=False)
        episode = run_episode(FusionPolicy(shipped), arena)
        m = episode.metrics
        reached = bool(m["reached"])
        outcome = f"reached {reached}, collided {bool(m['collided'])}"
        print(f"{path.stem}: {outcome}, {m['time_s']:.0f} s, SPL {m['spl']:.2f}")
        xy = episode.trajectory[["x", "y"]].to_numpy()
        ax.plot(xy[:, 0], xy[:, 1], color="tab:green" if reached else "tab:red", lw=1.2, alpha=0.8)
        ax.plot(*arena.start[:2], "o", color="k", ms=4)
        ax.plot(*arena.goal[:2], "*", color="tab:orange", ms=9)
    ax.imshow(image, cmap="gray", vmin=0, vmax=255, extent=(0, arena.width, 0, arena.height), zorder=-1)
    ax.set_title(f"floor_1 (sim.floor, {image.shape[1]} x {image.shape[0]} cells of 5 cm): fusion_wdo on its 20 pairs")
    ax.set_xlabel("x (cm)")
    ax.set_ylabel("y (cm)")
    fig.tight_layout()
    out = ROOT / "docs" / "img" / "floor_1.png"
    fig.savefig(out, dpi=70)
    print(f"wrote {out.relative_to(ROOT)}")


if __name__ == "__main__":
    main()

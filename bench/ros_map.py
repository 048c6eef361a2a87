"""A lab arena as a ROS map and back: ``conf/env/office_1.yaml`` written as a ``map_server`` pair
(``sim.maps.export_arena``, as ``task=export_map`` writes it), read back as an occupancy-grid arena, and the
shipped fusion navigator on both, on this machine.

    python bench/ros_map.py [CELL_CM]

CELL_CM is the map's cell (default 2 cm; it must be narrower than the office's 3 cm walls).  Prints the
grid, the boxes its blocked cells become, the optimal paths and each episode; draws ``docs/img/ros_map.png``:
the map's image as RViz shows it, and the navigator's path on the map arena.
"""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from PIL import Image  # noqa: E402

from pipeline.controllers import SHIPPED_DIR, FusionController  # noqa: E402
from sim import load_env, run_episode  # noqa: E402
from sim.maps import export_arena, read_ros_map  # noqa: E402
from sim.planner import optimal_path  # noqa: E402
from sim.plots import plot_episodes  # noqa: E402
from sim.policies import FusionPolicy  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def main(cell_cm: float) -> None:
    shapes = load_env(ROOT / "conf" / "env" / "office_1.yaml")
    folder = Path(tempfile.mkdtemp(prefix="ros-map-"))
    start = time.perf_counter()
    map_path, arena_path = export_arena(shapes, folder, cell_cm)
    grid = read_ros_map(map_path)
    on_map = load_env(arena_path)
    took = time.perf_counter() - start
    rows, columns = grid.cells.shape
    print(f"{map_path.name}: {columns} x {rows} cells of {cell_cm:g} cm, {len(on_map.boxes)} boxes ({took:.1f} s)")
    shipped = FusionController.theta_from_file(SHIPPED_DIR / "fusion_wdo.yaml")
    episodes = []
    for label, arena in (("shapes", shapes), ("ROS map", on_map)):
        optimum = optimal_path(arena).length_cm
        episode = run_episode(FusionPolicy(shipped), arena)
        m = episode.metrics
        print(
            f"  {label:8s} optimum {optimum:6.1f} cm; fusion_wdo reached {bool(m['reached'])}, "
            f"collided {bool(m['collided'])}, path {m['path_length_cm']:.1f} cm in {m['time_s']:.1f} s"
        )
        episodes.append(episode)
    fig, (left, right) = plt.subplots(1, 2, figsize=(11, 5.4))
    left.imshow(Image.open(folder / f"{shapes.name}.pgm"), cmap="gray", vmin=0, vmax=255)
    left.set_title(f"{map_path.name} ({columns} x {rows} cells of {cell_cm:g} cm)")
    left.set_axis_off()
    plot_episodes(on_map, episodes[1:], ["fusion_wdo"], ax=right)
    right.set_title("the arena read back from the map")
    fig.tight_layout()
    out = ROOT / "docs" / "img" / "ros_map.png"
    fig.savefig(out, dpi=80)
    print(f"wrote {out.relative_to(ROOT)}")


if __name__ == "__main__":
    main(float(sys.argv[1]) if len(sys.argv) > 1 else 2.0)

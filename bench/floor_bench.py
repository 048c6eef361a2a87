"""Building floors as maps: what loading, planning, sensing and physics cost on them, this machine.

    python bench/floor_bench.py

Two SLAM-like floors from ``sim.floor.generate_floor`` at 5 cm: the shipped ``floor_1`` (24 m x 16 m,
480 x 320 cells) and one of 50 m x 50 m (1000 x 1000 cells).  For each:

- preparing: the ROS map read into an arena (boxes), packed for the kernels with its box hierarchy, and
  built in PyBullet;
- planning: ``sim.planner.optimal_path`` for a first start / goal pair (the free-cell grid computed) and
  a second (the grid reused), and the expert's plan, their kernels compiled before; the oracle's plan
  for the second pair (``sim.oracle.plan_route``, the map static);
- sensing: the compiled open loop (exact cones, 100 robots in free space, 1 thread) beside the bench
  arena of ``bench/sim_bench.py``, same run;
- physics: PyBullet's real-time factor beside the bench arena's;
- the process's peak memory after each floor.
"""

from __future__ import annotations

import os
import resource
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))

from sim_bench import bench_arena, compiled_steps_per_second, drop_stale_caches, real_time_factor  # noqa: E402

from sim import KHEPERA3  # noqa: E402
from sim.floor import floor_scenarios, generate_floor  # noqa: E402
from sim.kinematic import KinematicWorld  # noqa: E402
from sim.loading import load_env  # noqa: E402
from sim.maps import FREE, write_ros_map  # noqa: E402


def timed(work):
    start = time.perf_counter()
    result = work()
    return result, time.perf_counter() - start


def floor_arena(folder: Path, name: str, width_m: float, height_m: float, pair_seed: int):
    """A generated floor written as a ROS map with an arena file naming it; (arena file, grid, pairs)."""
    grid = generate_floor(np.random.default_rng(1), width_m, height_m)
    write_ros_map(grid, folder / f"{name}.yaml")
    pairs = floor_scenarios(grid, np.random.default_rng(pair_seed), 2, min_apart_m=8.0, clear_m=0.3)
    files = []
    for k, (sx, sy, heading, gx, gy) in enumerate(pairs):
        path = folder / f"{name}_{k}.yaml"
        path.write_text(
            f"name: {name}\nmap: {name}.yaml\nstart: {{frame: map, x_m: {sx}, y_m: {sy}, heading_deg: {heading}}}\n"
            f"goal: {{frame: map, x_m: {gx}, y_m: {gy}}}\nmax_time_s: 600\n"
        )
        files.append(path)
    return files, grid


def measure(folder: Path, name: str, width_m: float, height_m: float, shapes_rate: float, shapes_rtf: float):
    from sim.oracle import plan_route
    from sim.physics import PhysicsWorld
    from sim.planner import optimal_path
    from sim.policies.expert import ExpertPolicy

    files, grid = floor_arena(folder, name, width_m, height_m, pair_seed=2)
    arena, load_s = timed(lambda: load_env(files[0], check_reachable=False))
    _, pack_s = timed(lambda: KinematicWorld([arena]))
    physics, physics_s = timed(lambda: PhysicsWorld(arena))
    physics.close()
    first, first_s = timed(lambda: optimal_path(arena))
    second_arena = load_env(files[1], check_reachable=False)
    _, second_s = timed(lambda: optimal_path(second_arena))
    _, expert_s = timed(lambda: ExpertPolicy(second_arena))
    _, oracle_s = timed(lambda: plan_route(second_arena))
    rows, columns = np.nonzero(grid.cells == FREE)
    free_xy = np.column_stack([columns + 0.5, rows + 0.5]) * grid.cell_cm
    rate = compiled_steps_per_second(100, 200, "cones", 1, arena, free_xy)
    rtf = real_time_factor(arena, start=arena.start, repeats=3)
    peak_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(
        f"{name:>9s} {grid.cells.shape[1]:5d} x {grid.cells.shape[0]:<5d} {len(arena.boxes):6d} "
        f"{load_s:6.2f} {pack_s:6.2f} {physics_s:7.2f} {first_s:7.2f} {second_s:7.2f} {expert_s:7.2f} {oracle_s:7.1f} "
        f"{rate:10,.0f} {rate / shapes_rate:6.1%} {rtf:6.1f} {rtf / shapes_rtf:6.2f} {peak_mb:7.0f}"
    )
    print(f"{'':>9s} first plan {first.length_cm:.0f} cm over {len(first.points)} points")


def warm_up(shapes) -> None:
    """Compile the grid planner's, the expert's and the oracle's kernels, so the figures are of planning."""
    from dataclasses import replace

    from sim.grid_planner import clearance_grid
    from sim.oracle import plan_route
    from sim.planner import grid_path

    grid_path(shapes, KHEPERA3.radius_cm)
    clearance_grid(KinematicWorld([shapes]).packed, np.arange(3.0), np.arange(3.0))
    plan_route(replace(shapes, moving=()))


def main():
    shapes = bench_arena()
    warm_up(shapes)
    shapes_rate = compiled_steps_per_second(100, 200, "cones", 1)
    shapes_rtf = real_time_factor(shapes, repeats=3)
    print(f"bench arena: open loop {shapes_rate:,.0f} robot-steps/s, PyBullet real-time factor {shapes_rtf:.1f}")
    print(
        f"{'floor':>9s} {'cells':>13s} {'boxes':>6s} {'load s':>6s} {'pack s':>6s} {'pybullet':>7s} "
        f"{'plan s':>7s} {'again':>7s} {'expert':>7s} {'oracle':>7s} {'steps/s':>10s} {'shapes':>6s} "
        f"{'RTF':>6s} {'shapes':>6s} {'peak MB':>7s}"
    )
    with tempfile.TemporaryDirectory() as folder:
        measure(Path(folder), "floor_1", 24.0, 16.0, shapes_rate, shapes_rtf)
        measure(Path(folder), "floor_50m", 50.0, 50.0, shapes_rate, shapes_rtf)


if __name__ == "__main__":
    os.environ.setdefault("NUMBA_NUM_THREADS", "2")
    drop_stale_caches()
    main()

"""Arenas larger than the default map: the map covers the arena (MAX_CELLS cells a side at most), the office
arenas in conf/env are their generator's draws, and the shipped navigator crosses them."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import yaml
from conftest import Recorded

from sim import generate_office, load_env, optimal_path, parse_arena, rollout, run_episode
from sim.generate import office_file
from sim.policies import FusionPolicy
from sim.policies.fusion import fusion_layout, memory_layout, state_of
from sim.policies.mapping import CELL_CM, MAX_CELLS, grid_view, map_frame

ROOT = Path(__file__).resolve().parents[1]
OFFICES = (1, 2, 3)
HALL = parse_arena(
    {
        "name": "hall",
        "arena": {"width": 1000, "height": 1000},
        "start": {"x": 100, "y": 500, "heading_deg": 0},
        "goal": {"x": 900, "y": 500},
        "obstacles": [  # a cup 5.5 m from the start, opening toward it
            {"type": "wall", "from": [650, 300], "to": [650, 700], "thickness": 3},
            {"type": "wall", "from": [650, 300], "to": [500, 300], "thickness": 3},
            {"type": "wall", "from": [650, 700], "to": [500, 700], "thickness": 3},
        ],
        "max_time_s": 300,
    }
)


def shipped_theta():
    values = yaml.safe_load((ROOT / "presets" / "fusion_wdo.yaml").read_text())
    return np.array([values[name] for name in fusion_layout()[0]])


@pytest.mark.parametrize("size", [(250, 250), (600, 600), (1000, 1000), (800, 300), (330, 200), (5000, 5000)])
def test_the_map_covers_the_arena_with_cells_of_5_cm_up_to_8_5_m(size):
    width, height = size
    x0, y0, cell_cm, cells = map_frame(width, height)
    if max(size) <= 320:
        assert np.isnan(x0) and (cell_cm, cells) == (CELL_CM, 64)  # centred between start and goal
        return
    assert cells <= MAX_CELLS and cells % 2 == 0
    assert cell_cm == (CELL_CM if max(size) <= MAX_CELLS * CELL_CM else pytest.approx(max(size) / MAX_CELLS))
    assert x0 <= 0.0 and y0 <= 0.0
    assert x0 + cells * cell_cm >= width - 1e-9 and y0 + cells * cell_cm >= height - 1e-9


@pytest.mark.parametrize("side_cm", [1000, 2000, 60000])
def test_400_robots_on_a_floor_need_at_most_256_mb_however_large_it_is(side_cm):
    floor = replace(HALL, width=float(side_cm), height=float(side_cm))
    bound = FusionPolicy().for_arenas([floor], np.zeros(400, dtype=np.int64))
    assert bound.params.map_frames.shape == (400, 4)
    assert 400 * bound.memory_size * 8 <= 256e6
    assert FusionPolicy().memory_size < bound.memory_size  # a small arena's rows stay small


def test_the_robot_maps_and_crosses_a_10_m_hall_round_a_cup():
    bound = FusionPolicy(shipped_theta()).for_arenas([HALL], [0])
    recorded = Recorded(bound)
    episode = run_episode(recorded, HALL)
    assert episode.metrics["reached"] == 1
    row = recorded.rows[-1]
    _, map_at = memory_layout(bound.params.fuzzy, len(bound.params.ranging.cos_h))
    grid = grid_view(row[map_at:])
    assert grid.head["x0"] == pytest.approx(0.0, abs=1e-9) and grid.head["y0"] == pytest.approx(0.0, abs=1e-9)
    assert (grid.head["cells"], grid.head["cell_cm"]) == (MAX_CELLS, pytest.approx(1000.0 / MAX_CELLS))
    occupied = np.flatnonzero(grid.evidence >= 2.0)
    x = grid.head["x0"] + (occupied // MAX_CELLS + 0.5) * grid.head["cell_cm"]
    assert (np.abs(x - 650.0) < 10.0).sum() > 10  # the cup's bottom, 5.5 m out, is on the map
    assert state_of(row)["seen_mover"] == 0.0 and grid.head["forget_at"] == np.inf  # static: nothing forgotten


@pytest.mark.parametrize("seed", OFFICES)
def test_each_office_file_is_its_generators_draw(seed):
    text = (ROOT / "conf" / "env" / f"office_{seed}.yaml").read_text()
    assert text == office_file(seed)


@pytest.mark.slow
def test_the_shipped_navigator_reaches_the_goal_of_every_office_file():
    arenas = [load_env(str(ROOT / "conf" / "env" / f"office_{seed}.yaml")) for seed in OFFICES]
    table = rollout(FusionPolicy(shipped_theta()), arenas, np.arange(len(arenas)))
    assert table.outcome.eq("reached").all(), table[["arena", "outcome"]]


def test_an_office_is_solvable_with_start_and_goal_in_opposite_corner_rooms():
    for seed in range(4):
        office = generate_office(seed)
        assert office == generate_office(seed)
        (sx, sy, _), (gx, gy, _) = office.start, office.goal
        assert abs(sx - gx) > 250.0 and abs(sy - gy) > 250.0
        assert optimal_path(office).length_cm > np.hypot(sx - gx, sy - gy)  # walls in the way

"""Occupancy-grid arenas (sim.maps): ROS map_server maps read and written, MovingAI grids read, each as
the boxes of an arena; bad map files fail in one line naming the file, the key and the fault."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import yaml
from PIL import Image
from test_pipeline import pipeline, runs

from pipeline.arenas import CONF_DIR
from pipeline.errors import ConfigError
from sim import ArenaError, generate_suite, load_env, run_episode
from sim.maps import (
    FREE,
    OCCUPIED,
    UNKNOWN,
    OccupancyGrid,
    export_arena,
    grid_boxes,
    rasterize,
    read_movingai,
    read_ros_map,
    write_ros_map,
)
from sim.planner import optimal_path
from sim.policies import ExpertPolicy

# a 60 x 40 room (top row first, as an image holds it): walls round it, a pillar, an unknown patch at the top
SHADES = np.full((40, 60), 254, np.uint8)
SHADES[0, :] = SHADES[-1, :] = SHADES[:, 0] = SHADES[:, -1] = 0
SHADES[10:30, 28:32] = 0
SHADES[1:4, 2:10] = 205
EXPECTED = np.full((40, 60), FREE, np.int8)  # the classes, bottom row first
EXPECTED[np.flipud(SHADES) == 0] = OCCUPIED
EXPECTED[np.flipud(SHADES) == 205] = UNKNOWN


def ros_map(folder: Path, image: np.ndarray, suffix=".pgm", image_mode="L", **keys) -> Path:
    Image.fromarray(image, image_mode).save(folder / f"room{suffix}")
    meta = {"image": f"room{suffix}", "resolution": 0.05, "origin": [-1.0, 2.0, 0.0], "negate": 0} | keys
    (folder / "room.yaml").write_text(yaml.safe_dump(meta))
    return folder / "room.yaml"


def arena_file(folder: Path, **changes) -> Path:
    data = {
        "name": "room",
        "map": "room.yaml",
        "start": {"frame": "map", "x_m": -0.6, "y_m": 3.0, "heading_deg": 0},
        "goal": {"frame": "map", "x_m": 1.6, "y_m": 3.0, "radius_m": 0.05},
    } | changes
    (folder / "arena.yaml").write_text(yaml.safe_dump(data))
    return folder / "arena.yaml"


@pytest.mark.parametrize("suffix", [".pgm", ".png"])
def test_a_ros_map_reads_with_the_top_row_as_the_largest_y_and_its_origin(tmp_path, suffix):
    grid = read_ros_map(ros_map(tmp_path, SHADES, suffix))
    assert np.array_equal(grid.cells, EXPECTED) and grid.resolution_m == 0.05 and grid.origin_m == (-1.0, 2.0, 0.0)
    assert grid.size_cm == pytest.approx((300.0, 200.0)) and grid.to_arena_cm(-0.6, 3.0) == pytest.approx((40, 100))


def test_negate_reverses_white_and_black(tmp_path):
    negated = read_ros_map(ros_map(tmp_path, 255 - SHADES, negate=1)).cells
    assert np.array_equal(negated[EXPECTED != UNKNOWN], EXPECTED[EXPECTED != UNKNOWN])
    assert np.array_equal(read_ros_map(ros_map(tmp_path, SHADES, negate=1)).cells == FREE, EXPECTED == OCCUPIED)


def test_colour_is_averaged_and_each_mode_classes_by_its_rule(tmp_path):
    rgb = np.stack([SHADES] * 3, axis=-1)
    assert np.array_equal(read_ros_map(ros_map(tmp_path, rgb, ".png", "RGB")).cells, EXPECTED)
    rgba = np.dstack([rgb, np.full(SHADES.shape, 255, np.uint8)])
    rgba[20, 5, 3] = 100  # a transparent pixel: unknown in scale mode only
    scale = read_ros_map(ros_map(tmp_path, rgba, ".png", "RGBA", mode="scale")).cells
    trinary = read_ros_map(ros_map(tmp_path, rgba, ".png", "RGBA", mode="trinary")).cells
    assert scale[19, 5] == UNKNOWN and trinary[19, 5] == FREE
    raw = np.zeros((2, 3), np.uint8) + np.array([[0, 30, 100], [101, 255, 10]], np.uint8)
    cells = read_ros_map(ros_map(tmp_path, raw, mode="raw")).cells  # percent; 101 and above unknown
    assert cells.tolist() == [[UNKNOWN, UNKNOWN, FREE], [FREE, UNKNOWN, OCCUPIED]]


def test_a_written_map_reads_back_the_same_and_opens_as_the_same_arena(tmp_path):
    grid = OccupancyGrid(EXPECTED, 0.05, (-1.0, 2.0, 0.0))
    again = read_ros_map(write_ros_map(grid, tmp_path / "copy" / "room.yaml"))
    assert np.array_equal(again.cells, grid.cells) and again.origin_m == grid.origin_m
    assert Image.open(tmp_path / "copy" / "room.pgm").mode == "L"
    first = optimal_path(load_env(arena_file(tmp_path, map="copy/room.yaml")))
    ros_map(tmp_path, SHADES)
    second = optimal_path(load_env(arena_file(tmp_path)))
    assert first.length_cm == second.length_cm


def test_the_grid_becomes_few_boxes_that_cover_exactly_its_blocked_cells():
    boxes = grid_boxes(OccupancyGrid(EXPECTED, 0.05))
    assert len(boxes) == 6  # four walls, the pillar, the unknown patch
    covered = np.zeros(EXPECTED.shape, bool)
    for b in boxes:
        x0, y0 = round((b.x - b.w / 2) / 5), round((b.y - b.h / 2) / 5)
        covered[y0 : y0 + round(b.h / 5), x0 : x0 + round(b.w / 5)] = True
    assert np.array_equal(covered, EXPECTED != FREE)
    assert len(grid_boxes(OccupancyGrid(EXPECTED, 0.05), unknown_is_obstacle=False)) == 5


def test_an_arena_on_a_ros_map_drives_start_and_goal_given_in_the_maps_frame(tmp_path):
    ros_map(tmp_path, SHADES)
    arena = load_env(arena_file(tmp_path))
    assert (arena.width, arena.height) == (300.0, 200.0)
    assert arena.start == pytest.approx((40.0, 100.0, 0.0)) and arena.goal == pytest.approx((260.0, 100.0, 5.0))
    ep = run_episode(ExpertPolicy(arena), arena)
    assert ep.metrics["reached"] == 1 and ep.metrics["collided"] == 0
    assert ep.trajectory.x.between(130, 170).any()  # round the pillar, which stands across the straight line


def test_a_movingai_map_reads_top_row_first_with_its_terrain(tmp_path):
    rows = ["@@@@@@", "@..T.@", "@.S.W@", "@G...@", "@@@@@@"]
    (tmp_path / "small.map").write_text("type octile\nheight 5\nwidth 6\nmap\n" + "\n".join(rows) + "\n")
    grid = read_movingai(tmp_path / "small.map", cell_cm=20.0)
    assert grid.cells.shape == (5, 6) and grid.resolution_m == 0.2
    assert grid.cells[3, 3] == OCCUPIED and grid.cells[2, 4] == OCCUPIED  # T and W; row 1 of the file is y = 3
    assert grid.cells[2, 2] == FREE and grid.cells[1, 1] == FREE  # S and G
    arena = load_env(
        {
            "name": "small",
            "map": str(tmp_path / "small.map"),
            "cell_cm": 20.0,
            "start": {"x": 30, "y": 30},
            "goal": {"x": 90, "y": 70},
        },
        check_reachable=False,
    )
    assert (arena.width, arena.height) == (120.0, 100.0)


BAD = [
    ({"image": "nowhere.pgm"}, {}, "room.yaml: image: no such file"),
    (
        {"occupied_thresh": 0.1, "free_thresh": 0.5},
        {},
        "room.yaml: free_thresh: must satisfy 0 <= free_thresh < occupied",
    ),
    ({"mode": "fancy"}, {}, r"room.yaml: mode: must be one of \['trinary', 'scale', 'raw'\], got 'fancy'"),
    ({"resolution": float("nan")}, {}, "room.yaml: resolution: expected a finite number"),
    ({"origin": [0, 0]}, {}, r"room.yaml: origin: expected \[x, y, yaw\]"),
    ({"colour": 1}, {}, "room.yaml: colour: not a map_server key"),
    ({}, {"start": {"frame": "map", "x_m": 0.5, "y_m": 3.0}}, r"arena.yaml: start \(150, 100\) is inside"),
    ({}, {"map_unknown": "maybe"}, "arena.yaml: map_unknown: must be 'obstacle' or 'free'"),
    ({}, {"goal": {"frame": "map", "x_m": 1.6}}, "arena.yaml: goal: in the map's frame it takes"),
]


@pytest.mark.parametrize("map_keys, arena_keys, message", BAD)
def test_a_bad_map_fails_in_one_line_naming_the_file_the_key_and_the_fault(tmp_path, map_keys, arena_keys, message):
    path = ros_map(tmp_path, SHADES)
    meta = yaml.safe_load(path.read_text()) | map_keys
    path.write_text(yaml.safe_dump(meta))
    with pytest.raises(ArenaError, match=message) as error:
        load_env(arena_file(tmp_path, **arena_keys))
    assert "\n" not in str(error.value)


def test_a_movingai_map_whose_size_does_not_match_its_header_fails(tmp_path):
    (tmp_path / "bad.map").write_text("type octile\nheight 3\nwidth 4\nmap\n....\n...\n....\n")
    with pytest.raises(ArenaError, match=r"bad.map: map: expected 3 rows of 4 cells"):
        read_movingai(tmp_path / "bad.map", 10.0)
    (tmp_path / "odd.map").write_text("type octile\nheight 1\nwidth 2\nmap\n.X\n")
    with pytest.raises(ArenaError, match=r"odd.map: map: unknown terrain \['X'\]"):
        read_movingai(tmp_path / "odd.map", 10.0)


@pytest.mark.parametrize("level", ["dense", "cluttered"])
def test_an_arena_exported_as_a_map_and_read_back_has_the_same_optimal_path_within_one_cell(tmp_path, level):
    import shapely

    for i, arena in enumerate(generate_suite(level, 6, seed=5)):
        _, arena_path = export_arena(arena, tmp_path / str(i), cell_cm=1.0)
        again = load_env(arena_path)
        assert (again.width, again.height) == (arena.width, arena.height)
        assert again.start == pytest.approx(arena.start) and again.goal == pytest.approx(arena.goal)
        shapes, cells = optimal_path(arena), optimal_path(again)
        apart = shapely.LineString(shapes.points).hausdorff_distance(shapely.LineString(cells.points))
        assert apart <= 1.0 and abs(cells.length_cm - shapes.length_cm) <= 1.0, (i, apart)


def test_a_wall_thinner_than_a_cell_cannot_be_rasterized(tmp_path):
    arena = load_env(
        {
            "name": "thin",
            "arena": {"width": 100, "height": 100},
            "start": {"x": 20, "y": 50},
            "goal": {"x": 80, "y": 50},
            "obstacles": [{"type": "wall", "from": [50, 0], "to": [50, 30], "thickness": 2}],
        }
    )
    cells = rasterize(arena, 1.0).cells  # the wall's box: x 49-51, y 0-30
    assert cells[:30, 49:51].all() and cells.sum() == 60
    with pytest.raises(ValueError, match=r"cell_cm must be > 0 and below the thinnest obstacle \(2 cm\)"):
        rasterize(arena, 2.0)  # its centres at 49 and 51 would lie on the wall's faces, outside it


@pytest.mark.slow
def test_task_export_map_writes_a_map_and_an_arena_file_that_drive_as_a_suite_until_the_map_is_bad(tmp_path):
    out = tmp_path / "exported"
    done = pipeline(tmp_path, "task=export_map", "env=walls", f"export.out={out}", store=False)
    assert done.returncode == 0, done.stderr[-2000:]
    assert sorted(p.name for p in out.iterdir()) == ["walls.pgm", "walls.yaml", "walls_arena.yaml"]
    assert read_ros_map(out / "walls.yaml").cells.shape == (250, 265)
    suite = ["task=suite", f"suite.dir={out}", "controller=fusion_wdo", "sim=kinematic"]  # the map file left out
    assert pipeline(tmp_path, *suite).returncode == 0
    (run,) = runs(f"sqlite:///{tmp_path / 'mlflow.db'}")
    assert run.info.status == "FINISHED" and run.data.metrics["arenas"] == 1 and run.data.metrics["reached_rate"] == 1
    bad = pipeline(tmp_path, "task=export_map", "env=walls", f"export.out={out}", "export.cell_cm=5", store=False)
    assert bad.returncode == 2 and bad.stderr.strip().splitlines()[-1].startswith("error: export.cell_cm must be")
    (out / "walls.pgm").unlink()
    failed = pipeline(tmp_path / "again", *suite)
    assert failed.returncode == 2 and "walls.yaml: image: no such file" in failed.stderr
    assert "Traceback" not in failed.stderr and runs(f"sqlite:///{tmp_path / 'again' / 'mlflow.db'}") == []


ROOM = ["@@@@@@@@@@@@", "@..........@", "@....@@....@", "@....@@....@", "@....@@....@", "@..........@", "@@@@@@@@@@@@"]


def movingai_files(folder: Path, scenarios=((1, 3, 10, 3), (2, 1, 9, 5), (10, 5, 1, 1))) -> Path:
    (folder / "room.map").write_text("type octile\nheight 7\nwidth 12\nmap\n" + "\n".join(ROOM) + "\n")
    lines = ["version 1"] + [f"0\troom.map\t12\t7\t{sx}\t{sy}\t{gx}\t{gy}\t9.0" for sx, sy, gx, gy in scenarios]
    (folder / "room.map.scen").write_text("\n".join(lines) + "\n")
    return folder / "room.map.scen"


def test_a_movingai_scenario_file_is_a_suite_of_its_start_goal_pairs_on_its_map(tmp_path):
    from sim.loading import movingai_suite

    arenas = movingai_suite(movingai_files(tmp_path), cell_cm=20.0)
    assert [a.name for a in arenas] == ["room_0", "room_1", "room_2"] and (arenas[0].width, arenas[0].height) == (
        240,
        140,
    )
    assert arenas[0].start[:2] == (30.0, 70.0) and arenas[0].goal[:2] == (210.0, 70.0)  # row 3 of 7 from the top
    assert arenas[0].start[2] == 0.0 and len(movingai_suite(tmp_path / "room.map.scen", 20.0, count=2)) == 2
    for arena in arenas:
        ep = run_episode(ExpertPolicy(arena), arena)
        assert ep.metrics["reached"] == 1 and ep.metrics["collided"] == 0, arena.name
    (tmp_path / "bad.scen").write_text("version 1\n0\troom.map\t12\t7\t1\t3\t10\n")
    with pytest.raises(ArenaError, match=r"bad.scen: line 2: expected 9 fields"):
        movingai_suite(tmp_path / "bad.scen", 20.0)


@pytest.mark.slow
def test_task_suite_drives_a_movingai_scenario_file(tmp_path):
    scen = movingai_files(tmp_path)
    done = pipeline(
        tmp_path, "task=suite", f"suite.scen={scen}", "suite.cell_cm=20", "controller=expert", "sim=kinematic"
    )
    assert done.returncode == 0, done.stderr[-2000:]
    (run,) = runs(f"sqlite:///{tmp_path / 'mlflow.db'}")
    assert run.data.tags["suite_level"] == "scen" and run.data.metrics["arenas"] == 3
    assert run.data.metrics["reached_rate"] == 1.0


def test_the_shipped_map_arena_is_what_its_export_command_writes_and_drives_as_env(tmp_path):
    from test_configs import composed

    from pipeline.arenas import CONF_DIR, job_arena
    from pipeline.config import load

    office = load_env(CONF_DIR / "env" / "office_1.yaml")
    export_arena(office, tmp_path, cell_cm=2.0)  # what task=export_map writes (the command in the env file)
    for name in ("office_1.yaml", "office_1.pgm", "office_1_arena.yaml"):
        assert (tmp_path / name).read_bytes() == (CONF_DIR / "maps" / name).read_bytes(), name
    exported = yaml.safe_load((tmp_path / "office_1_arena.yaml").read_text())
    shipped = yaml.safe_load((CONF_DIR / "env" / "office_1_map.yaml").read_text())
    assert (shipped["start"], shipped["goal"]) == (exported["start"], exported["goal"])
    arena = job_arena(load(composed("env=office_1_map")).env)  # Hydra's env group, the map relative to conf/env
    assert (arena.width, arena.height) == (600, 600) and len(arena.boxes) > len(office.boxes)
    assert np.allclose(arena.start, office.start, atol=1e-4) and np.allclose(arena.goal, office.goal, atol=1e-4)
    assert abs(optimal_path(arena).length_cm - optimal_path(office).length_cm) <= 2 * 2.0
    with pytest.raises(ConfigError, match=r"nowhere.yaml: cannot read the map file"):
        job_arena(load(composed("env=office_1_map", "env.map=nowhere.yaml")).env)


@pytest.mark.slow
def test_the_shipped_floor_is_what_its_generator_writes(tmp_path):
    from sim.floor import write_floor

    written = write_floor(tmp_path)
    assert len(written) == 2 + 20 + 1  # the map's YAML and PGM, its pairs, the env
    for path in written:
        shipped = CONF_DIR / path.relative_to(tmp_path)
        assert path.read_bytes() == shipped.read_bytes(), shipped


def test_the_shipped_floor_is_a_slam_like_building_of_pairs_8_m_apart():
    from sim.maps import FREE, OCCUPIED, UNKNOWN, read_ros_map

    grid = read_ros_map(CONF_DIR / "maps" / "floor_1.yaml")
    width_m, height_m = (size / 100 for size in grid.size_cm)
    assert width_m >= 20 and height_m >= 15 and grid.cell_cm == 5.0
    shares = {kind: float(np.mean(grid.cells == kind)) for kind in (FREE, OCCUPIED, UNKNOWN)}
    assert shares[FREE] > 0.5 and shares[OCCUPIED] > 0.05 and shares[UNKNOWN] > 0.1
    pairs = sorted((CONF_DIR / "maps" / "floor_1").glob("pair_*.yaml"))
    assert len(pairs) == 20
    for path in pairs:
        pair = yaml.safe_load(path.read_text())
        start, goal = pair["start"], pair["goal"]
        assert math.dist((start["x_m"], start["y_m"]), (goal["x_m"], goal["y_m"])) >= 8.0


@pytest.mark.slow
def test_a_1000_by_1000_map_round_trips_through_task_export_map(tmp_path):
    from sim.floor import floor_scenarios, generate_floor

    grid = generate_floor(np.random.default_rng(3), 25.0, 25.0)  # 500 x 500 cells of 5 cm
    envs = tmp_path / "extra" / "env"
    envs.mkdir(parents=True)
    write_ros_map(grid, envs / "big_map.yaml")
    ((sx, sy, heading, gx, gy),) = floor_scenarios(grid, np.random.default_rng(4), 1, min_apart_m=8.0, clear_m=0.3)
    env = {
        "name": "big",
        "map": str(envs / "big_map.yaml"),
        "start": {"frame": "map", "x_m": sx, "y_m": sy, "heading_deg": heading},
        "goal": {"frame": "map", "x_m": gx, "y_m": gy},
    }
    (envs / "big.yaml").write_text(yaml.safe_dump(env))
    out = tmp_path / "exported"
    searchpath = f"hydra.searchpath=[file://{tmp_path / 'extra'}]"
    export = ["task=export_map", "env=big", searchpath, f"export.out={out}", "export.cell_cm=2.5"]
    done = pipeline(tmp_path, *export, store=False)
    assert done.returncode == 0, done.stderr[-2000:]
    back = read_ros_map(out / "big.yaml")
    assert back.cells.shape == (1000, 1000)
    blocked = grid.cells != FREE  # unknown cells are obstacles, so they come back occupied
    np.testing.assert_array_equal(back.cells == OCCUPIED, np.kron(blocked, np.ones((2, 2), dtype=bool)))
    arena = load_env(out / "big_arena.yaml")  # reachable, start and goal where they were
    assert arena.start[:2] == pytest.approx((sx * 100, sy * 100))
    assert arena.goal[:2] == pytest.approx((gx * 100, gy * 100))

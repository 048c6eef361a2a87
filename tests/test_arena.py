"""Arena files: the format, every fault named at load, moving obstacles."""

import math

import numpy as np
import pytest
import yaml

from sim import KHEPERA3, ArenaError, load_env, parse_arena


def base(**changes):
    data = {
        "name": "t",
        "arena": {"width": 250, "height": 250},
        "start": {"x": 30, "y": 30, "heading_deg": 45},
        "goal": {"x": 220, "y": 210, "radius": 5},
        "obstacles": [
            {"type": "circle", "x": 120, "y": 140, "r": 12},
            {"type": "box", "x": 60, "y": 90, "w": 30, "h": 20, "angle_deg": 15},
            {"type": "wall", "from": [0, 180], "to": [90, 180], "thickness": 2},
        ],
        "moving": [{"type": "circle", "r": 8, "waypoints": [[50, 50], [200, 50]], "speed": 6, "mode": "pingpong"}],
        "max_time_s": 60,
    }
    data.update(changes)
    return data


def test_the_documented_example_loads(tmp_path):
    path = tmp_path / "my_arena.yaml"
    path.write_text(yaml.safe_dump(base()))
    arena = load_env(path)
    assert arena.name == "t" and arena.width == 250 and arena.source == str(path)
    assert arena.start == (30, 30, pytest.approx(math.radians(45)))
    assert len(arena.circles) == 1 and len(arena.boxes) == 2 and len(arena.moving) == 1
    wall = arena.boxes[1]  # walls become boxes: centre, length x thickness, angle
    assert (wall.x, wall.y, wall.w, wall.h, wall.angle) == (45, 180, 90, 2, 0)
    assert arena.box_array().shape == (2, 5) and arena.circle_array().shape == (1, 3)
    assert load_env(base()).boxes == arena.boxes  # a mapping works the same


def with_obstacle(ob):
    return base(obstacles=[ob])


@pytest.mark.parametrize(
    "data, match",
    [
        (base(colour="red"), r"unknown key\(s\) \['colour'\]"),
        ({k: v for k, v in base().items() if k != "goal"}, r"missing field\(s\) \['goal'\]"),
        (base(arena={"width": -5, "height": 250}), "arena.width: must be > 0"),
        (base(arena={"width": 250}), r"arena: missing field\(s\) \['height'\]"),
        (with_obstacle({"type": "circle", "x": 1, "y": 2}), r"obstacles\[0\]: missing field\(s\) \['r'\]"),
        (with_obstacle({"type": "circle", "x": 100, "y": 100, "r": -3}), r"obstacles\[0\].r: must be > 0"),
        (with_obstacle({"type": "box", "x": 100, "y": 100, "w": 0, "h": 3}), r"obstacles\[0\].w: must be > 0"),
        (with_obstacle({"type": "circle", "x": 100, "y": 100, "r": 3, "z": 1}), r"obstacles\[0\]: unknown key"),
        (with_obstacle({"type": "triangle"}), r"obstacles\[0\]: 'type' must be one of"),
        (with_obstacle({"type": "wall", "from": [5, 5], "to": [5, 5]}), "two different end points"),
        (with_obstacle({"type": "circle", "x": "a", "y": 100, "r": 3}), r"obstacles\[0\].x: expected a number"),
        (with_obstacle({"type": "circle", "x": float("nan"), "y": 100, "r": 3}), "must be finite"),
        (with_obstacle({"type": "circle", "x": 32, "y": 30, "r": 4}), r"start \(30, 30\) is inside or within"),
        (with_obstacle({"type": "box", "x": 220, "y": 210, "w": 20, "h": 20}), r"goal \(220, 210\) is inside obstacle"),
        (base(start={"x": 300, "y": 30}), r"start \(300, 30\) is outside the arena"),
        (base(goal={"x": 220, "y": -1}), r"goal \(220, -1\) is outside the arena"),
        (base(start={"x": 3, "y": 30}), "within the robot's radius"),
        (base(moving=[{"r": 8, "waypoints": [[50, 50]], "speed": 6}]), "at least two points"),
        # wholly outside the arena (entry 1: the file's order, circles and boxes mixed)
        (
            base(
                obstacles=[
                    {"type": "box", "x": 60, "y": 90, "w": 30, "h": 20},
                    {"type": "circle", "x": 400, "y": 40, "r": 9},
                ]
            ),
            r"obstacles\[1\]: lies wholly outside the arena \[0, 250\] x \[0, 250\]",
        ),
        (with_obstacle({"type": "box", "x": -20, "y": 100, "w": 30, "h": 10}), r"obstacles\[0\]: lies wholly outside"),
        (with_obstacle({"type": "wall", "from": [-5, 0], "to": [-5, 250]}), r"obstacles\[0\]: lies wholly outside"),
        (base(moving=[{"r": 8, "waypoints": [[300, 50], [400, 50]], "speed": 6}]), r"moving\[0\]: lies wholly outside"),
        (base(moving=[{"r": 8, "waypoints": [[50, 50], [9, 9]], "speed": 6, "mode": "bounce"}]), "pingpong"),
        (base(moving=[{"r": 8, "waypoints": [[50, 50], [9, 9]], "speed": -1}]), r"speed: must be >= 0"),
        # goal walled in: unreachable
        (
            base(
                obstacles=[
                    {"type": "wall", "from": [180, 190], "to": [250, 190], "thickness": 4},
                    {"type": "wall", "from": [190, 180], "to": [190, 250], "thickness": 4},
                ]
            ),
            "not reachable",
        ),
        # a gap narrower than the robot: unreachable
        (
            base(
                obstacles=[
                    {"type": "wall", "from": [0, 125], "to": [120, 125], "thickness": 2},
                    {"type": "wall", "from": [130, 125], "to": [250, 125], "thickness": 2},
                ]
            ),
            "not reachable",
        ),
    ],
)
def test_every_fault_is_named(tmp_path, data, match):
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(ArenaError, match=match) as err:
        load_env(path)
    assert str(path) in str(err.value) and "\n" not in str(err.value)


def test_an_obstacle_partly_inside_or_along_the_boundary_loads():
    along = {"type": "wall", "from": [0, 0], "to": [0, 250], "thickness": 2}  # half inside
    partly = {"type": "circle", "x": 255, "y": 120, "r": 10}
    assert len(load_env(base(obstacles=[along, partly])).boxes) == 1


def test_file_faults_are_named(tmp_path):
    with pytest.raises(ArenaError, match="cannot read"):
        load_env(tmp_path / "missing.yaml")
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: [unclosed\n")
    with pytest.raises(ArenaError, match="not valid YAML"):
        load_env(bad)
    bad.write_text("- a list\n")
    with pytest.raises(ArenaError, match="mapping at the top level"):
        load_env(bad)


def test_a_gap_wide_enough_is_reachable():
    data = base(
        obstacles=[
            {"type": "wall", "from": [0, 125], "to": [110, 125], "thickness": 2},
            {"type": "wall", "from": [125, 125], "to": [250, 125], "thickness": 2},
        ]
    )
    assert load_env(data).name == "t"  # a 15 cm gap admits a 13 cm robot


def test_moving_obstacle_positions_in_both_modes():
    arena = parse_arena(
        base(
            moving=[
                {"r": 5, "waypoints": [[0, 0], [100, 0]], "speed": 10, "mode": "pingpong"},
                {"r": 5, "waypoints": [[0, 0], [100, 0], [100, 100]], "speed": 10, "mode": "loop"},
            ]
        )
    )
    ping, loop = arena.moving
    assert np.allclose(ping.position(5.0), [50, 0])
    assert np.allclose(ping.position(15.0), [50, 0])  # on its way back
    assert np.allclose(ping.position(20.0), [0, 0])  # period: 2 x 100 cm at 10 cm/s
    assert np.allclose(ping.position([0.0, 10.0, 12.5]), [[0, 0], [100, 0], [75, 0]])
    # loop: 100 + 100 + the closing 141.4 cm back to the start
    assert np.allclose(loop.position(15.0), [100, 50])
    closing = 100 * math.sqrt(2)
    assert np.allclose(loop.position((200 + closing / 2) / 10), [50, 50])
    assert np.allclose(loop.position((200 + closing) / 10), [0, 0])
    still = parse_arena(base(moving=[{"r": 5, "waypoints": [[10, 10], [20, 10]], "speed": 0}])).moving[0]
    assert np.allclose(still.position(7.0), [10, 10])


def test_khepera3_geometry():
    assert KHEPERA3.radius_cm == 6.5
    assert KHEPERA3.min_turn_radius_cm() == pytest.approx(10.72, abs=0.01)
    assert len(KHEPERA3.sensors) == 14
    us = [s for s in KHEPERA3.sensors if s.kind == "ultrasonic"]
    assert [s.heading_deg for s in us] == [90, 46.1, 0, -46.2, -90]
    assert all(s.max_range_cm == 400 and s.min_range_cm == 20 for s in us)


@pytest.mark.parametrize("level", ["cluttered", "moving", "office"])
def test_an_arena_written_as_a_file_reads_back_the_same(level):
    from sim import arena_mapping, arena_yaml, generate_env, generate_office

    drawn = generate_office(4) if level == "office" else generate_env(3, level=level)
    back = parse_arena(yaml.safe_load(arena_yaml(drawn, "a header line")), source="written")
    exact = parse_arena(arena_mapping(drawn, digits=12))
    for read, tol in ((back, 0.01), (exact, 1e-9)):
        assert (read.name, read.width, read.height) == (drawn.name, drawn.width, drawn.height)
        assert read.max_time_s == drawn.max_time_s
        assert np.allclose(read.start, drawn.start, atol=tol) and np.allclose(read.goal, drawn.goal, atol=tol)
        assert np.allclose(read.circle_array(), drawn.circle_array(), atol=tol)
        assert np.allclose(read.box_array(), drawn.box_array(), atol=tol)
        assert len(read.moving) == len(drawn.moving)
        for got, want in zip(read.moving, drawn.moving):
            assert np.allclose(got.waypoints, want.waypoints, atol=tol) and abs(got.speed - want.speed) <= tol

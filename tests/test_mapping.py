"""The navigator's map: what its readings mark, the way it plans round what it has seen, and where it gives no
waypoint."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sim.policies.mapping import (
    CELL_CM,
    CELLS,
    CLOSED,
    HIT_ULTRASONIC,
    OCCUPIED,
    grid_view,
    map_frame,
    map_rays,
    map_size,
    map_waypoint,
    plan,
    record,
    start_map,
)
from sim.policies.motion import infrared_cones
from sim.policies.ranging import khepera_ranging

DEFAULT = np.array(map_frame(0.0, 0.0))  # the grid of a small arena, centred between the start and the goal


def new_map(x, y, goal_x, goal_y):
    """A map row placed for a robot at (x, y) and its goal, in the default frame."""
    row = np.zeros(map_size(CELLS))
    start_map(row, DEFAULT, x, y, goal_x, goal_y)
    return row


def cell_of(grid, x, y):
    return int((x - grid.head["x0"]) // CELL_CM) * CELLS + int((y - grid.head["y0"]) // CELL_CM)


def evidence_at(row, x, y):
    grid = grid_view(row)
    return grid.evidence[cell_of(grid, x, y)]


def nothing_seen(g):
    return np.array(g.max_range, dtype=np.float64)


def test_a_reading_frees_the_cells_before_its_echo_and_marks_the_echo_occupied():
    g, cones = khepera_ranging(), infrared_cones()
    rays = map_rays(g, cones)
    row = new_map(100.0, 100.0, 200.0, 100.0)
    looks_ahead = [cones.watched[s] and abs(math.atan2(g.sin_h[s], g.cos_h[s])) < 0.3 for s in range(14)]
    ahead = int(np.flatnonzero(looks_ahead)[0])
    ranges = nothing_seen(g)
    ranges[ahead] = 20.0  # an infrared echo 20 cm from the rim, toward +13 deg
    angle = math.atan2(g.sin_h[ahead], g.cos_h[ahead])
    for _ in range(3):
        record(row, g, rays, ranges, 100.0, 100.0, 0.0)
    at = g.radius + 20.0
    assert evidence_at(row, 100.0 + at * math.cos(angle), 100.0 + at * math.sin(angle)) >= OCCUPIED
    between = g.radius + 8.0
    assert evidence_at(row, 100.0 + between * math.cos(angle), 100.0 + between * math.sin(angle)) < 0.0
    assert evidence_at(row, 40.0, 100.0) == 0.0  # 60 cm behind, where no sensor reaches: unknown


def test_an_ultrasonic_echo_counts_whole_on_its_cone_axis_and_a_quarter_at_its_edges():
    g, cones = khepera_ranging(), infrared_cones()
    rays = map_rays(g, cones)
    row = new_map(100.0, 100.0, 250.0, 100.0)
    front = [not cones.watched[s] and abs(math.atan2(g.sin_h[s], g.cos_h[s])) < 0.1 for s in range(14)]
    ahead = int(np.flatnonzero(front)[0])
    ranges = nothing_seen(g)
    ranges[ahead] = 60.0  # the front ultrasonic sensor's echo, 60 cm from the rim
    for _ in range(2):
        record(row, g, rays, ranges, 100.0, 100.0, 0.0)
    at, half = g.radius + 60.0, cones.half[ahead]
    assert evidence_at(row, 100.0 + at, 100.0) == pytest.approx(2.0 * HIT_ULTRASONIC)
    assert 2.0 * HIT_ULTRASONIC >= OCCUPIED  # two echoes along the axis mark a cell occupied
    for edge in (-half, half):  # one echo across the cone closes no gap beside the reflector
        assert evidence_at(row, 100.0 + at * math.cos(edge), 100.0 + at * math.sin(edge)) == pytest.approx(
            0.5 * HIT_ULTRASONIC
        )


def test_the_waypoint_leads_round_a_mapped_wall_and_is_none_when_the_goal_is_in_sight():
    g, cones = khepera_ranging(), infrared_cones()
    rays = map_rays(g, cones)
    row = new_map(50.0, 100.0, 200.0, 100.0)
    nothing = nothing_seen(g)
    way = map_waypoint(row, g, rays, nothing, 50.0, 100.0, 0.0, 200.0, 100.0, 5.0, 50.0)
    assert all(math.isnan(v) for v in way)  # an empty map: head for the goal itself
    grid = grid_view(row)
    evidence = grid.evidence.reshape(CELLS, CELLS)
    i = int((120.0 - grid.head["x0"]) // CELL_CM)
    low, high = int((40.0 - grid.head["y0"]) // CELL_CM), int((160.0 - grid.head["y0"]) // CELL_CM)
    evidence[i, low:high] = 10.0  # a wall across the way at x = 120 cm, from y = 40 to 160
    grid.head["stale"] = 1.0  # the map changed: replan
    grid.head["steps"] = 0.0
    wx, wy, rest = map_waypoint(row, g, rays, nothing, 50.0, 100.0, 0.0, 200.0, 100.0, 5.0, 50.0)
    assert wx < 125.0 and (wy < 40.0 or wy > 160.0)  # toward one of the wall's ends, on this side
    detour = math.hypot(wx - 50.0, wy - 100.0) + rest
    round_the_end = math.hypot(70.0, 62.5) * 2  # via a point just past an end
    assert 150.0 < detour < round_the_end + 4 * CELL_CM


def test_off_the_grid_it_gives_no_waypoint():
    g, cones = khepera_ranging(), infrared_cones()
    rays = map_rays(g, cones)
    row = new_map(0.0, 0.0, 10.0, 0.0)
    far = CELLS * CELL_CM
    way = map_waypoint(row, g, rays, nothing_seen(g), far, far, 0.0, 10.0, 0.0, 5.0, 50.0)
    assert all(math.isnan(v) for v in way)


@pytest.mark.parametrize("heading", [0.0, 1.0, -2.5])
def test_every_ray_starts_on_the_rim_along_its_sensor(heading):
    g, cones = khepera_ranging(), infrared_cones()
    rays = map_rays(g, cones)
    assert len(rays.cos) == sum(3 if w else 5 for w in cones.watched)
    for s in range(len(cones.watched)):
        mine = np.arctan2(rays.sin[rays.sensor == s], rays.cos[rays.sensor == s])
        centre = math.atan2(g.sin_h[s], g.cos_h[s])
        offsets = np.angle(np.exp(1j * (mine - centre)))
        assert offsets.min() == pytest.approx(-cones.half[s]) and offsets.max() == pytest.approx(cones.half[s])


def one_echo_ahead(g, cones, infrared, reading):
    """The ranges of nothing seen but one echo ``reading`` cm ahead, seen by an infrared or ultrasonic sensor."""
    looks_ahead = [cones.watched[s] == infrared and abs(math.atan2(g.sin_h[s], g.cos_h[s])) < 0.3 for s in range(14)]
    ranges = nothing_seen(g)
    ranges[int(np.flatnonzero(looks_ahead)[0])] = reading
    return ranges


def closed_at(row, x, y):
    grid = grid_view(row)
    return grid.mask[cell_of(grid, x, y)] == CLOSED


@pytest.mark.parametrize("infrared", [False, True])
def test_what_only_ultrasonic_echoes_saw_is_forgotten_and_what_an_infrared_one_saw_is_kept(infrared):
    g, cones = khepera_ranging(), infrared_cones()
    rays = map_rays(g, cones)
    row = new_map(50.0, 100.0, 200.0, 100.0)
    ranges = one_echo_ahead(g, cones, infrared, 25.0)
    grid = grid_view(row)
    for _ in range(3):
        record(row, g, rays, ranges, 50.0, 100.0, 0.0)
        grid.head["steps"] += 1.0
    echo_x = 50.0 + g.radius + 25.0
    forget_steps = 20.0
    grid.head["steps"] = 2.0 + forget_steps  # the last hit (at step 2) still counts
    plan(row, 20.0, 100.0, 200.0, 100.0, 5.0, forget_steps)
    assert closed_at(row, echo_x, 100.0)
    assert grid.head["forget_at"] == (math.inf if infrared else 2.0 + forget_steps + 1.0)  # when a plan will forget
    grid.head["steps"] += 1.0  # one step later
    plan(row, 20.0, 100.0, 200.0, 100.0, 5.0, forget_steps)
    assert closed_at(row, echo_x, 100.0) == infrared

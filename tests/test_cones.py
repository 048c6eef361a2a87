"""Exact cone sensing against the ray fan it replaces: never farther than any ray, equal to a dense fan."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from scenes import random_map_arena

from sim import KHEPERA3, generate_suite, sensor_model
from sim.cones import disc_in_sector, sector_nearest, segment_in_sector
from sim.kinematic import KinematicWorld, sense_all

R = KHEPERA3.radius_cm


@pytest.fixture(scope="module")
def poses():
    arenas = generate_suite("dense", 8, seed=3) + generate_suite("sparse", 8, seed=4)
    rng = np.random.default_rng(0)
    B = 1500
    arena_of = rng.integers(0, len(arenas), B)
    state = np.column_stack([rng.uniform(10, 240, B), rng.uniform(10, 240, B), rng.uniform(-np.pi, np.pi, B)])
    return KinematicWorld(arenas), state, arena_of


def dense_fan(model, rays: int):
    offsets = np.stack([np.linspace(-h, h, rays) for h in model.half])
    return dataclasses.replace(model, ray_offsets=offsets, sensing="rays")


@pytest.mark.parametrize("name", ["groups", "narrow", "paper_literal"])
def test_a_cone_reads_no_farther_than_any_ray_and_as_a_dense_fan(poses, name):
    world, state, arena_of = poses
    cones = sensor_model(name, sensing="cones")
    exact, clear = world.observe(state, arena_of, cones, R)
    free = clear > 0  # a robot inside an obstacle reads 0 either way
    for fan, tolerance in ((sensor_model(name, sensing="rays"), None), (dense_fan(cones, 401), 1.0)):
        rays, _ = world.observe(state, arena_of, fan, R)
        diff = (rays["ranges"] - exact["ranges"])[free]
        assert diff.min() >= -1e-9  # the cone sees whatever any of its rays sees
        if tolerance is not None:  # 401 rays over 30 degrees: 0.075 degree gaps, about 0.5 cm at 4 m
            assert diff.max() < tolerance and np.quantile(diff, 0.999) < 0.15
    assert (exact["d_f"] >= 20).all() and (exact["d_f"] <= 150).all()


def test_the_cone_sees_a_disc_between_the_rays_of_a_fan():
    world = KinematicWorld(generate_suite("sparse", 1, seed=1))
    # a small disc 100 cm ahead, 3 degrees off the axis: between the 0 and 7.5 degree rays of 'narrow'
    x, y = 30.0, 30.0
    world.circles[0, 0] = [x + R + 100 * np.cos(np.radians(3.75)), y + 100 * np.sin(np.radians(3.75)), 2.0]
    world.n_circles[0] = max(world.n_circles[0], 1)
    state = np.array([[x, y, 0.0]])
    cone, _ = world.observe(state, np.zeros(1, np.int64), sensor_model("paper_literal", sensing="cones"), R)
    fan, _ = world.observe(state, np.zeros(1, np.int64), sensor_model("paper_literal", sensing="rays"), R)
    assert cone["d_f"][0] == pytest.approx(98.0, abs=0.1) and fan["d_f"][0] > 140


def test_sector_geometry_by_hand():
    c45, s45 = np.cos(np.pi / 4), np.sin(np.pi / 4)
    # the sector of +-45 degrees around +x from the origin
    u1, u2 = (c45, -s45), (c45, s45)
    assert disc_in_sector(0.0, 0.0, *u1, *u2, 10.0, 0.0, 2.0) == pytest.approx(8.0)  # nearest point inside
    assert disc_in_sector(0.0, 0.0, *u1, *u2, 0.0, 10.0, 2.0) == np.inf  # behind an edge
    # a disc straddling the upper edge: nearest point of the part inside is on the edge ray
    edge = disc_in_sector(0.0, 0.0, *u1, *u2, 5.0, 8.0, 3.0)  # the 45-degree ray's chord: 13/sqrt2 - sqrt(4.5)
    assert edge == pytest.approx(13 / np.sqrt(2) - np.sqrt(4.5))
    assert segment_in_sector(0.0, 0.0, *u1, *u2, 5.0, -20.0, 5.0, 20.0) == pytest.approx(5.0)
    assert segment_in_sector(0.0, 0.0, *u1, *u2, 5.0, 6.0, 5.0, 20.0) == np.inf  # above the sector
    assert segment_in_sector(0.0, 0.0, *u1, *u2, 5.0, 2.0, 5.0, 20.0) == pytest.approx(np.hypot(5.0, 2.0))


def test_goal_aware_noise_and_dropout_work_for_cones_as_for_rays(poses):
    world, state, arena_of = poses
    aware, _ = world.observe(state, arena_of, sensor_model("narrow", sensing="cones"), R)
    literal, _ = world.observe(state, arena_of, sensor_model("paper_literal", sensing="cones"), R)
    assert (aware["ranges"] >= literal["ranges"] - 1e-9).all()  # the goal-aware reading only removes echoes
    assert (aware["ranges"] > literal["ranges"] + 1).any()
    noisy = sensor_model("groups", sensing="cones", noise_sd_cm=2.0, dropout=0.1)
    a, _ = world.observe(state, arena_of, noisy, R, np.random.default_rng(5))
    b, _ = world.observe(state, arena_of, noisy, R, np.random.default_rng(5))
    clean, _ = world.observe(state, arena_of, sensor_model("groups", sensing="cones"), R)
    assert np.array_equal(a["ranges"], b["ranges"]) and not np.array_equal(a["ranges"], clean["ranges"])


def test_an_unknown_sensing_is_refused():
    with pytest.raises(ValueError, match="sensing must be one of cones, rays"):
        sensor_model("groups", sensing="sonar")


def reference_ranges(world, state, arena_of, model):
    """Each sensor's range from :func:`sim.cones.sector_nearest` over every obstacle (no culling, no goal)."""
    w = world.packed
    out = np.empty((state.shape[0], model.headings.shape[0]))
    for b, (x, y, heading) in enumerate(state):
        a = arena_of[b]
        for s, axis in enumerate(heading + model.headings):
            lo, hi = axis - model.half[s], axis + model.half[s]
            t = sector_nearest(
                x + R * np.cos(axis),
                y + R * np.sin(axis),
                np.cos(lo),
                np.sin(lo),
                np.cos(hi),
                np.sin(hi),
                w.circles[a],
                w.n_circles[a],
                w.boxes[a],
                w.n_boxes[a],
                w.sizes[a, 0],
                w.sizes[a, 1],
            )
            out[b, s] = max(t, model.min_range[s]) if t <= model.max_range[s] else model.max_range[s]
    return out


def test_the_culled_search_reads_what_testing_every_obstacle_reads(poses):
    world, state, arena_of = poses
    model = sensor_model("paper_literal", sensing="cones")
    fast, _ = world.observe(state[:400], arena_of[:400], model, R)
    np.testing.assert_allclose(fast["ranges"], reference_ranges(world, state[:400], arena_of[:400], model), atol=1e-9)


@pytest.mark.parametrize("noisy", [False, True])
def test_sensing_only_the_inputs_gives_the_same_inputs(poses, noisy):
    """The closed loop senses only the grouped sensors, no farther than the inputs' 150 cm: same d_f, d_l, d_r."""
    world, state, arena_of = poses
    model = sensor_model("groups", sensing="cones", noise_sd_cm=3.0 if noisy else 0.0, dropout=0.1 if noisy else 0.0)
    B, S = state.shape[0], model.headings.shape[0]
    noise = model.draw_noise(np.random.default_rng(2), B)
    d = {}
    for inputs_only in (False, True):
        ranges, d[inputs_only], clear = np.empty((B, S)), np.empty((B, 3)), np.empty(B)
        sense_all(state, arena_of, R, model.arrays, world.packed, noise, ranges, d[inputs_only], clear, inputs_only)
        assert np.isnan(ranges).any() == inputs_only  # the ungrouped sensors are not read
    np.testing.assert_array_equal(d[True], d[False])


@pytest.mark.slow
def test_the_sensing_kernel_compiles_without_reference_counting():
    """Atomic reference counts on its arrays once cost more than half of sensing (docs/simulation.md, Speed);
    compiled afresh, the kernel's own function must have none."""
    from numba import njit

    from sim import sensors

    fresh = njit(error_model="numpy")(sensors.sense.py_func)  # not from the cache, so its code can be read
    world = KinematicWorld(generate_suite("dense", 1, seed=3))
    model = sensor_model("groups")
    ranges, d = np.empty(model.headings.shape[0]), np.empty(3)
    noise = np.zeros_like(ranges)
    args = (120.0, 80.0, 0.3, 0, R, model.arrays, world.packed, noise, ranges, d, sensors.scratch_for(world.packed))
    fresh(*args, False)
    ir = next(iter(fresh.inspect_llvm().values()))
    start = ir.index("define ")
    body = ir[start : ir.index("\n}\n", start)]  # the kernel's own function, before its wrappers
    assert "NRT_incref" not in body and "NRT_decref" not in body


def test_on_random_maps_the_box_hierarchy_reads_and_clears_what_every_box_does():
    from sim.raycast import clearance

    arenas = [random_map_arena(seed) for seed in range(3)]
    assert min(len(a.boxes) for a in arenas) > 300
    world = KinematicWorld(arenas)
    assert (world.packed.tree.n_nodes > 0).all()  # searched through their hierarchies
    rng = np.random.default_rng(5)
    B = 300
    arena_of = rng.integers(0, len(arenas), B)
    state = np.column_stack([rng.uniform(0, 240, B), rng.uniform(0, 240, B), rng.uniform(-np.pi, np.pi, B)])
    model = sensor_model("paper_literal", sensing="cones")  # every sensor, no goal awareness
    fast, clear = world.observe(state, arena_of, model, R)
    np.testing.assert_allclose(fast["ranges"], reference_ranges(world, state, arena_of, model), atol=1e-9)
    w = world.packed
    every_box = [
        clearance(x, y, w.circles[a], 0, w.boxes[a], w.n_boxes[a], w.sizes[a, 0], w.sizes[a, 1]) - R
        for (x, y, _), a in zip(state, arena_of)
    ]
    np.testing.assert_array_equal(clear, every_box)
    assert (clear < 0).any() and (clear > 0).any()


def test_a_raster_of_clearances_bounded_by_each_neighbour_is_what_every_box_gives():
    from sim.grid_planner import clearance_at, clearance_grid
    from sim.raycast import clearance

    world = KinematicWorld([random_map_arena(1)]).packed
    xs, ys = np.linspace(-3.0, 243.0, 41), np.linspace(-3.0, 243.0, 57)  # inside boxes and out, past the walls
    raster = clearance_grid(world, xs, ys)
    boxes, n_boxes, sizes = world.boxes[0], world.n_boxes[0], world.sizes[0]
    every_box = np.array([[clearance(x, y, world.circles[0], 0, boxes, n_boxes, *sizes) for y in ys] for x in xs])
    np.testing.assert_array_equal(raster, every_box)
    assert (raster < 0).any() and (raster > 0).any()
    px, py = np.repeat(xs, len(ys)), np.tile(ys, len(xs))
    np.testing.assert_array_equal(clearance_at(world, px, py), every_box.reshape(-1))


def test_robots_that_drive_one_map_share_its_boxes():
    world = KinematicWorld([random_map_arena(0)])
    rows = world.per_robot(np.zeros(400, dtype=np.int64))
    assert rows.boxes is world.packed.boxes and rows.tree is world.packed.tree
    assert rows.circles.shape[0] == 400  # each robot's own movers

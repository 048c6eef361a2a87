"""The kinematic backend: analytic rays, arcs, contacts, sensing, episodes."""

import math

import numpy as np
import pytest

from sim import KHEPERA3, generate_suite, parse_arena
from sim import raycast as rc
from sim.episode import METRICS, run_episode
from sim.kinematic import KinematicWorld, advance
from sim.sensors import sensor_model

R = KHEPERA3.radius_cm


def arena(obstacles=(), moving=(), start=(30, 50, 0), goal=(220, 50), size=(250, 100)):
    return parse_arena(
        {
            "name": "k",
            "arena": {"width": size[0], "height": size[1]},
            "start": {"x": start[0], "y": start[1], "heading_deg": start[2]},
            "goal": {"x": goal[0], "y": goal[1], "radius": 5},
            "obstacles": list(obstacles),
            "moving": list(moving),
        }
    )


def one_ray(a, ox, oy, angle_deg):
    out = np.empty(1)
    rc.cast_rays(
        np.array([[ox, oy]], float), np.radians([angle_deg]), a.circle_array(), a.box_array(), a.width, a.height, out
    )
    return out[0]


def test_rays_hit_each_obstacle_type_at_known_distances():
    a = arena([{"type": "circle", "x": 100, "y": 50, "r": 10}])
    assert one_ray(a, 0.5, 50, 0) == pytest.approx(89.5, abs=1e-12)
    assert one_ray(a, 100, 20, 90) == pytest.approx(20, abs=1e-12)
    assert one_ray(a, 30, 50, 180) == pytest.approx(30, abs=1e-12)  # the arena's wall
    assert one_ray(a, 100, 50, 0) == 0.0  # inside the circle
    diamond = arena([{"type": "box", "x": 100, "y": 50, "w": 20, "h": 20, "angle_deg": 45}])
    assert one_ray(diamond, 40, 50, 0) == pytest.approx(60 - 10 * math.sqrt(2), abs=1e-12)
    wall = arena([{"type": "wall", "from": [150, 0], "to": [150, 80], "thickness": 4}])
    assert one_ray(wall, 40, 30, 0) == pytest.approx(108, abs=1e-12)
    assert one_ray(wall, 40, 90, 0) == pytest.approx(210, abs=1e-12)  # passes over the wall's end
    assert one_ray(wall, 40, 30, 20) == pytest.approx(108 / math.cos(math.radians(20)), abs=1e-9)
    assert one_ray(wall, 40, 30, 30) == pytest.approx(140, abs=1e-9)  # passes above its end, hits the top wall


def test_numba_rays_equal_the_numpy_reference(rng):
    obstacles = [
        {"type": "circle", "x": float(x), "y": float(y), "r": float(r)}
        for x, y, r in zip(rng.uniform(20, 230, 8), rng.uniform(20, 230, 8), rng.uniform(3, 15, 8))
    ]
    obstacles += [
        {"type": "box", "x": float(x), "y": float(y), "w": float(w), "h": float(h), "angle_deg": float(t)}
        for x, y, w, h, t in zip(
            *(rng.uniform(lo, hi, 6) for lo, hi in ((20, 230), (20, 230), (3, 30), (3, 30), (0, 180)))
        )
    ]
    a = parse_arena(
        {
            "name": "clutter",
            "arena": {"width": 250, "height": 250},
            "start": {"x": 5, "y": 5},
            "goal": {"x": 245, "y": 245},
            "obstacles": obstacles,
        }
    )
    origins = rng.uniform(0, 250, (2000, 2))
    angles = rng.uniform(-np.pi, np.pi, 2000)
    fast = np.empty(2000)
    rc.cast_rays(origins, angles, a.circle_array(), a.box_array(), 250.0, 250.0, fast)
    slow = rc.cast_rays_numpy(origins, angles, a.circle_array(), a.box_array(), 250.0, 250.0)
    assert np.isfinite(fast).all() and np.abs(fast - slow).max() <= 1e-9


def test_straight_run_and_circle_of_the_analytic_radius():
    state = np.array([[10.0, 20.0, 0.0]])
    for _ in range(50):
        advance(state, np.array([10.0]), np.array([10.0]), 0.1, KHEPERA3.axle_length_cm)
    assert np.allclose(state[0], [60.0, 20.0, 0.0], atol=1e-9)
    v_r, v_l, L = 12.0, 8.0, KHEPERA3.axle_length_cm
    radius = L / 2 * (v_r + v_l) / (v_r - v_l)
    omega = (v_r - v_l) / L
    state = np.array([[0.0, 0.0, 0.0]])
    quarter = (math.pi / 2) / omega
    n = 1000
    for _ in range(n):
        advance(state, np.array([v_r]), np.array([v_l]), quarter / n, L)
    assert np.allclose(state[0], [radius, radius, math.pi / 2], atol=1e-9)  # a left turn about (0, radius)


def test_collision_inside_a_box_and_against_the_walls():
    a = arena([{"type": "box", "x": 100, "y": 50, "w": 40, "h": 40}], start=(100, 50, 0))  # wholly inside
    ep = run_episode(lambda obs: (16.7, 16.7), a)
    assert ep.metrics["collided"] == 1 and ep.metrics["time_s"] == 0.0
    into_wall = run_episode(lambda obs: (16.7, 16.7), arena(start=(30, 50, 180)))
    assert into_wall.metrics["collided"] == 1
    assert into_wall.trajectory["x"].iloc[-1] < R + 16.7 * 0.1  # flagged within one control step


def test_moving_obstacles_are_seen_where_they_are():
    a = arena(moving=[{"r": 5, "waypoints": [[100, 10], [100, 90]], "speed": 10, "mode": "pingpong"}])
    world = KinematicWorld([a])
    model = sensor_model("narrow")
    state = np.array([[40.0, 50.0, 0.0]])
    world.update_moving(4.0)  # the circle is at (100, 50)
    obs, _ = world.observe(state, np.zeros(1, np.int64), model, R)
    assert obs["ranges"][0, KHEPERA3.sensor_index("us_front")] == pytest.approx(100 - 5 - 40 - R, abs=1e-9)
    world.update_moving(0.0)  # at (100, 10): out of the front cone
    obs, _ = world.observe(state, np.zeros(1, np.int64), model, R)
    assert obs["ranges"][0, KHEPERA3.sensor_index("us_front")] > 150


def test_front_reading_clipping_and_the_goal_aware_reading():
    a = arena(start=(150, 50, 0), goal=(230, 50))  # wall 100 cm ahead of the centre, goal just before it
    world = KinematicWorld([a])
    state = np.array([[150.0, 50.0, 0.0]])
    aware, _ = world.observe(state, np.zeros(1, np.int64), sensor_model("groups"), R)
    literal, _ = world.observe(state, np.zeros(1, np.int64), sensor_model("paper_literal"), R)
    assert literal["d_f"][0] == pytest.approx(100 - R, abs=1e-9)
    assert aware["d_f"][0] == 150.0  # the wall behind the goal reads Far
    near = np.array([[240.0, 50.0, 0.0]])
    close, _ = world.observe(near, np.zeros(1, np.int64), sensor_model("paper_literal"), R)
    assert close["d_f"][0] == 20.0  # clipped at the floor
    assert abs(close["goal_bearing_rad"][0]) == pytest.approx(math.pi, abs=1e-12)


def test_an_episode_to_the_goal_and_its_metrics():
    def track(obs):
        turn = np.clip(2.0 * obs["goal_bearing_rad"], -1, 1)
        return 16.7 - np.maximum(0, -turn) * 10, 16.7 - np.maximum(0, turn) * 10

    a = arena(start=(30, 50, 0), goal=(220, 50))
    ep = run_episode(track, a, sensors="narrow")
    m = ep.metrics
    assert set(m) == set(METRICS)
    assert m["reached"] == 1 and m["collided"] == 0 and m["timeout"] == 0
    assert m["optimal_length_cm"] == pytest.approx(190.0 - 5.0)  # to the goal disc
    assert 1.0 >= m["spl"] >= 0.97 and m["path_ratio"] == pytest.approx(1 / m["spl"])
    assert m["time_s"] == pytest.approx(len(ep.trajectory) * 0.1 - 0.1)
    assert m["mean_speed_cm_s"] == pytest.approx(16.7, rel=1e-6)
    assert list(ep.trajectory.columns) == ["t", "x", "y", "heading", "v_r", "v_l", "d_f", "d_l", "d_r", "goal_distance"]
    again = run_episode(track, a, sensors="narrow")
    assert again.trajectory.equals(ep.trajectory)


def test_sensor_noise_is_seeded():
    a = arena([{"type": "circle", "x": 120, "y": 50, "r": 10}])
    noisy = sensor_model("groups", noise_sd_cm=2.0, dropout=0.1)

    def policy(obs):
        return 12.0, 12.0

    one = run_episode(policy, a, sensors=noisy, seed=3).trajectory
    two = run_episode(policy, a, sensors=noisy, seed=3).trajectory
    other = run_episode(policy, a, sensors=noisy, seed=4).trajectory
    assert one.equals(two) and not one["d_f"].equals(other["d_f"])


def test_bad_episode_arguments():
    with pytest.raises(ValueError, match="backend"):
        run_episode(lambda o: (10, 10), arena(), backend="bullet")
    with pytest.raises(ValueError, match="dt_s"):
        run_episode(lambda o: (10, 10), arena(), dt_s=0)
    with pytest.raises(ValueError, match="sensor model"):
        sensor_model("wide")


def test_a_batched_rollout_equals_one_episode_per_robot(rng):
    from sim.rollout import rollout

    arenas = []
    for i in range(4):
        obs = [
            {"type": "circle", "x": float(x), "y": float(y), "r": 10.0}
            for x, y in zip(rng.uniform(80, 170, 2), rng.uniform(20, 80, 2))
        ]
        arenas.append(arena(obs, start=(30, 50, 0), goal=(220, 50 + 10 * i)))

    def policy(obs):  # a goal tracker that swerves from near obstacles
        turn = np.clip(2.0 * obs["goal_bearing_rad"] + 0.03 * (obs["d_r"] - obs["d_l"]), -1, 1)
        return 16.7 - np.maximum(0, -turn) * 10, 16.7 - np.maximum(0, turn) * 10

    arena_of = np.array([0, 1, 2, 3, 1])
    table = rollout(policy, arenas, arena_of)
    assert list(table["robot"]) == list(range(5))
    for b, a in enumerate(arena_of):
        single = run_episode(policy, arenas[a]).metrics
        for key in METRICS:
            assert table[key][b] == pytest.approx(single[key], rel=1e-9, abs=1e-9, nan_ok=True), key
    with pytest.raises(ValueError, match="arena_of"):
        rollout(policy, arenas, [0, 7])


def test_the_compiled_open_loop_equals_the_python_step_loop(rng):
    arenas = [
        arena(
            [
                {"type": "circle", "x": 120, "y": 50, "r": 10},
                {"type": "box", "x": 60, "y": 70, "w": 20, "h": 8, "angle_deg": 30},
            ],
            moving=[{"r": 6, "waypoints": [[150, 10], [150, 90]], "speed": 8, "mode": "pingpong"}],
        ),
        arena(size=(250, 120)),
    ]
    B, T = 6, 40
    arena_of = np.array([0, 1, 0, 1, 0, 1])
    start = np.column_stack([rng.uniform(20, 60, B), rng.uniform(20, 80, B), rng.uniform(-1, 1, B)])
    wheel = rng.uniform(6.7, 16.7, (T, B, 2))
    model = sensor_model("groups")
    poses, clear, d = KinematicWorld(arenas).drive(
        start.copy(), arena_of, wheel, model, dt_s=0.1, radius_cm=KHEPERA3.radius_cm, axle_cm=KHEPERA3.axle_length_cm
    )
    world, state = KinematicWorld(arenas), start.copy()
    for t in range(T + 1):
        world.update_moving(t * 0.1)
        obs, gap = world.observe(state, arena_of, model, KHEPERA3.radius_cm)
        np.testing.assert_array_equal(poses[t], state)
        np.testing.assert_array_equal(clear[t], gap)
        np.testing.assert_array_equal(d[t], np.column_stack([obs["d_f"], obs["d_l"], obs["d_r"]]))
        if t < T:
            advance(state, wheel[t, :, 0], wheel[t, :, 1], 0.1, KHEPERA3.axle_length_cm)
    assert (clear < 0).any() or clear.min() < 30  # the robots came near something: the check saw geometry
    with pytest.raises(ValueError, match="wheel_speeds"):
        KinematicWorld(arenas).drive(start.copy(), arena_of, wheel[:, :3], model, dt_s=0.1, radius_cm=6.5, axle_cm=9.16)


def test_the_open_loop_gives_the_same_bits_on_one_thread_and_two(rng):
    arenas = generate_suite("dense", 3, seed=8)
    B, T = 40, 60
    arena_of = np.arange(B) % 3
    start = np.column_stack([rng.uniform(20, 230, B), rng.uniform(20, 230, B), rng.uniform(-3, 3, B)])
    wheel = rng.uniform(6.7, 16.7, (T, B, 2))
    model = sensor_model("groups", sensing="cones")
    runs = [
        KinematicWorld(arenas).drive(
            start.copy(), arena_of, wheel, model, dt_s=0.1, radius_cm=6.5, axle_cm=9.16, threads=n
        )
        for n in (1, 2)
    ]
    for one, two in zip(*runs):
        assert np.array_equal(one, two)

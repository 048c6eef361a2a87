"""Khepera III in static and dynamic arenas.

Arenas, the robot model, the shortest-path planner, ray casting, the sensor
models, the kinematic backend (batched, numba) and the PyBullet backend
(``sim.physics``, imported only when asked for), episodes, batched rollouts and
their metrics, robot profiles, random arena suites, the benchmark's levels and held-out arenas, episode plots and the
expert policy.  See docs/simulation.md.
"""

from .arena import Arena, ArenaError, Box, Circle, MovingCircle, arena_mapping, arena_yaml, parse_arena
from .benchmark import benchmark_arenas, drive_suite, suite_arenas, suite_outcomes, wilson
from .episode import METRICS, Episode, open_loop, run_episode
from .generate import generate_env, generate_office, generate_suite, jittered_starts
from .kinematic import KinematicWorld
from .levels import BENCHMARK_SIZE, LEVELS, Level
from .loading import load_env
from .planner import Path, free_space, optimal_path
from .plots import plot_episodes
from .policies import ExpertPolicy
from .profiles import PROFILES, RobotProfile, robot_profile
from .robot import KHEPERA3, Robot, Sensor
from .rollout import rollout
from .sensors import SENSINGS, SENSOR_MODELS, SensorModel, sensor_model

__all__ = [
    "Arena",
    "ArenaError",
    "Box",
    "Circle",
    "MovingCircle",
    "load_env",
    "parse_arena",
    "arena_mapping",
    "arena_yaml",
    "Path",
    "free_space",
    "optimal_path",
    "KHEPERA3",
    "Robot",
    "Sensor",
    "SensorModel",
    "sensor_model",
    "KinematicWorld",
    "METRICS",
    "Episode",
    "open_loop",
    "run_episode",
    "rollout",
    "LEVELS",
    "Level",
    "BENCHMARK_SIZE",
    "benchmark_arenas",
    "suite_arenas",
    "drive_suite",
    "suite_outcomes",
    "wilson",
    "jittered_starts",
    "generate_env",
    "generate_suite",
    "generate_office",
    "plot_episodes",
    "ExpertPolicy",
    "RobotProfile",
    "robot_profile",
    "SENSINGS",
    "SENSOR_MODELS",
    "PROFILES",
]

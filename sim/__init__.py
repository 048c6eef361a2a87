"""Khepera III in static and dynamic arenas.

Built so far: arenas, the robot model, the shortest-path planner, ray casting, the
sensor models and the kinematic backend with single episodes and their metrics.
Not yet: PyBullet physics, robot profiles, batched rollouts, the expert, arena
generation, plots and the paper's arena files (see docs/simulation.md).
"""

from .arena import Arena, ArenaError, Box, Circle, MovingCircle, load_env, parse_arena
from .planner import Path, free_space, optimal_path
from .robot import KHEPERA3, Robot, Sensor
from .sensors import SensorModel, sensor_model
from .kinematic import KinematicWorld
from .episode import METRICS, Episode, run_episode

__all__ = ["Arena", "ArenaError", "Box", "Circle", "MovingCircle", "load_env", "parse_arena", "Path", "free_space",
           "optimal_path", "KHEPERA3", "Robot", "Sensor", "SensorModel", "sensor_model", "KinematicWorld", "METRICS",
           "Episode", "run_episode"]

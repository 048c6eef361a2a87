"""Khepera III in static and dynamic arenas (in progress: arenas, robot model, planner)."""

from .arena import Arena, ArenaError, Box, Circle, MovingCircle, load_env, parse_arena
from .planner import Path, free_space, optimal_path
from .robot import KHEPERA3, Robot, Sensor

__all__ = ["Arena", "ArenaError", "Box", "Circle", "MovingCircle", "load_env", "parse_arena", "Path", "free_space",
           "optimal_path", "KHEPERA3", "Robot", "Sensor"]

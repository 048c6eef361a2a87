"""The small arenas the policy tests drive: an open 3 m x 2 m room from (60, 100) to (240, 100), and what
they put across the way."""

from sim import parse_arena


def wall(a, b):
    return {"type": "wall", "from": list(a), "to": list(b), "thickness": 3}


def open_arena(obstacles=(), heading_deg=0.0, max_time_s=60.0):
    """The open room with ``obstacles``, the robot at (60, 100) heading ``heading_deg``, the goal at (240, 100)."""
    return parse_arena(
        {
            "name": "open",
            "arena": {"width": 300, "height": 200},
            "start": {"x": 60, "y": 100, "heading_deg": heading_deg},
            "goal": {"x": 240, "y": 100, "radius": 5},
            "obstacles": list(obstacles),
            "max_time_s": max_time_s,
        }
    )


DISC = [{"type": "circle", "x": 150, "y": 100, "r": 15}]  # across the straight line to the goal
# a U of thin walls across the way, its opening toward the start
CUP = [wall((170, 60), (170, 140)), wall((130, 60), (171.5, 60)), wall((130, 140), (171.5, 140))]
PEN = [  # a closed square around the goal
    wall((215, 75), (265, 75)),
    wall((265, 75), (265, 125)),
    wall((265, 125), (215, 125)),
    wall((215, 125), (215, 75)),
]

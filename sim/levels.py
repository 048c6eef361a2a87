"""The benchmark's levels, defined once: what each level's arenas hold and the seeds they are drawn from.

``LEVELS`` maps a name to its :class:`Level`, in the order tables show them.  A level's held-out seed and
pool offset are fixed on it, so adding a level moves no other level's arenas.  A new level that gives
neither derives both from its name (:func:`name_seed`).

Seeds (``sim.generate.generate_suite`` draws arena i of suite seed k from seed k * 100_003 + i):

- the held-out benchmark of a level: suite seed ``held_out_seed`` (today's five: 100-104; a derived one:
  1000-9999);
- tuning's training and validation pools: ``TRAINING_SEED`` / ``VALIDATION_SEED`` + ``pool_offset`` + the
  job's seed (so >= 10_000 for job seeds >= 0, apart from every held-out suite);
- ``task=suite``'s own held-out suites of ``sparse`` and ``dense``: seeds 1 and 2 (``suite_seed``).
"""

from __future__ import annotations

import zlib
from dataclasses import dataclass, field

TRAINING_SEED, VALIDATION_SEED = 10_000, 20_000
BENCHMARK_SIZE = 200  # held-out arenas per level


def name_seed(name: str) -> int:
    """A stable number from a level's name (CRC-32: the same on every machine and Python)."""
    return zlib.crc32(name.encode())


@dataclass(frozen=True)
class Level:
    """One benchmark level: the obstacles its generator draws and the seeds of its arenas.

    Attributes
    ----------
    n_static : (low, high)
        Static obstacles drawn, inclusive.
    radius, side : (low, high), cm
        A circle's radius and a box's sides.
    shapes : {kind: weight} or None
        The kinds drawn (``circle``, ``box``, ``wall``, ``ell``); None: circles (60 %) and boxes.
    cup : bool
        A U-shaped cup of thin walls across the line from start to goal.
    moving : (low, high) or None
        Moving circles crossing the arena.
    mover_speed : (low, high), cm/s
        A mover's speed.
    head_on : float
        The share of the movers (rounded) that drive along the line from goal to start, at the robot.
    movers_in_free_space : bool
        Each mover's track keeps clear of the static obstacles (a track that does not is drawn again).
    generator : str
        ``scatter`` (the shapes above in a 2.5 m square, ``sim.generate.generate_env``), ``narrow``
        (``sim.narrow.generate_narrow``) or ``office`` (``sim.generate.generate_office``).
    trained : bool
        Whether the fusion navigator's default tuning draws arenas of this level.
    held_out_seed : int or None
        The held-out benchmark's suite seed; None: ``1000 + name_seed(name) % 9000``.
    pool_offset : int or None
        Offset of the training and validation pools; None: ``2500 + 500 * (name_seed(name) % 15)``.
    suite_seed : int or None
        ``task=suite``'s own held-out seed; None: the suite is the benchmark's first arenas.
    """

    name: str
    n_static: tuple[int, int]
    radius: tuple[float, float] = (6.0, 15.0)
    side: tuple[float, float] = (10.0, 30.0)
    shapes: dict | None = field(default=None, hash=False)
    cup: bool = False
    moving: tuple[int, int] | None = None
    mover_speed: tuple[float, float] = (3.0, 8.0)
    head_on: float = 0.0
    movers_in_free_space: bool = False
    generator: str = "scatter"
    trained: bool = True
    held_out_seed: int | None = None
    pool_offset: int | None = None
    suite_seed: int | None = None

    def __post_init__(self):
        if self.held_out_seed is None:
            object.__setattr__(self, "held_out_seed", 1000 + name_seed(self.name) % 9000)
        if self.pool_offset is None:
            object.__setattr__(self, "pool_offset", 2500 + 500 * (name_seed(self.name) % 15))


def _levels(*levels: Level) -> dict[str, Level]:
    return {level.name: level for level in levels}


LEVELS = _levels(
    Level("sparse", (3, 5), held_out_seed=103, pool_offset=0, suite_seed=1),
    Level("dense", (8, 12), held_out_seed=101, pool_offset=500, suite_seed=2),
    Level(
        "cluttered",
        (8, 12),
        shapes={"circle": 0.35, "box": 0.25, "wall": 0.25, "ell": 0.15},
        held_out_seed=100,
        pool_offset=1000,
    ),
    Level("trap", (2, 4), cup=True, held_out_seed=104, pool_offset=1500),
    Level("moving", (8, 12), moving=(2, 4), held_out_seed=102, pool_offset=2000),
    # harder levels, which the shipped tuning has not seen
    Level("narrow", (0, 0), generator="narrow", trained=False),
    Level("office", (0, 0), generator="office", trained=False),
    Level(
        "crowd",
        (8, 12),
        moving=(8, 16),
        mover_speed=(4.0, 16.7),
        head_on=0.25,
        movers_in_free_space=True,
        trained=False,
    ),
)


def level(name: str) -> Level:
    """The level called ``name``; ValueError naming the known ones otherwise."""
    try:
        return LEVELS[str(name)]
    except KeyError:
        raise ValueError(f"level must be one of {', '.join(LEVELS)}, got {name!r}") from None

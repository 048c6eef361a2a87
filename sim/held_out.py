"""Held-out arenas the oracle solves: a level's held-out suite keeps a draw only when the oracle reaches its
goal, kinematically, with no collision; a draw it cannot solve is drawn again.

Arena ``i`` of suite seed ``k`` is drawn from seed ``k * 100_003 + i``; its redraws from that seed plus
``REDRAW_STRIDE`` times 1, 2, ..., within the suite's own block of seeds.  So an arena the oracle solves at
its first draw is the arena it always was.

Checking costs the oracle's plan and one episode per draw, so the accepted arenas are kept on disk, under
``$FWDO_CACHE_DIR`` (default ``~/.cache/fuzzy-wdo-lab``): one file per level and suite seed, keyed by the
hash of the code that draws and checks them (``CODE_FILES``).  A change to that code starts a new file.
"""

from __future__ import annotations

import hashlib
import os
import pickle
import tempfile
from dataclasses import dataclass
from functools import cache
from pathlib import Path

from .arena import Arena, ArenaError
from .episode import run_episode
from .generate import generate_env
from .oracle import OraclePolicy

REDRAW_STRIDE = 200  # the benchmark's arenas per level: redraws never meet another arena's seed
MAX_DRAWS = 50
CHECK_DT_S = 0.1  # the control step the check drives at (the simulator's default)
CODE_FILES = (
    "arena.py",
    "episode.py",
    "generate.py",
    "geometry.py",
    "kinematic.py",
    "levels.py",
    "maps.py",
    "narrow.py",
    "oracle.py",
    "oracle_search.py",
    "planner.py",
    "raycast.py",
)


@dataclass(frozen=True)
class Checked:
    """An accepted arena, the draws it took (1: the first was solved) and why each earlier draw failed."""

    arena: Arena
    draws: int
    causes: tuple[str, ...] = ()


@cache
def code_key() -> str:
    """A hash of the files that draw arenas and check them (12 hex digits)."""
    here = Path(__file__).parent
    digest = hashlib.sha256()
    for name in CODE_FILES:
        digest.update((here / name).read_bytes())
    return digest.hexdigest()[:12]


def cache_root() -> Path:
    """Where the lab keeps what it can always make again: ``$FWDO_CACHE_DIR``, else ~/.cache/fuzzy-wdo-lab."""
    default = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "fuzzy-wdo-lab"
    return Path(os.environ.get("FWDO_CACHE_DIR") or default)


def cache_dir() -> Path:
    """The held-out check's cache, under :func:`cache_root`."""
    return cache_root() / "held-out"


def oracle_failure(arena: Arena) -> str:
    """Why the oracle does not solve ``arena`` (one line), or "" when it reaches the goal with no collision."""
    policy = OraclePolicy(arena, CHECK_DT_S)
    metrics = run_episode(policy, arena, dt_s=CHECK_DT_S).metrics
    if metrics["reached"] and not metrics["collided"]:
        return ""
    if metrics["gave_up"]:
        return policy.reason
    return "collided" if metrics["collided"] else "timed out"


def check(level: str, seed: int) -> Checked:
    """The first draw from ``seed``, ``seed + REDRAW_STRIDE``, ... of ``level`` that the oracle solves."""
    causes = []
    for draw in range(MAX_DRAWS):
        arena = generate_env(seed + draw * REDRAW_STRIDE, level=level)
        cause = oracle_failure(arena)
        if not cause:
            return Checked(arena, draw + 1, tuple(causes))
        causes.append(f"{arena.name}: {cause}")
    raise ArenaError(f"{level}: no draw of {MAX_DRAWS} from seed {seed} that the oracle solves ({causes[-1]})")


def solved_suite(level: str, n: int, suite_seed: int, on_arena=None) -> list[Checked]:
    """Arenas 0..n-1 of ``level``'s suite ``suite_seed``, each the first draw the oracle solves, from the
    cache where it has them (``on_arena(i)`` after each one checked now, for progress)."""
    path = cache_dir() / f"{level}_{suite_seed}_{code_key()}.pkl"
    known = _read(path)
    missing = [i for i in range(n) if i not in known]
    for i in missing:
        known[i] = check(level, suite_seed * 100_003 + i)
        if on_arena:
            on_arena(i)
    if missing:
        _write(path, known)
    return [known[i] for i in range(n)]


def _read(path: Path) -> dict:
    try:
        with path.open("rb") as f:
            return pickle.load(f)
    except (OSError, EOFError, pickle.UnpicklingError):
        return {}


def _write(path: Path, checked: dict) -> None:
    """Merge ``checked`` into the file (another process may have added to it) by an atomic replace."""
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        merged = {**_read(path), **checked}
        with tempfile.NamedTemporaryFile("wb", dir=path.parent, delete=False, suffix=".tmp") as f:
            pickle.dump(merged, f)
        os.replace(f.name, path)
    except OSError:  # a cache that cannot be written: the next job checks again
        pass

"""User errors (a bad config value, a bad arena, impossible bounds) and the checks that raise them.

They end the job with one line on stderr, a non-zero exit and no traceback, before any MLflow run exists.
And a job told to stop."""

import math


class ConfigError(ValueError):
    pass


class TrackingError(RuntimeError):
    """The tracking store is unreachable or failed: one line naming it, a non-zero exit, no traceback."""


class Terminated(KeyboardInterrupt):
    """The job was sent SIGTERM (a scheduler's time limit, ``kill``): it ends as Ctrl-C ends it, its run KILLED."""


def positive(name: str, value, *, zero_ok: bool = False) -> None:
    """Raise ConfigError unless ``value`` is a finite number > 0 (>= 0 with ``zero_ok``)."""
    ok = isinstance(value, (int, float)) and math.isfinite(value) and (value >= 0 if zero_ok else value > 0)
    if not ok:
        raise ConfigError(f"{name} must be {'>= 0' if zero_ok else '> 0'} and finite, got {value!r}")


def at_least(name: str, value: int, low: int) -> None:
    if value < low:
        raise ConfigError(f"{name} must be >= {low}, got {value}")

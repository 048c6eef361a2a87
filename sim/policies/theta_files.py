"""Parameter vectors as flat YAML files: ``name: value`` for every parameter of a layout, in its order."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import yaml


def named_to_yaml(names, theta) -> str:
    """``theta`` (D,) as YAML, one ``name: value`` per entry of ``names`` (D,), in that order."""
    return yaml.safe_dump({n: float(v) for n, v in zip(names, np.asarray(theta, dtype=float))}, sort_keys=False)


def named_from_yaml(names, path, what: str) -> np.ndarray:
    """The parameters (D,) a file of :func:`named_to_yaml` holds; ValueError ("not ``what``") unless it names
    every one of ``names`` and nothing else, each finite."""
    data = yaml.safe_load(Path(path).read_text())
    if not isinstance(data, dict) or set(data) != set(names):
        missing = sorted(set(names) - set(data or {}))[:3]
        raise ValueError(f"not {what} (missing {missing}, ...)")
    theta = np.array([float(data[n]) for n in names])
    if not np.isfinite(theta).all():
        raise ValueError("non-finite parameter")
    return theta

"""The fusion navigator's parameters as files: a YAML map of every parameter by name, and its fuzzy system
as figures and a ``.fis`` export."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .fusion import fusion_layout, fusion_system
from .theta_files import named_from_yaml, named_to_yaml


def theta_to_yaml(theta) -> str:
    """``theta`` (D,) as YAML, ``name: value`` in the layout's order (:func:`fusion_layout`)."""
    return named_to_yaml(fusion_layout()[0], theta)


def theta_from_yaml(path) -> np.ndarray:
    """The parameters (D,) a file of :func:`theta_to_yaml` holds; ValueError unless it names every parameter
    and nothing else, each finite."""
    return named_from_yaml(fusion_layout()[0], path, "the fusion navigator's parameters")


def write_figures(theta, out: Path) -> list[Path]:
    """Its fuzzy system with ``theta``'s values, into the folder ``out``: the membership functions (over the
    hand-set ones when they differ), the avoidance weight over the nearest echo and the detour, and a
    ``.fis`` export.  Returns the three paths."""
    from fuzzy.fis import export_system_fis
    from fuzzy.plots import plot_system_membership, plot_system_surface

    system, hand_set = fusion_system()
    mine = np.asarray(theta, dtype=float)[: system.n_params]
    same = np.array_equal(mine, hand_set)
    fig = plot_system_membership(system, hand_set, None if same else mine, labels=("hand-set", "tuned"))
    fig.savefig(out / "membership.png", dpi=100)
    surface = plot_system_surface(system, mine, "near", "detour", "avoid", fixed={"mode": 0.0})
    surface.savefig(out / "surface_avoid.png", dpi=100)
    export_system_fis(system, mine, out / "fusion.fis", name="fusion")
    return [out / "membership.png", out / "surface_avoid.png", out / "fusion.fis"]

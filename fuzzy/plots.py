"""Figures of the controller: membership functions and the control surface."""

from __future__ import annotations

import numpy as np

from .engine import evaluate
from .membership import gbell
from .params import INPUT_RANGE_CM, INPUTS, OUTPUT_RANGE_CM_S, VARIABLES, terms_of, validate_theta

_TITLES = {
    "d_f": "front distance d_f",
    "d_l": "left distance d_l",
    "d_r": "right distance d_r",
    "m_r": "right wheel m_r",
    "m_l": "left wheel m_l",
}


def plot_membership(theta, compare=None, *, labels=("before", "after"), points: int = 400):
    """Membership functions of all five variables (the paper's Figs 2, 3, 6, 7).

    Parameters
    ----------
    theta : array_like (30,)
        The controller to draw (solid lines).
    compare : array_like (30,), optional
        A second controller overlaid dashed, e.g. the tuned one over the
        untuned: ``plot_membership(PAPER_INITIAL, PAPER_TUNED)``.
    labels : (str, str)
        Legend names of ``theta`` and ``compare``.

    Returns
    -------
    matplotlib.figure.Figure
    """
    from matplotlib.figure import Figure

    thetas = [validate_theta(theta)[0]] + ([validate_theta(compare)[0]] if compare is not None else [])
    fig = Figure(figsize=(12, 6.5))
    # fixed margins: a layout engine would re-draw the ten legends several times (about 1.5 s here)
    fig.subplots_adjust(left=0.06, right=0.98, bottom=0.08, top=0.95, wspace=0.28, hspace=0.38)
    axes = fig.subplots(2, 3).ravel()
    colours = ("tab:blue", "tab:orange")
    for ax, (i, var) in zip(axes, enumerate(VARIABLES)):
        lo, hi = INPUT_RANGE_CM if var in INPUTS else OUTPUT_RANGE_CM_S
        x = np.linspace(lo, hi, points)
        for j, th in enumerate(thetas):
            for t, term in enumerate(terms_of(var)):
                a, b, c = th[6 * i + 3 * t : 6 * i + 3 * t + 3]
                label = f"{term} ({labels[j]})" if compare is not None else term
                ax.plot(x, gbell(x, a, b, c), color=colours[t], ls="-" if j == 0 else "--", label=label)
        ax.set_title(_TITLES[var])
        ax.set_xlabel("cm" if var in INPUTS else "cm/s")
        ax.set_ylim(-0.02, 1.05)
        ax.set_ylabel("membership")
        ax.legend(fontsize=7, loc="center")
    axes[-1].axis("off")
    return fig


def plot_control_surface(theta, *, d_r_cm: float = 150.0, points: int = 60, **evaluate_kwargs):
    """Control surface m_r - m_l (cm/s; positive turns left) over d_f x d_l at fixed d_r.

    Returns
    -------
    matplotlib.figure.Figure
    """
    from matplotlib.figure import Figure

    grid = np.linspace(*INPUT_RANGE_CM, points)
    d_f, d_l = np.meshgrid(grid, grid, indexing="ij")
    x = np.stack([d_f.ravel(), d_l.ravel(), np.full(d_f.size, float(d_r_cm))], axis=-1)
    speeds = evaluate(theta, x, **evaluate_kwargs)
    turn = (speeds[:, 0] - speeds[:, 1]).reshape(d_f.shape)
    fig = Figure(figsize=(6, 5), layout="constrained")
    ax = fig.subplots()
    mesh = ax.pcolormesh(d_l, d_f, turn, cmap="coolwarm", shading="auto")
    fig.colorbar(mesh, ax=ax, label="m_r - m_l (cm/s), > 0 turns left")
    ax.set_xlabel("left distance d_l (cm)")
    ax.set_ylabel("front distance d_f (cm)")
    ax.set_title(f"control surface at d_r = {d_r_cm:g} cm")
    return fig


def plot_system_membership(system, theta, compare=None, *, labels=("before", "after"), points: int = 400):
    """Membership functions of every input of a :class:`fuzzy.system.FuzzySystem` (and of its outputs if
    Mamdani; a Sugeno system's rule constants are a table, not a curve).  ``compare``: a second parameter
    vector overlaid dashed.

    Returns
    -------
    matplotlib.figure.Figure
    """
    from matplotlib.figure import Figure

    tables = [system.tables(theta)] + ([system.tables(compare)] if compare is not None else [])
    variables = list(system.inputs) + (list(system.outputs) if system.kind == "mamdani" else [])
    cols = min(3, len(variables))
    rows = -(-len(variables) // cols)
    fig = Figure(figsize=(4 * cols, 3.2 * rows))
    fig.subplots_adjust(left=0.07, right=0.98, bottom=0.1, top=0.92, wspace=0.28, hspace=0.5)
    axes = np.atleast_1d(fig.subplots(rows, cols)).ravel()
    for ax, (k, var) in zip(axes, enumerate(variables)):
        x = np.linspace(var.low, var.high, points)
        for j, tab in enumerate(tables):
            for t, term in enumerate(var.terms):
                if k < len(system.inputs):
                    a, b, c = tab.in_params[0, k, t]
                else:
                    o = k - len(system.inputs)
                    a, b, c = _output_bell(system, tab, o, t)
                label = f"{term} ({labels[j]})" if compare is not None else term
                ax.plot(x, gbell(x, a, b, c), color=f"C{t}", ls="-" if j == 0 else "--", label=label)
        ax.set_title(var.name)
        ax.set_ylim(-0.02, 1.05)
        ax.legend(fontsize=7)
    for ax in axes[len(variables) :]:
        ax.axis("off")
    return fig


def _output_bell(system, tables, o: int, t: int):
    at = system.n_input_params + 3 * sum(len(v.terms) for v in system.outputs[:o]) + 3 * t
    return tables.theta[0, at : at + 3]


def plot_system_surface(system, theta, x_input: str, y_input: str, output: str, *, fixed=None, points: int = 60):
    """One output of a :class:`fuzzy.system.FuzzySystem` over two of its inputs, the others at ``fixed``
    (a mapping name -> value; default the middle of each range).

    Returns
    -------
    matplotlib.figure.Figure
    """
    from matplotlib.figure import Figure

    names = [v.name for v in system.inputs]
    fixed = dict(fixed or {})
    ix, iy, io = names.index(x_input), names.index(y_input), [v.name for v in system.outputs].index(output)
    gx = np.linspace(system.inputs[ix].low, system.inputs[ix].high, points)
    gy = np.linspace(system.inputs[iy].low, system.inputs[iy].high, points)
    xx, yy = np.meshgrid(gx, gy, indexing="ij")
    x = np.empty((xx.size, len(names)))
    for i, var in enumerate(system.inputs):
        x[:, i] = fixed.get(var.name, 0.5 * (var.low + var.high))
    x[:, ix], x[:, iy] = xx.ravel(), yy.ravel()
    z = system(theta, x)[:, io].reshape(xx.shape)
    fig = Figure(figsize=(6, 5), layout="constrained")
    ax = fig.subplots()
    mesh = ax.pcolormesh(xx, yy, z, cmap="viridis", shading="auto")
    fig.colorbar(mesh, ax=ax, label=output)
    ax.set_xlabel(x_input)
    ax.set_ylabel(y_input)
    rest = ", ".join(f"{n} = {x[0, i]:.3g}" for i, n in enumerate(names) if i not in (ix, iy))
    ax.set_title(f"{output} over {x_input} x {y_input}" + (f" ({rest})" if rest else ""))
    return fig


def plot_type2_membership(theta, *, membership: str = "bell_width", system=None, points: int = 300):
    """The footprints of every input term of an interval type-2 system (default ``fuzzy.it2sfls`` with
    ``membership``): the band between each term's lower and upper membership functions, filled.

    Returns
    -------
    matplotlib.figure.Figure
    """
    from matplotlib.figure import Figure

    from ._type2 import grade_interval
    from .type2 import MEMBERSHIPS, it2sfls

    system = it2sfls(membership=membership) if system is None else system
    tables = system.tables(theta)
    code = MEMBERSHIPS.index(system.membership)
    fig = Figure(figsize=(4 * len(system.inputs), 3.2))
    fig.subplots_adjust(left=0.07, right=0.98, bottom=0.15, top=0.88, wspace=0.28)
    for v, (ax, var) in enumerate(zip(np.atleast_1d(fig.subplots(1, len(system.inputs))), system.inputs)):
        x = np.linspace(var.low, var.high, points)
        for t, term in enumerate(var.terms):
            grades = np.array([grade_interval(xi, tables.in_params[0, v, t], code) for xi in x])
            ax.fill_between(x, grades[:, 0], grades[:, 1], color=f"C{t}", alpha=0.35, label=term)
            ax.plot(x, grades[:, 1], color=f"C{t}", lw=1)
            ax.plot(x, grades[:, 0], color=f"C{t}", lw=1, ls="--")
        ax.set_title(f"{var.name} (upper solid, lower dashed)", fontsize=9)
        ax.set_ylim(-0.02, 1.05)
        ax.legend(fontsize=7)
    return fig

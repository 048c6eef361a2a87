import numpy as np
from matplotlib.figure import Figure

from fuzzy import PAPER_INITIAL, PAPER_TUNED, plot_control_surface, plot_membership


def test_membership_figure_draws_every_term(tmp_path):
    fig = plot_membership(PAPER_INITIAL)
    axes = [ax for ax in fig.axes if ax.axison]
    assert isinstance(fig, Figure) and len(axes) == 5
    assert all(len(ax.lines) == 2 for ax in axes)
    overlay = plot_membership(PAPER_INITIAL, PAPER_TUNED)
    axes = [ax for ax in overlay.axes if ax.axison]
    assert all(len(ax.lines) == 4 for ax in axes)
    # the tuned m_l Low set is drawn from the tuned parameters (dashed line)
    low_after = [ln for ln in axes[4].lines if ln.get_linestyle() == "--"][0]
    x, y = low_after.get_data()
    assert np.isclose(y[np.argmin(abs(x - 5.96 - 3.97))], 0.5, atol=0.02)  # half height at c + a
    overlay.savefig(tmp_path / "mf.png")
    assert (tmp_path / "mf.png").stat().st_size > 10_000


def test_control_surface_turns_away_from_the_near_side():
    fig = plot_control_surface(PAPER_INITIAL, d_r_cm=150.0, points=30)
    mesh = fig.axes[0].collections[0]
    turn = np.asarray(mesh.get_array()).reshape(30, 30)  # [d_f, d_l]
    assert turn[-1, 0] < 0  # front far, left near: turn right (m_r < m_l)
    assert turn[-1, -1] > 0  # all far: rule 1 of Table 1 turns left

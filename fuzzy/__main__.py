"""``python -m fuzzy``: show the paper's controller (what exists before the pipeline).

Prints the untuned and published tuned parameters, the wheel speeds both give
in a few situations, and writes the membership-function figure, the control
surface and a MATLAB .fis file under ``outputs/fuzzy/``.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pandas as pd

from . import PAPER_INITIAL, PAPER_TUNED, Navigator, evaluate, export_fis, plot_control_surface, plot_membership
from .params import theta_to_table

SITUATIONS = {
    "open space, goal ahead": (150, 150, 150, 0.0),
    "open space, goal 30 deg left": (150, 150, 150, np.radians(30)),
    "wall ahead": (25, 150, 150, 0.0),
    "obstacle front-left": (150, 25, 150, 0.0),
    "obstacle front-right": (150, 150, 25, 0.0),
    "corridor, front blocked": (25, 30, 30, 0.0),
}


def main(out_dir: str = "outputs/fuzzy") -> int:
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    print("T1-SFLS of the paper (fuzzy/); tuning and driving it: `python -m pipeline` (README).\n")
    both = pd.concat(
        {
            "before (Tables 2-3)": theta_to_table(PAPER_INITIAL),
            "after, published (Tables 4-5)": theta_to_table(PAPER_TUNED),
        },
        axis=1,
    )
    print(both.to_string(), "\n")
    rows = []
    x = np.array([s[:3] for s in SITUATIONS.values()], float)
    bearing = np.array([s[3] for s in SITUATIONS.values()])
    obs = {
        "d_f": x[:, 0],
        "d_l": x[:, 1],
        "d_r": x[:, 2],
        "goal_bearing_rad": bearing,
        "goal_distance_cm": np.full(len(x), 100.0),
    }
    for label, theta in (("T1-SFLS", PAPER_INITIAL), ("Fuzzy-WDO (published)", PAPER_TUNED)):
        plain = evaluate(theta, x)
        v_r, v_l = Navigator(theta)(obs)
        for name, p, r, l in zip(SITUATIONS, plain, v_r, v_l):  # noqa: E741 - r, l: the wheels
            rows.append(
                {
                    "controller": label,
                    "situation": name,
                    "Table 1 m_r": p[0],
                    "Table 1 m_l": p[1],
                    "navigator v_r": r,
                    "navigator v_l": l,
                }
            )
    print(pd.DataFrame(rows).round(2).to_string(index=False), "\n")
    plot_membership(PAPER_INITIAL, PAPER_TUNED, labels=("Tables 2-3", "Tables 4-5")).savefig(
        out / "membership.png", dpi=110
    )
    plot_control_surface(PAPER_INITIAL).savefig(out / "control_surface.png", dpi=110)
    export_fis(PAPER_INITIAL, out / "paper_initial.fis", name="paper_initial")
    export_fis(PAPER_TUNED, out / "paper_tuned.fis", name="paper_tuned")
    print(f"wrote {out}/membership.png, control_surface.png, paper_initial.fis, paper_tuned.fis")
    return 0


if __name__ == "__main__":
    sys.exit(main())

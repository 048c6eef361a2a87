"""The fusion navigator on 6 m x 6 m offices (``sim.generate_office``): success and SPL over offices not in
the repository, beside TangentBug, and each office file of ``conf/env``, on this machine.

    python bench/office_bench.py [N]

N offices from seeds 1000.. (default 100; the repository's files are seeds 1-3), kinematic, ``groups``
sensing, the arenas' 300 s.  Rows: the shipped tuned values (``presets/fusion_wdo.yaml``), the hand-set
values, the shipped values without boundary following, TangentBug.  The figure
``docs/img/office.png`` is the shipped navigator's paths on the three office files.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from pipeline.controllers import SHIPPED_DIR, FusionController  # noqa: E402
from sim import generate_office, load_env, rollout, run_episode  # noqa: E402
from sim.plots import plot_episodes  # noqa: E402
from sim.policies import FusionPolicy, TangentBugPolicy  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def summary(table) -> str:
    reached = table.outcome.eq("reached")
    ratio = table.path_ratio[reached].median() if reached.any() else float("nan")
    counts = ", ".join(f"{k} {v}" for k, v in table.outcome.value_counts().items() if k != "reached")
    return f"{100 * reached.mean():5.1f} %  SPL {table.spl.mean():.3f}  path/optimal median {ratio:.2f}  {counts}"


def main(n: int) -> None:
    shipped = FusionController.theta_from_file(SHIPPED_DIR / "fusion_wdo.yaml")
    offices = [generate_office(1000 + i) for i in range(n)]
    rows = {
        "fusion_wdo (shipped)": FusionPolicy(shipped),
        "fusion (hand-set)": FusionPolicy(),
        "fusion_wdo without following": FusionPolicy(shipped, boundary_following=False),
        "TangentBug": TangentBugPolicy(),
    }
    print(f"{n} offices, seeds 1000-{999 + n}:")
    for label, policy in rows.items():
        start = time.perf_counter()
        table = rollout(policy, offices, np.arange(n))
        print(f"  {label:30s} {summary(table)}  ({time.perf_counter() - start:.1f} s)")
    files = [load_env(str(ROOT / "conf" / "env" / f"office_{seed}.yaml")) for seed in (1, 2, 3)]
    fig, axes = plt.subplots(1, 3, figsize=(15, 5.2))
    print("the office files, fusion_wdo:")
    for arena, ax in zip(files, axes):
        episode = run_episode(FusionPolicy(shipped), arena)
        m = episode.metrics
        print(
            f"  {arena.name}: reached {bool(m['reached'])}, path {m['path_length_cm']:.0f} cm against the "
            f"optimal {m['optimal_length_cm']:.0f}, SPL {m['spl']:.3f}, {m['time_s']:.1f} s"
        )
        plot_episodes(arena, [episode], ["fusion_wdo"], ax=ax)
        ax.set_title(f"{arena.name}: SPL {m['spl']:.2f}")
    fig.tight_layout()
    out = ROOT / "docs" / "img" / "office.png"
    fig.savefig(out, dpi=80)
    print(f"wrote {out.relative_to(ROOT)}")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 100)

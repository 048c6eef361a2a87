"""``python -m pipeline --help``: the menu, read from the config folder and the levels, not written twice.

Hydra's help template (``conf/hydra/help/menu.yaml``) is ``${menu:}``, this module's resolver.  Internal
entries stay out: options whose name starts with ``_``, the ``schema/*`` groups, ``maps`` (files an arena
names) and Hydra's own groups.
"""

from __future__ import annotations

import functools
import textwrap
from pathlib import Path

import yaml

from .arenas import CONF_DIR
from .config import TASKS

WIDTH = 100
EXAMPLES = (
    (
        "the quick start: Fuzzy-WDO tuned, then driven in the walls arena",
        "python -m pipeline env=walls controller=fwdo",
    ),
    ("Table 6 as a sweep, then its table", "python -m pipeline experiment=table6 && python -m pipeline task=report"),
    (
        "the shipped fusion navigator on the narrow level's held-out arenas",
        "python -m pipeline task=suite suite.level=narrow controller=fusion_wdo sim=kinematic",
    ),
)
GROUPS = (  # (group, heading, the key of each option's one line: a yaml key, else the file's first comment)
    ("controller", "Controllers (controller=NAME: its label)", "label"),
    ("env", "Arenas (env=NAME)", "figure"),
    ("experiment", "Experiments (experiment=NAME: a sweep; then task=report makes what it names)", None),
    ("sim", "Simulators (sim=NAME)", None),
    ("optimiser", "Tuners (optimiser=NAME)", None),
    ("tuning", "Tuning budgets (tuning=NAME)", None),
    ("episodes", "Episodes (episodes=NAME)", None),
)


def first_sentence(path: Path) -> str:
    """The first sentence (or clause, up to a ``;``) of a config file's opening comment, after any ``@package``."""
    lines = []
    for line in path.read_text().splitlines():
        if not line.startswith("#"):
            break
        if "@package" not in line:
            lines.append(line.lstrip("# ").rstrip())
    text = " ".join(lines)
    for stop, keep in ((". ", 1), ("; ", 0)):
        if (end := text.find(stop)) >= 0:
            text = text[: end + keep]
    return text


def option_line(path: Path, key: str | None) -> str:
    """What the menu says of one option: its ``key`` (a label, a figure) when it has one, else its comment."""
    if key is not None:
        value = (yaml.safe_load(path.read_text()) or {}).get(key)
        if value:
            return str(value)
    return first_sentence(path)


def section(heading: str, rows: list[tuple[str, str]]) -> list[str]:
    """A heading, then one ``name  text`` row per entry, the text wrapped under itself in at most two lines."""
    pad = max(len(name) for name, _ in rows) + 2
    out = [heading]
    for name, text in rows:
        wrapped = textwrap.wrap(textwrap.shorten(text, 2 * (WIDTH - pad - 2), placeholder=" ..."), WIDTH - pad - 2)
        wrapped = wrapped or [""]
        out.append(f"  {name.ljust(pad)}{wrapped[0]}")
        out += [" " * (pad + 2) + more for more in wrapped[1:]]
    return out + [""]


def group_rows(group: str, key: str | None, conf_dir: Path = CONF_DIR) -> list[tuple[str, str]]:
    """(option, its line) for every option of ``group`` but the internal ones (a name starting with ``_``)."""
    files = sorted(p for p in (conf_dir / group).glob("*.yaml") if not p.name.startswith("_"))
    return [(p.stem, option_line(p, key)) for p in files]


@functools.cache  # Hydra resolves the help template with every config it composes: a sweep's jobs ask again and again
def menu() -> str:
    """The whole help text."""
    from sim.levels import LEVELS

    lines = ["python -m pipeline [group=NAME ...] [key=value ...]   (several values and -m: a sweep)", ""]
    lines += section("Tasks (task=NAME; run by default)", list(TASKS.items()))
    for group, heading, key in GROUPS:
        lines += section(heading, group_rows(group, key))
    trained = ", ".join(name for name, level in LEVELS.items() if level.trained)
    held = ", ".join(name for name, level in LEVELS.items() if not level.trained)
    lines += section("Levels (suite.level=NAME)", [("tuned on", trained), ("never tuned on", held)])
    lines += ["Examples"]
    for what, command in EXAMPLES:
        lines += [f"  # {what}", f"  {command}"]
    lines += ["", "The whole config with its defaults: python -m pipeline --cfg job   (Hydra's flags: --hydra-help)"]
    return "\n".join(lines).replace("$", "$$")  # Hydra reads the template with string.Template

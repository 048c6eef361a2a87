"""docs/quickstart.md read as tests read it: its parts, each a list of (commands, the output shown after them)."""

from __future__ import annotations

import re
import shlex
from dataclasses import dataclass
from pathlib import Path

PAGE = Path(__file__).parents[1] / "docs" / "quickstart.md"
FENCE = re.compile(r"```(\w+)\n(.*?)```", re.S)


@dataclass
class Step:
    script: str  # the bash blocks since the last output shown, as one script
    shown: str  # the output shown after them


def part(title: str) -> list[Step]:
    """The steps of the part whose heading starts with ``title`` (after its number)."""
    for text in PAGE.read_text().split("\n## ")[1:]:
        if text.split(". ", 1)[-1].startswith(title):
            steps, script = [], []
            for kind, body in FENCE.findall(text):
                if kind == "bash":
                    script.append(body)
                elif kind == "text":
                    steps.append(Step("\n".join(script), body))
                    script = []
            return steps
    raise KeyError(title)


def pipeline_args(script: str) -> list[list[str]]:
    """The arguments of each ``python -m pipeline`` command of ``script``."""
    return [shlex.split(line)[3:] for line in script.splitlines() if line.startswith("python -m pipeline")]


SHOWN = re.compile(  # what differs between machines and runs (a sweep folder, its name; numbers at a tiny budget)
    r"(?P<id>[0-9a-f]{32})|(?P<stamp>\d{4}-\d\d-\d\d_\d\d-\d\d-\d\d)|(?P<path>/home/me/lab[^\s;,]*)|(?P<number>-?\d+(\.\d+)?)"
)
ANY = {"id": "[0-9a-f]{32}", "stamp": r"[\w.-]+", "path": r"[^\s;,]+", "number": r"-?[\d.]+"}


def pattern(line: str, numbers: bool) -> re.Pattern:
    """A shown line (its spaces collapsed) as a pattern: any run id, sweep folder and path; any number too unless
    ``numbers``."""
    line, parts, at = " ".join(line.split()), [], 0
    for found in SHOWN.finditer(line):
        parts.append(re.escape(line[at : found.start()]))
        kind = found.lastgroup
        parts.append(re.escape(found.group()) if kind == "number" and numbers else ANY[kind])
        at = found.end()
    return re.compile("".join(parts) + re.escape(line[at:]))


def missing(shown: str, printed: str, *, numbers: bool = True) -> list[str]:
    """The lines of ``shown`` that ``printed`` lacks, in order (each found after the one before it)."""
    lines, at, lacking = printed.splitlines(), 0, []
    for line in filter(str.strip, shown.splitlines()):
        want = pattern(line, numbers)
        found = next((i for i in range(at, len(lines)) if want.fullmatch(" ".join(lines[i].split()))), None)
        if found is None:
            lacking.append(line)
        else:
            at = found + 1
    return lacking


def ui_command() -> list[str]:
    """The page's ``mlflow ui`` command."""
    (line,) = [
        line
        for _, body in FENCE.findall(PAGE.read_text())
        for line in body.splitlines()
        if line.startswith("mlflow ui")
    ]
    return shlex.split(line)

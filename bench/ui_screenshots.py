"""MLflow's UI as a user sees the lab's runs: a sweep into a new store, the UI on 127.0.0.1, and headless
Chromium screenshots of the runs table and of a compare view of two tuned runs.

    python bench/ui_screenshots.py [OUT_DIR]        # default docs/img; needs Debian's chromium

Prints what it ran and the screenshots' paths.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path
from urllib.parse import quote

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))
from servers import MlflowServer  # noqa: E402

TINY = ["tuning.pop_size=4", "tuning.max_iter=2", "tuning.training.arenas=[walls]", "tuning.training.sparse=0"]
FLAGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--hide-scrollbars",
    "--virtual-time-budget=20000",
]


def pipeline(uri: str, work: Path, *overrides: str) -> None:
    env = {**os.environ, "MLFLOW_TRACKING_URI": uri}
    dirs = [f"hydra.run.dir={work / 'run'}", f"hydra.sweep.dir={work / 'sweep'}", f"checkpoints={work / 'ckpt'}"]
    cmd = [sys.executable, "-m", "pipeline", *overrides, *dirs]
    print("$", " ".join(cmd[1:]))
    subprocess.run(cmd, cwd=ROOT, env=env, check=True, stdout=subprocess.DEVNULL)


def screenshot(url: str, path: Path, profile: Path, height: int = 1000) -> None:
    browser = shutil.which("chromium") or shutil.which("chromium-browser")
    if browser is None:
        sys.exit("error: no chromium (Debian: apt-get install chromium)")
    cmd = [browser, *FLAGS, f"--window-size=1600,{height}", f"--user-data-dir={profile}", f"--screenshot={path}", url]
    subprocess.run(cmd, check=True, capture_output=True, timeout=120)
    print(f"{path}  <- {url}")


def main() -> None:
    out = Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "docs" / "img"
    out.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        store = f"sqlite:///{work / 'mlflow.db'}"
        pipeline(store, work, "-m", "env=walls,obstacles", "controller=t1sfls,fwdo", "sim=kinematic", *TINY)
        pipeline(store, work, "env=walls", "controller=fwdo", "sim=kinematic", "optimiser=pso", *TINY)
        with MlflowServer(store, work / "artifacts") as server:
            from mlflow.tracking import MlflowClient

            client = MlflowClient(server.uri)
            exp = client.get_experiment_by_name("fuzzy-wdo").experiment_id
            tuned = client.search_runs([exp], filter_string="tags.tuned = 'here'", order_by=["attributes.start_time"])
            base = f"{server.uri}/#/experiments/{exp}"
            screenshot(f"{base}/runs", out / "mlflow_runs.png", work / "profile1", 700)
            runs = json.dumps([r.info.run_id for r in tuned[-2:]])
            compare = f"{server.uri}/#/compare-runs?runs={quote(runs)}&experiments={quote(json.dumps([exp]))}"
            screenshot(compare, out / "mlflow_compare.png", work / "profile2", 2600)


if __name__ == "__main__":
    main()

"""docs/quickstart.md: its commands run as written and print what it shows.  Its first and last parts (the paper
sweep, the benchmark) run in tests/test_experiments.py, at a tiny budget."""

from __future__ import annotations

import os
import signal
import subprocess
import sys

import pytest
import quickstart
from servers import empty_store, free_port, wait_healthy

pytestmark = pytest.mark.slow


def run(script: str, cwd, uri: str) -> subprocess.CompletedProcess:
    """A bash script of the page in ``cwd``, its ``python`` this test's, into the store ``uri``."""
    env = {**os.environ, "MLFLOW_TRACKING_URI": uri, "PATH": f"{os.path.dirname(sys.executable)}:{os.environ['PATH']}"}
    return subprocess.run(["bash", "-e", "-c", script], cwd=cwd, env=env, capture_output=True, text=True)


def test_your_own_arena_and_controller_print_what_the_page_shows_and_the_ui_serves_their_runs(tmp_path):
    uri = empty_store(f"sqlite:///{tmp_path / 'mlflow.db'}")
    for title in ("Your own arena", "Your own controller"):
        for step in quickstart.part(title):
            done = run(step.script, tmp_path, uri)
            assert done.returncode == 0, done.stderr[-3000:]
            assert quickstart.missing(step.shown, done.stdout) == [], done.stdout
    ui = quickstart.ui_command()
    assert ui[:3] == ["mlflow", "ui", "--backend-store-uri"] and ui[3] == "sqlite:///outputs/mlflow.db"
    port = free_port()  # the page's command on the test's store, on a free port
    command = [os.path.join(os.path.dirname(sys.executable), "mlflow"), *ui[1:3], uri, "--host", "127.0.0.1"]
    env = {**os.environ, "MLFLOW_SERVER_ENABLE_JOB_EXECUTION": "false"}
    server = subprocess.Popen(
        [*command, "--port", str(port)],
        env=env,
        cwd=tmp_path,
        start_new_session=True,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    try:
        wait_healthy(f"http://127.0.0.1:{port}", server)
        from mlflow.tracking import MlflowClient

        client = MlflowClient(f"http://127.0.0.1:{port}")
        (experiment,) = [e for e in client.search_experiments() if e.name != "Default"]
        shown = {r.data.tags["controller_label"] for r in client.search_runs([experiment.experiment_id])}
    finally:
        os.killpg(server.pid, signal.SIGTERM)
        server.wait(30)
    assert shown == {"T1-SFLS", "Fusion-WDO", "Cautious (mine)", "Potential field"}


def test_a_bad_setting_of_your_own_controller_fails_in_one_line(tmp_path):
    uri = empty_store(f"sqlite:///{tmp_path / 'mlflow.db'}")
    (arena,) = [s.script for s in quickstart.part("Your own arena")[:1]]
    (controller,) = [s.script for s in quickstart.part("Your own controller")]
    files = "\n".join(line for line in (arena + "\n" + controller).splitlines() if not line.startswith("python"))
    bad = (
        'python -m pipeline "hydra.searchpath=[file://$PWD/my_lab]" controller=cautious controller.settings.near_cm=-1'
    )
    done = run(files + "\n" + bad, tmp_path, uri)
    assert done.returncode == 2 and done.stderr.strip().splitlines() == [
        "error: controller 'cautious' (my_policies.Cautious): speed_cm_s must be in (0, 30] and near_cm > 0, "
        "got 10.0, -1"
    ]

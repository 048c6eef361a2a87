"""The pipeline end to end: `python -m pipeline ...` in child processes (tests/forked.py), each into its own store."""

from __future__ import annotations

import re
import tempfile
from pathlib import Path

import forked
import pytest
from servers import MlflowServer, empty_store

ROOT = Path(__file__).parents[1]
TINY = [
    "tuning.pop_size=4",
    "tuning.max_iter=2",
    "tuning.training.arenas=[walls]",
    "tuning.training.sparse=0",
    "tuning.training.starts_per_arena=1",
]


def pipeline(tmp_path, *overrides, uri=None, multirun=False, pythonpath=None, store=True):
    """``python -m pipeline`` to its end, forked from this process (``tests/forked.py``), into ``uri`` (default: a
    store in ``tmp_path``, made empty first unless ``store`` is false: for a test that checks the job made
    none)."""
    uri = uri or f"sqlite:///{tmp_path / 'mlflow.db'}"
    uri = empty_store(uri) if store else uri
    dirs = [
        f"hydra.run.dir={tmp_path / 'run'}",
        f"hydra.sweep.dir={tmp_path / 'sweep'}",
        f"checkpoints={tmp_path / 'checkpoints'}",
    ]
    given = {o.split("=")[0] for o in overrides}
    if "animation" not in given and not multirun:
        overrides = (*overrides, "animation=false")  # a GIF costs a single job 4 s: only the tests of it make one
    args = [*(["-m"] if multirun else []), *overrides, *(d for d in dirs if d.split("=")[0] not in given)]
    env = {"MLFLOW_TRACKING_URI": uri}
    return forked.run(args, env, tmp_path / "streams", pythonpath=str(pythonpath) if pythonpath else None)


def launch(*args, uri: str, env=None, folder: Path | None = None) -> forked.Child:
    """``python -m pipeline ARGS`` started (forked) into the store ``uri`` (``env``: more variables), for a test
    that waits on it, signals it or starts others beside it; its streams kept in ``folder`` (default: a new
    temporary one)."""
    folder = folder or Path(tempfile.mkdtemp(prefix="pipeline-streams-"))
    return forked.launch(args, {"MLFLOW_TRACKING_URI": uri, **(env or {})}, folder)


def runs(uri, experiment="fuzzy-wdo"):
    from mlflow.tracking import MlflowClient

    client = MlflowClient(uri)
    exp = client.get_experiment_by_name(experiment)
    return [] if exp is None else client.search_runs([exp.experiment_id], order_by=["attributes.start_time ASC"])


@pytest.mark.slow
def test_a_job_leaves_one_finished_run_with_params_metrics_tags_and_artifacts(tmp_path):
    done = pipeline(tmp_path, "env=walls", "controller=t1sfls", "sim=kinematic")
    assert done.returncode == 0, done.stderr
    assert "path_length_cm" in done.stdout
    uri = f"sqlite:///{tmp_path / 'mlflow.db'}"
    (run,) = runs(uri)
    assert run.info.status == "FINISHED"
    assert run.data.params["controller.name"] == "t1sfls" and run.data.params["env.name"] == "walls"
    assert run.data.metrics["reached"] == 1.0 and run.data.metrics["path_length_cm"] > 0
    assert run.data.tags["controller"] == "t1sfls" and run.data.tags["env"] == "walls"
    assert run.data.tags["figure"].startswith("Figs 9 and 19") and run.data.tags["git_commit"]
    from mlflow.tracking import MlflowClient

    artifacts = {a.path for a in MlflowClient(uri).list_artifacts(run.info.run_id)}
    assert {
        "config.yaml",
        "episodes.csv",
        "trajectory.png",
        "membership.png",
        "theta.yaml",
        "trajectories",
    } <= artifacts


@pytest.mark.slow
def test_the_same_command_twice_gives_the_same_metrics(tmp_path):
    args = [
        "env=dynamic",
        "controller=t1sfls",
        "sim=pybullet",
        "episodes.count=2",
        "episodes.jitter_cm=5",
        "episodes.noise_sd_cm=1",
    ]
    for _ in range(2):
        assert pipeline(tmp_path, *args).returncode == 0
    first, second = runs(f"sqlite:///{tmp_path / 'mlflow.db'}")
    assert first.data.metrics == second.data.metrics
    assert first.data.metrics["episodes"] == 2.0


@pytest.mark.slow
def test_fwdo_tunes_once_then_reuses_and_params_from_loads_any_run(tmp_path):
    uri = f"sqlite:///{tmp_path / 'mlflow.db'}"
    args = ["env=walls", "controller=fwdo", "sim=kinematic", *TINY]
    assert pipeline(tmp_path, *args).returncode == 0
    assert pipeline(tmp_path, *args).returncode == 0
    tuned, reused = runs(uri)
    assert tuned.data.tags["tuned"] == "here" and reused.data.tags["tuned"] == "reused"
    assert reused.data.tags["params_from"] == tuned.info.run_id
    assert reused.data.metrics["path_length_cm"] == tuned.data.metrics["path_length_cm"]
    from mlflow.tracking import MlflowClient

    history = MlflowClient(uri).get_metric_history(tuned.info.run_id, "tune_best_cost")
    assert len(history) == 3  # the initial population and two iterations
    assert all(b.value <= a.value for a, b in zip(history, history[1:]))
    given = pipeline(
        tmp_path, "env=obstacles", "controller=fwdo", "sim=kinematic", f"controller.params_from={tuned.info.run_id}"
    )
    assert given.returncode == 0, given.stderr
    assert runs(uri)[-1].data.tags["params_from"] == tuned.info.run_id
    # another seed is another tuning key: it tunes again
    assert pipeline(tmp_path, *args, "seed=1").returncode == 0
    assert runs(uri)[-1].data.tags["tuned"] == "here"


@pytest.mark.slow
def test_it2_fwdo_tunes_its_footprints_and_logs_them(tmp_path):
    uri = f"sqlite:///{tmp_path / 'mlflow.db'}"
    result = pipeline(tmp_path, "env=walls", "controller=it2_fwdo", "sim=kinematic", *TINY)
    assert result.returncode == 0, result.stderr
    (run,) = runs(uri)
    assert run.data.tags["tuned"] == "here" and run.data.params["controller.type_reduction"] == "karnik_mendel"
    footprints = [float(run.data.params[f"theta.{v}.{t}.fou"]) for v in ("d_f", "d_l", "d_r") for t in ("near", "far")]
    assert all(0.0 <= f <= 0.95 for f in footprints) and len(set(footprints)) > 1  # tuned, not the start's 0.2


FUSION_TINY = [
    "tuning.fusion.pop_size=3",
    "tuning.fusion.max_iter=1",
    "tuning.fusion.seeds=[0]",
    "tuning.fusion.training_per_level=1",
    "tuning.fusion.validation_per_level=1",
    "tuning.training.arenas=[walls]",
]


@pytest.mark.slow
def test_fusion_wdo_tune_tunes_once_on_every_level_then_reuses(tmp_path):
    uri = f"sqlite:///{tmp_path / 'mlflow.db'}"
    args = ["env=obstacles", "controller=fusion_wdo_tune", "sim=kinematic", *FUSION_TINY]
    assert pipeline(tmp_path, *args).returncode == 0
    assert pipeline(tmp_path, *args).returncode == 0
    tuned, reused = runs(uri)
    assert tuned.data.tags["tuned"] == "here" and reused.data.tags["tuned"] == "reused"
    assert reused.data.metrics["path_length_cm"] == tuned.data.metrics["path_length_cm"]
    # the paper's arena plus one of every benchmark level; 3 candidates x 2 populations
    assert tuned.data.metrics["tune_training_pairs"] == 6 and tuned.data.metrics["tune_evaluations"] == 6
    from mlflow.tracking import MlflowClient

    from pipeline.controllers import FusionController
    from sim.policies.fusion import fusion_layout

    client = MlflowClient(uri)
    artifacts = {a.path for a in client.list_artifacts(tuned.info.run_id)}
    assert {"membership.png", "surface_avoid.png", "fusion.fis", "theta.yaml"} <= artifacts
    fis = Path(client.download_artifacts(tuned.info.run_id, "fusion.fis", str(tmp_path))).read_text()
    assert "Type='sugeno'" in fis and "NumInputs=3" in fis and "NumRules=7" in fis
    path = client.download_artifacts(tuned.info.run_id, "tuned_theta.yaml", str(tmp_path))
    theta = FusionController.theta_from_file(path)
    _, start, lower, upper = fusion_layout()
    assert theta.shape == start.shape and (lower <= theta).all() and (theta <= upper).all()
    crmse = pipeline(tmp_path, *args, "tuning.fitness=crmse")
    assert crmse.returncode != 0 and "tunes by rollout" in crmse.stderr and len(runs(uri)) == 2


@pytest.mark.slow
@pytest.mark.parametrize(
    "overrides, message",
    [
        (["controller.gian=2"], "gian"),  # misspelt key (Hydra)
        (["+controller.gain=2"], "controller.gain: Key 'gain' not in 'FuzzyController'"),  # a key no option has
        (["seed=abc"], "seed"),  # wrong type (Hydra)
        (["tuning.pop_size=1"], "tuning.pop_size must be >= 2"),
        (["env=nowhere"], "nowhere"),  # unknown arena (Hydra)
        (["controller.params_from=0123456789abcdef"], "controller.params_from"),
        (["tuning.training.arenas=[atlantis]"], "unknown arena 'atlantis'"),
    ],
)
def test_bad_configs_fail_with_one_clear_line_and_no_run(tmp_path, overrides, message):
    done = pipeline(tmp_path, "controller=fwdo", "sim=kinematic", *overrides)
    assert done.returncode != 0
    assert message in done.stderr
    assert "Traceback" not in done.stderr
    assert not (tmp_path / "mlflow.db").exists() or runs(f"sqlite:///{tmp_path / 'mlflow.db'}") == []


def test_a_bad_setting_on_the_command_line_is_one_line_exit_2_and_no_run(tmp_path):
    done = pipeline(tmp_path, "controller=fwdo", "sim=kinematic", "tuning.pop_size=1", store=False)
    assert done.returncode == 2 and done.stderr.strip() == "error: tuning.pop_size must be >= 2, got 1"
    assert not (tmp_path / "mlflow.db").exists()


@pytest.mark.slow
def test_a_sweep_with_a_value_that_does_not_compose_fails_before_any_job(tmp_path):
    done = pipeline(tmp_path, "env=walls,nowhere", "controller=t1sfls", "sim=kinematic", multirun=True)
    assert done.returncode == 2, done.stderr[-2000:]
    assert "nowhere" in done.stderr and "Traceback" not in done.stderr
    (parent,) = runs(f"sqlite:///{tmp_path / 'mlflow.db'}")  # no job ran; the sweep's run is not left RUNNING
    assert parent.data.tags["kind"] == "sweep" and parent.info.status == "FAILED"
    assert "nowhere" in parent.data.tags["error"]


@pytest.mark.slow
@pytest.mark.slow
def test_a_sweep_whose_job_fails_ends_its_parent_run_failed(tmp_path):
    bad = tmp_path / "arenas"
    bad.mkdir()
    (bad / "a.yaml").write_text("name: a\narena: {width: 100, height: 100}\n")  # no start, no goal
    sweep = ["task=suite", f"suite.dir={bad}", "controller=straight,apf", "sim=kinematic"]
    done = pipeline(tmp_path, *sweep, multirun=True)
    assert done.returncode == 2 and "start" in done.stderr.strip().splitlines()[-1]
    (parent,) = [r for r in runs(f"sqlite:///{tmp_path / 'mlflow.db'}") if r.data.tags.get("kind") == "sweep"]
    assert parent.info.status == "FAILED" and parent.data.tags["error"] == "a job exited with status 2"


def test_a_multirun_is_a_parent_run_with_its_jobs_as_children(tmp_path):
    done = pipeline(tmp_path, "env=walls,ref24_many", "controller=t1sfls", "sim=kinematic", multirun=True)
    assert done.returncode == 0, done.stderr
    found = runs(f"sqlite:///{tmp_path / 'mlflow.db'}")
    (parent,) = [r for r in found if r.data.tags.get("kind") == "sweep"]
    children = [r for r in found if r.data.tags.get("mlflow.parentRunId") == parent.info.run_id]
    assert parent.info.status == "FINISHED" and parent.data.tags["jobs"] == "2"
    assert parent.data.tags["experiment"] == "" and parent.data.tags["tables"] == ""  # an ad-hoc sweep: no table
    assert sorted(c.data.tags["env"] for c in children) == ["ref24_many", "walls"]
    assert "sweep sweep: 2 jobs" in done.stdout and "[1/2] run " in done.stdout and "[2/2] run " in done.stdout
    assert f"sweep sweep: 2 of 2 jobs FINISHED, under run {parent.info.run_id}" in done.stdout
    note = parent.data.tags["mlflow.note.content"]  # the description the UI shows
    assert "python -m pipeline -m" in note and "env=walls,ref24_many" in note
    names = [c.info.run_name for c in children]
    assert len(set(names)) == 2 and all(n.startswith("T1-SFLS · ") and " · kinematic · seed 0 · #" in n for n in names)


def user_arena(tmp_path, name: str, body: str) -> str:
    """Write ``DIR/env/NAME.yaml`` and return the override that puts DIR on Hydra's search path."""
    arenas = tmp_path / "extra" / "env"
    arenas.mkdir(parents=True, exist_ok=True)
    (arenas / f"{name}.yaml").write_text(f"name: {name}\n{body}")
    return f"hydra.searchpath=[file://{tmp_path / 'extra'}]"


@pytest.mark.slow
def test_a_bad_arena_file_names_file_entry_and_fault(tmp_path):
    searchpath = user_arena(
        tmp_path,
        "bad",
        "arena: {width: 200, height: 200}\nstart: {x: 20, y: 20}\n"
        "goal: {x: 180, y: 180}\nobstacles:\n  - {type: circle, x: 100, y: 100, r: -3}\n",
    )
    done = pipeline(tmp_path, "env=bad", searchpath, "controller=t1sfls", "sim=kinematic")
    assert done.returncode == 2
    assert "env 'bad'" in done.stderr and "obstacles[0]" in done.stderr and "Traceback" not in done.stderr
    assert not (tmp_path / "mlflow.db").exists() or runs(f"sqlite:///{tmp_path / 'mlflow.db'}") == []


@pytest.mark.slow
def test_a_user_arena_by_search_path_runs_and_trains(tmp_path):
    searchpath = user_arena(
        tmp_path,
        "mine",
        "arena: {width: 200, height: 150}\nstart: {x: 20, y: 20}\n"
        "goal: {x: 180, y: 120}\nobstacles:\n  - {type: circle, x: 60, y: 110, r: 8}\n",
    )
    done = pipeline(tmp_path, "env=mine", searchpath, "controller=t1sfls", "sim=kinematic")
    assert done.returncode == 0, done.stderr
    assert runs(f"sqlite:///{tmp_path / 'mlflow.db'}")[0].data.tags["env"] == "mine"
    trained = pipeline(tmp_path, "task=tune", searchpath, *TINY, "tuning.training.arenas=[mine,walls]")
    assert trained.returncode == 0, trained.stderr
    assert runs(f"sqlite:///{tmp_path / 'mlflow.db'}")[-1].data.metrics["tune_training_pairs"] == 2


TOY = '''
from dataclasses import dataclass

import numpy as np

from pipeline.controllers import Controller


@dataclass
class Spinner(Controller):
    """Drives a circle: the right wheel faster than the left by ``turn_cm_s``."""

    turn_cm_s: float = 2.0

    def policy(self, arena, theta=None, dt_s=0.1):  # a policy without memory drives at any step
        def spin(obs):
            n = len(obs["d_f"])
            return np.full(n, 12.7 + self.turn_cm_s / 2), np.full(n, 12.7 - self.turn_cm_s / 2)
        return spin
'''


@pytest.mark.slow
def test_a_new_controller_is_a_config_file_and_a_class(tmp_path):
    (tmp_path / "toy_controllers.py").write_text(TOY)
    options = tmp_path / "extra" / "controller"
    options.mkdir(parents=True)
    (options / "spinner.yaml").write_text(
        "_target_: toy_controllers.Spinner\nname: spinner\nlabel: Spinner\nturn_cm_s: -8.0\n"
    )
    done = pipeline(
        tmp_path,
        "controller=spinner",
        f"hydra.searchpath=[file://{tmp_path / 'extra'}]",
        "sim=kinematic",
        "env=ref23_empty",
        pythonpath=tmp_path,
    )
    assert done.returncode == 0, done.stderr
    (run,) = runs(f"sqlite:///{tmp_path / 'mlflow.db'}")
    assert run.data.tags["controller"] == "spinner" and run.data.params["controller.turn_cm_s"] == "-8.0"
    assert run.data.params["controller._target_"] == "toy_controllers.Spinner"
    assert run.data.metrics["timeout"] == 1 and run.data.metrics["time_s"] == pytest.approx(60.0)  # it circles


@pytest.mark.slow
def test_a_joblib_multirun_on_a_new_store_gives_a_parent_with_four_finished_children(tmp_path):
    done = pipeline(
        tmp_path,
        "env=walls,obstacles",
        "controller=t1sfls,fwdo",
        "hydra/launcher=joblib",
        "sim=kinematic",
        *TINY,
        multirun=True,
    )
    assert done.returncode == 0, done.stderr
    assert "Traceback" not in done.stderr
    found = runs(f"sqlite:///{tmp_path / 'mlflow.db'}")
    parents = [r for r in found if r.data.tags.get("kind") == "sweep"]
    assert len(parents) == 1 and parents[0].info.status == "FINISHED"
    children = [r for r in found if r.data.tags.get("mlflow.parentRunId") == parents[0].info.run_id]
    assert len(children) == 4 and all(c.info.status == "FINISHED" for c in children)
    assert {(c.data.tags["env"], c.data.tags["controller"]) for c in children} == {
        ("walls", "t1sfls"),
        ("walls", "fwdo"),
        ("obstacles", "t1sfls"),
        ("obstacles", "fwdo"),
    }
    # each job's lines in one block, up to its "run ID FINISHED": its "[k/4] run ID" header within, no other's
    blocks, block = [], []
    for line in done.stdout.splitlines():
        block.append(line)
        if re.match(r"run [0-9a-f]{32} FINISHED", line):
            blocks.append(block)
            block = []
    assert len(blocks) == 4
    for block in blocks:
        (header,) = [line for line in block if re.match(r"\[\d/4\] run ", line)]
        assert header.split()[2] == block[-1].split()[1], block


@pytest.mark.slow
def test_jobs_of_a_sweep_that_need_one_tuning_tune_it_once(tmp_path):
    """Started together, one job tunes while the other waits for it (a lock per key), then reuses its run."""
    done = pipeline(
        tmp_path,
        "env=walls,obstacles",
        "controller=fwdo",
        "hydra/launcher=joblib",
        "hydra.launcher.n_jobs=2",
        "sim=kinematic",
        *TINY,
        "tuning.max_iter=6",
        multirun=True,
    )
    assert done.returncode == 0, done.stderr
    children = [r for r in runs(f"sqlite:///{tmp_path / 'mlflow.db'}") if r.data.tags.get("kind") != "sweep"]
    by_how = {r.data.tags["tuned"]: r for r in children}
    assert len(children) == 2 and set(by_how) == {"here", "reused"}, [r.data.tags["tuned"] for r in children]
    tuned, reused = by_how["here"], by_how["reused"]
    assert reused.data.tags["params_from"] == tuned.info.run_id
    theta = {k: v for k, v in tuned.data.params.items() if k.startswith("theta.")}
    assert theta and theta == {k: v for k, v in reused.data.params.items() if k.startswith("theta.")}


@pytest.fixture
def mlflow_server(tmp_path):
    with MlflowServer(f"sqlite:///{tmp_path / 'server.db'}", tmp_path / "server-artifacts") as server:
        yield server.uri


@pytest.mark.slow
def test_runs_reach_a_real_mlflow_server_over_http(tmp_path, mlflow_server):
    done = pipeline(tmp_path, "env=ref24_many", "controller=t1sfls", "sim=kinematic", f"tracking.uri={mlflow_server}")
    assert done.returncode == 0, done.stderr
    (run,) = runs(mlflow_server)
    assert run.info.status == "FINISHED" and run.data.tags["env"] == "ref24_many"
    from mlflow.tracking import MlflowClient

    assert "episodes.csv" in {a.path for a in MlflowClient(mlflow_server).list_artifacts(run.info.run_id)}


@pytest.mark.slow
def test_a_single_job_logs_a_gif_of_its_episode_and_the_jobs_of_a_sweep_do_not(tmp_path):
    from mlflow.tracking import MlflowClient
    from PIL import Image

    uri = f"sqlite:///{tmp_path / 'mlflow.db'}"
    done = pipeline(tmp_path, "env=dynamic", "controller=bug2", "sim=kinematic", "animation=null", uri=uri)
    assert done.returncode == 0, done.stderr[-3000:]
    swept = pipeline(tmp_path, "env=dynamic", "controller=bug2,apf", "sim=kinematic", uri=uri, multirun=True)
    assert swept.returncode == 0, swept.stderr[-3000:]
    client = MlflowClient(uri)
    jobs = [r for r in runs(uri) if r.data.tags.get("kind") == "episodes"]
    single = [r for r in jobs if "mlflow.parentRunId" not in r.data.tags]
    children = [r for r in jobs if "mlflow.parentRunId" in r.data.tags]
    assert len(single) == 1 and len(children) == 2
    assert "episode.gif" in {a.path for a in client.list_artifacts(single[0].info.run_id)}
    gif = client.download_artifacts(single[0].info.run_id, "episode.gif", str(tmp_path))
    with Image.open(gif) as image:
        assert image.n_frames > 10
    for child in children:
        assert "episode.gif" not in {a.path for a in client.list_artifacts(child.info.run_id)}


@pytest.mark.slow
def test_the_console_says_run_store_how_to_open_it_and_tuned_or_reused_and_the_label_names_the_tuner(tmp_path):
    uri = f"sqlite:///{tmp_path / 'mlflow.db'}"
    args = ["env=walls", "controller=fwdo", "sim=kinematic", "optimiser=pso", *TINY]
    first, second = pipeline(tmp_path, *args), pipeline(tmp_path, *args)
    assert first.returncode == 0 and second.returncode == 0, first.stderr + second.stderr
    tuned, reused = runs(uri)
    assert f"run {tuned.info.run_id} (Fuzzy-PSO · walls · kinematic · seed 0)" in first.stdout
    assert "tuning Fuzzy-PSO (key " in first.stdout and "reusing" not in first.stdout
    assert "tuning (pso)" not in first.stderr and "it/s" not in first.stderr  # no progress in a log
    assert f"reusing the tuning of run {tuned.info.run_id}" in second.stdout and "tuning Fuzzy-PSO" not in second.stdout
    for done, run in ((first, tuned), (second, reused)):
        assert done.stdout.strip().splitlines()[-1] == (
            f"run {run.info.run_id} FINISHED in {uri}; to see it: mlflow ui --backend-store-uri {uri}"
        )
        assert "Fuzzy-PSO on walls" in done.stdout and "Fuzzy-WDO" not in done.stdout
        assert run.data.tags["controller_label"] == "Fuzzy-PSO" and run.data.tags["tuner"] == "pso"
        from mlflow.tracking import MlflowClient

        experiment = MlflowClient(uri).get_experiment(run.info.experiment_id)
        assert experiment.tags["mlflow.experimentKind"] == "custom_model_development"  # the UI opens its runs
        # the tuned parameters as params by name, so that the compare view diffs them
        thetas = {k: v for k, v in run.data.params.items() if k.startswith("theta.")}
        assert len(thetas) == 30 and "theta.d_f.near.a" in thetas
    assert tuned.data.params["theta.d_f.near.a"] == reused.data.params["theta.d_f.near.a"]
    given = pipeline(
        tmp_path, "env=walls", "controller=fwdo", "sim=kinematic", f"controller.params_from={tuned.info.run_id}"
    )
    assert given.returncode == 0 and runs(uri)[-1].data.tags["controller_label"] == "Fuzzy-PSO"


@pytest.mark.slow
def test_a_pybullet_job_prints_no_banner_and_a_failed_episode_no_path_ratio(tmp_path):
    wall_ahead = """arena: {width: 200, height: 200}
start: {x: 20, y: 100}
goal: {x: 180, y: 100}
obstacles:
  - {type: box, x: 100, y: 100, w: 20, h: 80}
"""
    search = user_arena(tmp_path, "wall_ahead", wall_ahead)
    done = pipeline(tmp_path, "env=wall_ahead", "controller=straight", search)  # the blind tracker hits it
    assert done.returncode == 0, done.stderr
    assert "pybullet build time" not in done.stdout + done.stderr and "argv[0]" not in done.stdout + done.stderr
    (run,) = runs(f"sqlite:///{tmp_path / 'mlflow.db'}")
    assert run.data.metrics["collided"] == 1.0 and run.data.metrics["spl"] == 0.0
    assert "path_ratio" not in run.data.metrics
    assert "path_ratio" not in done.stdout and "spl" in done.stdout


@pytest.mark.slow
def test_a_resumed_sweep_reruns_only_the_jobs_that_did_not_finish(tmp_path):
    from mlflow.tracking import MlflowClient

    uri = f"sqlite:///{tmp_path / 'mlflow.db'}"
    sweep = ["env=walls,obstacles,ref24_many", "controller=t1sfls", "sim=kinematic"]
    first = pipeline(tmp_path, *sweep, multirun=True)
    assert first.returncode == 0, first.stderr
    (parent,) = [r for r in runs(uri) if r.data.tags.get("kind") == "sweep"]
    sweep_id = parent.data.tags["sweep_id"]
    lost = next(r for r in runs(uri) if r.data.tags.get("env") == "obstacles")
    MlflowClient(uri).set_terminated(lost.info.run_id, "FAILED")  # as if that job had failed
    again = pipeline(tmp_path, *sweep, f"resume={sweep_id}", f"hydra.sweep.dir={tmp_path / 'sweep2'}", multirun=True)
    assert again.returncode == 0, again.stderr
    assert again.stdout.count(f"already FINISHED in sweep {sweep_id}") == 2
    found = runs(uri)
    (parent,) = [r for r in found if r.data.tags.get("kind") == "sweep"]  # the same parent, no second one
    children = [r for r in found if r.data.tags.get("mlflow.parentRunId") == parent.info.run_id]
    assert sorted(c.data.tags["env"] for c in children) == ["obstacles", "obstacles", "ref24_many", "walls"]
    assert parent.info.status == "FINISHED" and parent.data.tags["jobs"] == "3"
    assert parent.data.tags["jobs_not_finished"] == "0"
    wrong = pipeline(tmp_path, "env=walls", "controller=t1sfls", "sim=kinematic", "resume=nosuchsweep")
    assert wrong.returncode == 2 and "resume=nosuchsweep: no sweep nosuchsweep" in wrong.stderr

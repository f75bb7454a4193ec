"""A sweep on a local 2-CPU Ray: trials are run directories that export; an interrupted sweep resumes."""

import os

os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")

import contextlib  # noqa: E402
import io  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
from pathlib import Path  # noqa: E402
from types import SimpleNamespace  # noqa: E402

import pytest  # noqa: E402

ray = pytest.importorskip("ray")

from _interrupt import InterruptOnce  # noqa: E402
from _sweep_support import TINY  # noqa: E402

from primitives import get_spec  # noqa: E402
from primitives.cli import main  # noqa: E402
from primitives.export import load, register_run  # noqa: E402
from primitives.export.parity import record_observations  # noqa: E402
from primitives.sweep import parse_sweep, read_sweep_config, sweep_runs  # noqa: E402
from primitives.sweep.runner import SweepOptions, run_sweep  # noqa: E402


@pytest.fixture(scope="module")
def local_ray():
    """One Ray for the module: its start-up (about 10 s) is paid once."""
    ray.init(num_cpus=2, include_dashboard=False, logging_level="WARNING")
    yield
    ray.shutdown()


@pytest.fixture(scope="module")
def straight(local_ray, tmp_path_factory):
    """The tiny sweep run without interruption, by `primitives sweep` (on the module's Ray)."""
    storage = tmp_path_factory.mktemp("storage")
    path = storage / "tiny.toml"
    path.write_text(TINY.format(name="straight"))
    stdout = io.StringIO()
    with contextlib.redirect_stdout(stdout):
        code = main(["sweep", str(path), "--storage", str(storage), "--refresh", "1e6"])
    sweep_dir = storage / "straight"
    return SimpleNamespace(code=code, stdout=stdout.getvalue(), sweep_dir=str(sweep_dir), runs=sweep_runs(sweep_dir))


def _files(run_root):
    return {name: (run_root / "metrics" / name).read_text() for name in ("evaluations.csv", "episodes.csv")}


def test_two_trial_sweep_writes_run_directories_that_export(straight, tmp_path):
    assert straight.code == 0, straight.stdout
    assert "sweep straight: 2 of 2 runs finished" in straight.stdout
    assert "| td3-thesis-s1 | FINISHED | finished | 1200/1200 |" in straight.stdout
    assert [run.name for run in straight.runs] == ["td3-thesis-s0", "td3-thesis-s1"]
    assert read_sweep_config(straight.sweep_dir).seeds == (0, 1)
    observations = record_observations(get_spec("forward-to-goal"), 200, seed=0)
    for version, run in enumerate(straight.runs, start=1):
        assert run.state == "finished" and run.step == 1200
        assert run.evaluation["eval_step"] == 1200 and "best_reward" in run.evaluation
        manifest = register_run(run.root, tmp_path / "store", env_observations=observations)
        assert manifest["version"] == version
        assert load(f"forward-to-goal@{version}", store=tmp_path / "store").act(observations[:3]).shape == (3, 2)


# Ray Tune's result loggers leave the trial's driver_artifacts/{progress.csv,result.json} open when a sweep is
# interrupted (ray 2.60); the file objects are collected later, which pytest reports as unraisable.
@pytest.mark.filterwarnings("ignore:Exception ignored in.*driver_artifacts:pytest.PytestUnraisableExceptionWarning")
def test_interrupted_sweep_resumes_to_the_same_metrics(straight, tmp_path):
    sweep = parse_sweep(TINY.format(name="straight"), "tiny.toml")  # same name: same run names, other storage
    options = SweepOptions(storage=str(tmp_path), max_concurrent=1, progress_interval=1e6,
                           callbacks=[InterruptOnce(tmp_path / "interrupted")])
    first = run_sweep(sweep, options)
    assert sorted(first.trial_states.values()) == ["FINISHED", "STOPPED"], first.trial_states
    done = next(run for run in first.runs if run.state == "finished")
    part_way = next(run for run in first.runs if run.state != "finished")  # stopped after a checkpoint, or
    assert part_way.step > 0, part_way  # (when the stop came late) after its last one, before its report
    before = _files(done.root), (done.root / "status.json").stat().st_mtime_ns

    options.resume = True
    second = run_sweep(sweep, options)
    assert second.complete, second.errors
    assert (_files(done.root), (done.root / "status.json").stat().st_mtime_ns) == before  # not rerun
    reference = {run.name: run for run in straight.runs}
    for run in second.runs:
        assert run.state == "finished"
        assert _files(run.root) == _files(reference[run.name].root), run.name


def test_a_new_sweep_refuses_a_used_storage_and_resume_needs_one(straight, tmp_path):
    sweep = parse_sweep(TINY.format(name="straight"), "tiny.toml")
    storage = str(os.path.dirname(straight.sweep_dir))
    with pytest.raises(FileExistsError, match="--resume"):
        run_sweep(sweep, SweepOptions(storage=storage))
    with pytest.raises(FileNotFoundError, match="without --resume"):
        run_sweep(sweep, SweepOptions(storage=str(tmp_path), resume=True))
    changed = parse_sweep(TINY.format(name="straight").replace("seeds = [0, 1]", "seeds = [0, 2]"), "tiny.toml")
    with pytest.raises(ValueError, match="differs from the sweep .* in: seeds"):
        run_sweep(changed, SweepOptions(storage=storage, resume=True))


def test_learning_curve_reads_a_sweep(straight):
    script = Path(__file__).parents[2] / "benchmarks" / "learning_curve.py"
    done = subprocess.run([sys.executable, str(script), "--sweep", straight.sweep_dir], capture_output=True,
                          text=True, timeout=900, env={**os.environ, "RERUN_ANALYTICS": "0"})
    assert done.returncode == 0, done.stderr
    assert "| td3 | thesis | 1 | 1200 |" in done.stdout
    assert (Path(straight.sweep_dir) / "learning_curve.png").is_file()

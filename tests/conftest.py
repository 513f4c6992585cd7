"""Test configuration: hypothesis explores new examples on every run, on CI too.

CI runs with the "ci" profile: the same random exploration, and a failure prints the
``@reproduce_failure`` blob, so a red CI run can be replayed exactly on a developer's machine
(hypothesis also keeps failures in its local database). Cases that once failed are pinned with
``@example`` in the test itself, so they run on every run whatever the draw.

The suite runs on two pytest-xdist workers (``addopts`` in pyproject.toml); ``pytest -p
no:xdist`` runs it in one process. The heavy artefacts several modules read (the demo's output
directory, the seeded car-door and side-panel fits) are built once per run by
:func:`shared_dir`, whichever worker asks first, and read by the others.
"""

from __future__ import annotations

import fcntl
import os
import shutil
from collections.abc import Callable
from pathlib import Path

import pytest
from hypothesis import settings

settings.register_profile("ci", print_blob=True)
if os.environ.get("CI", "").lower() in ("1", "true", "yes"):
    settings.load_profile("ci")

EXAMPLES = Path(__file__).resolve().parents[1] / "examples" / "own_path"

if os.environ.get("PYTEST_XDIST_WORKER"):
    # Two workers on two cores: a second OpenBLAS thread per worker only spins against the
    # other worker (rapidgen.fit.blas measures it). Set before numpy loads, and inherited by the
    # rapidgen processes the tests start.
    for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(_var, "1")


@pytest.hookimpl(tryfirst=True)
def pytest_cmdline_main(config: pytest.Config) -> None:
    """``pytest`` alone runs on one xdist worker per core, ``--dist loadscope`` (a module's
    tests on one worker, so its module fixtures are built once). Set here, not in ``addopts``:
    ``-n`` there would make ``pytest -p no:xdist``, and a venv without pytest-xdist, refuse to
    start. An explicit ``-n`` (``-n0``: one process), ``--dist``, ``--tx`` or ``--pdb`` wins.
    Tests of one file run in this process: loadscope would give them all to one worker."""
    opt = config.option
    if (not config.pluginmanager.hasplugin("xdist") or hasattr(config, "workerinput")
            or opt.numprocesses is not None or opt.dist != "no" or opt.tx
            or getattr(opt, "distload", False) or config.getoption("usepdb", False)):
        return
    files = {str(a).split("::")[0] for a in config.args}
    if len(files) == 1 and files.pop().endswith(".py"):
        return
    n = int(config.hook.pytest_xdist_auto_num_workers(config=config))
    if n < 2:
        return
    # Whether xdist's own pytest_cmdline_main runs before or after this one, it ends with the
    # same options.
    opt.numprocesses, opt.dist, opt.tx = n, "loadscope", ["popen"] * n


def shared_dir(tmp_path_factory: pytest.TempPathFactory, name: str,
               build: Callable[[Path], None]) -> Path:
    """The directory ``name`` filled by ``build(directory)`` once for the whole run.

    Under xdist every worker has its own base temporary directory below one shared for the
    run; the first worker to ask builds there under an exclusive lock while the others wait,
    then all read the same files. A build that failed leaves no mark, so the next asker builds
    again (and fails with its own error). The tests only read these directories."""
    base = tmp_path_factory.getbasetemp()
    root = base.parent if os.environ.get("PYTEST_XDIST_WORKER") else base
    out = root / f"shared-{name}"
    with open(root / f"shared-{name}.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if not (out / ".built").is_file():
            shutil.rmtree(out, ignore_errors=True)
            out.mkdir()
            build(out)
            (out / ".built").touch()
    return out


def _cli(argv: list[str]) -> None:
    from rapidgen.cli.main import main

    assert main(argv) == 0, argv


@pytest.fixture(scope="session")
def demo_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """``rapidgen demo --samples 300 -q``'s output directory (test_cmd_simulate_demo.py and
    test_report.py read it)."""
    return shared_dir(tmp_path_factory, "demo", lambda d: _cli(
        ["demo", "-o", str(d / "demo"), "--samples", "300", "-q"])) / "demo"


@pytest.fixture(scope="session")
def door_model(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """``rapidgen fit --samples 300 --seed 3`` of the built-in car-door path: model.json."""
    return shared_dir(tmp_path_factory, "door_model", lambda d: _cli(
        ["fit", "--samples", "300", "--seed", "3", "-q", "-o", str(d / "model.json")])
    ) / "model.json"


@pytest.fixture(scope="session")
def side_model_100(tmp_path_factory: pytest.TempPathFactory) -> str:
    """A side-panel model fitted with 100 samples (forced: its quality is not the point), for
    the hostile-input tables."""
    return str(shared_dir(tmp_path_factory, "side_model_100", lambda d: _cli(
        ["fit", "--path", str(EXAMPLES / "side_panel.csv"), "--tool",
         str(EXAMPLES / "my_gun.tooldata"), "--samples", "100", "--force", "-q", "-o",
         str(d / "side.json")])) / "side.json")

"""Helpers of the hostile-input tables (tests/test_hostile_*.py): a command run that must never
end in a traceback (their small side-panel model is ``side_model_100`` in tests/conftest.py)."""

from __future__ import annotations

import pytest

from rapidgen.cli.main import main


def run_cli(argv: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str]:
    """The exit code and stderr of ``rapidgen ARGV``; fails on an internal error."""
    capsys.readouterr()
    rc = main(argv)
    err = capsys.readouterr().err
    assert "internal error" not in err and "Traceback" not in err, err
    return rc, err

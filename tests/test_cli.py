"""The command line: entry points, --help, --version, and error formatting."""

from __future__ import annotations

import subprocess
import sys

import pytest

import rapidgen
from rapidgen.cli.main import main
from rapidgen.errors import SourcePos, UserError


def test_version_flag(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exc:
        main(["--version"])
    assert exc.value.code == 0
    assert capsys.readouterr().out.strip() == f"rapidgen {rapidgen.__version__}"


def test_help_lists_commands(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit):
        main(["--help"])
    out = capsys.readouterr().out
    assert "demo" in out


def test_python_dash_m_runs_the_same_cli() -> None:
    res = subprocess.run([sys.executable, "-m", "rapidgen", "--version"],
                         capture_output=True, text=True, check=False)
    assert res.returncode == 0
    assert res.stdout.strip() == f"rapidgen {rapidgen.__version__}"


def test_bad_option_is_one_error_line_not_a_traceback() -> None:
    res = subprocess.run([sys.executable, "-m", "rapidgen", "--no-such-option"],
                         capture_output=True, text=True, check=False)
    assert res.returncode == 2
    assert "error:" in res.stderr
    assert "Traceback" not in res.stderr


def test_user_error_format_has_position_source_line_and_caret() -> None:
    err = UserError("unexpected ';'", SourcePos("a.mod", 3, 7, "  x := ;\n"))
    assert err.format().splitlines() == ["a.mod:3:7: error: unexpected ';'", "  x := ;", "      ^"]
    assert UserError("no file").format() == "error: no file"

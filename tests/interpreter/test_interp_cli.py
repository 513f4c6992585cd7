"""``rapidgen run`` and ``rapidgen check`` on RAPID files: output, exit codes, error format."""

from __future__ import annotations

from pathlib import Path

import pytest

from rapidgen.cli.main import main

PROGRAMS = Path(__file__).parent / "programs"


def write(tmp: Path, name: str, text: str) -> str:
    p = tmp / name
    p.write_text(text)
    return str(p)


def test_run_prints_tpwrite_lines(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["run", str(PROGRAMS / "constructs.mod")]) == 0
    out = capsys.readouterr().out
    assert out.splitlines() == (PROGRAMS / "constructs.out").read_text().splitlines()


def test_run_with_several_modules_and_an_entry(tmp_path: Path,
                                               capsys: pytest.CaptureFixture[str]) -> None:
    a = write(tmp_path, "a.mod", "MODULE A\n  PROC go()\n    TPWrite Hello();\n  ENDPROC\n"
                                 "ENDMODULE\n")
    b = write(tmp_path, "b.sys", "MODULE B(SYSMODULE)\n  FUNC string Hello()\n"
                                 "    RETURN \"hi from B\";\n  ENDFUNC\nENDMODULE\n")
    assert main(["run", a, b, "--entry", "go"]) == 0
    assert capsys.readouterr().out == "hi from B\n"


def test_run_error_is_formatted_without_traceback(tmp_path: Path,
                                                  capsys: pytest.CaptureFixture[str]) -> None:
    f = write(tmp_path, "bad.mod", "MODULE m\n  PROC main()\n    VAR num z;\n"
                                   "    TPWrite \"before\";\n    z := 1 / z;\n  ENDPROC\n"
                                   "ENDMODULE\n")
    assert main(["run", f]) == 1
    cap = capsys.readouterr()
    assert cap.out == "before\n"
    assert cap.err.splitlines() == [
        f"{f}:5:12: error: ERR_DIVZERO: division by zero",
        "    z := 1 / z;",
        "           ^",
    ]
    assert "Traceback" not in cap.err


def test_run_stops_an_endless_loop(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    f = write(tmp_path, "loop.mod", "MODULE m\n  PROC main()\n    WHILE TRUE DO\n    ENDWHILE\n"
                                    "  ENDPROC\nENDMODULE\n")
    assert main(["run", f, "--max-steps", "1000"]) == 1
    assert "step budget exhausted" in capsys.readouterr().err


def test_check_clean_files_print_nothing(capsys: pytest.CaptureFixture[str]) -> None:
    files = [str(PROGRAMS / "library.mod"), str(PROGRAMS / "library.tools.sys")]
    assert main(["check", *files]) == 0
    cap = capsys.readouterr()
    assert cap.out == "" and cap.err == ""


def test_check_reports_semantic_errors(tmp_path: Path,
                                       capsys: pytest.CaptureFixture[str]) -> None:
    f = write(tmp_path, "sem.mod", "MODULE m\n  PROC main()\n    VAR string s;\n    s := 1;\n"
                                   "  ENDPROC\nENDMODULE\n")
    assert main(["check", f]) == 1
    err = capsys.readouterr().err
    assert err.startswith(f"{f}:4:10: error: type mismatch: this assignment expects string")


def test_check_syntax_only_ignores_missing_names_and_reports_every_file(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    uses = write(tmp_path, "uses.mod", "MODULE m\n  PROC main()\n    Elsewhere 1;\n  ENDPROC\n"
                                       "ENDMODULE\n")
    assert main(["check", "--syntax", uses]) == 0
    assert main(["check", uses]) == 1
    assert "unknown procedure 'Elsewhere'" in capsys.readouterr().err
    bad1 = write(tmp_path, "b1.mod", "MODULE m\n  PROC main(\nENDMODULE\n")
    bad2 = write(tmp_path, "b2.mod", "MODULE m\n  VAR num := 1;\nENDMODULE\n")
    assert main(["check", "--syntax", bad1, bad2, uses]) == 1
    err = capsys.readouterr().err
    assert f"{bad1}:3:10: error: unexpected end of file" in err and f"{bad2}:2:11: error:" in err


def test_check_missing_file(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["check", "/nonexistent/x.mod"]) == 1
    assert "/nonexistent/x.mod: error: the RAPID module does not exist" in capsys.readouterr().err


def test_check_reports_the_first_error_of_every_routine(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    f = write(tmp_path, "many.mod", "MODULE m\n  PROC a()\n    x := 1;\n    y := 2;\n  ENDPROC\n"
                                    "  PROC b()\n    Nope;\n  ENDPROC\n  PROC c()\n  ENDPROC\n"
                                    "ENDMODULE\n")
    assert main(["check", f]) == 1
    heads = [ln for ln in capsys.readouterr().err.splitlines() if ": error: " in ln]
    assert heads == [f"{f}:3:5: error: unknown data 'x'",
                     f"{f}:7:5: error: unknown procedure 'Nope'"]

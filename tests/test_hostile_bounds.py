"""Issue 19: nothing of the user's overwritten or left behind, every run bounded.

Each case is a finding of the hostile test, run through :func:`rapidgen.cli.main.main` (in
process) or as a real ``rapidgen`` process where a signal or a second process is the point.
"""

from __future__ import annotations

import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from hostile import run_cli
from rapidinterp.api import Budget, load_sources
from rapidinterp.errors import BudgetExceeded, StepBudgetExceeded, TimeBudgetExceeded

from rapidgen.cli.main import main

EXAMPLES = Path(__file__).resolve().parents[1] / "examples" / "own_path"
SIDE_MOD = EXAMPLES / "SidePanel.mod"
SIDE_CSV = EXAMPLES / "side_panel.csv"
TOOL_FILE = EXAMPLES / "my_gun.tooldata"


@pytest.fixture(scope="module")
def model(side_model_100: str) -> str:
    return side_model_100


_run = run_cli


# ---- one output guard ------------------------------------------------------------------------
def test_generate_never_replaces_the_program_it_reads(model: str, tmp_path: Path,
                                                      capsys: pytest.CaptureFixture[str],
                                                      monkeypatch: pytest.MonkeyPatch) -> None:
    (tmp_path / "SidePanel.mod").write_bytes(SIDE_MOD.read_bytes())
    monkeypatch.chdir(tmp_path)
    for out in ([], ["-o", "."], ["-o", str(tmp_path)]):
        rc, err = _run(["generate", model, "--path", "SidePanel.mod", "--paint-from",
                        "pRow1_01", "--paint-to", "pRow3_16", *out], capsys)
        assert rc == 1 and "would overwrite this input" in err, err
        assert err.startswith("SidePanel.mod: error:"), err
    assert (tmp_path / "SidePanel.mod").read_bytes() == SIDE_MOD.read_bytes()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["SidePanel.mod"]


def test_simulate_never_replaces_its_path_file(model: str, tmp_path: Path,
                                               capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "fit.csv"  # the name simulate gives the fit's own CSV
    path.write_bytes(SIDE_CSV.read_bytes())
    rc, err = _run(["simulate", "--model", model, "--path", str(path), "--no-cycle",
                    "--no-execute", "-o", str(tmp_path)], capsys)
    assert rc == 1 and "would overwrite this input" in err, err
    assert path.read_bytes() == SIDE_CSV.read_bytes()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fit.csv"]


def test_a_library_caller_may_load_and_save_the_same_file(model: str, tmp_path: Path) -> None:
    from rapidgen.fit.modelfile import load_model, save_model

    own = tmp_path / "own.json"
    own.write_bytes(Path(model).read_bytes())
    save_model(load_model(own), own)  # outside a command: no guard, no lock left behind
    assert load_model(own).terms == load_model(model).terms


def test_a_symlink_loop_is_refused_as_a_shell_redirect_refuses_it(
        model: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    loop = tmp_path / "loop"
    loop.symlink_to(loop)
    for argv in (["fit", "--path", str(SIDE_CSV), "--samples", "50", "-q", "-o", str(loop)],
                 ["generate", model, "--car-door", "-o", str(loop)],
                 ["run", str(SIDE_MOD), "--log", str(loop)]):
        rc, err = _run(argv, capsys)
        assert rc == 1 and "symbolic links" in err, err
        assert loop.is_symlink() and os.readlink(loop) == str(loop)
    # A redirect refuses it the same way.
    shell = subprocess.run(["sh", "-c", f"echo x > '{loop}'"], capture_output=True, text=True)
    assert shell.returncode != 0 and "symbolic links" in shell.stderr.lower()


def test_a_destination_that_is_a_directory_is_refused_before_the_work(
        model: str, tmp_path: Path, capsys: pytest.CaptureFixture[str],
        monkeypatch: pytest.MonkeyPatch) -> None:
    (tmp_path / "CarDoor.mod").mkdir()
    import rapidgen.rapid.codegen as codegen

    def no_generation(*a: object, **k: object) -> None:
        raise AssertionError("the program was generated before the outputs were checked")

    monkeypatch.setattr(codegen, "generate", no_generation)
    rc, err = _run(["generate", model, "--car-door", "-o", str(tmp_path)], capsys)
    assert rc == 1 and "CarDoor.mod: error: cannot write the output file: it is a directory" \
        in err, err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["CarDoor.mod"]


def test_demo_refuses_a_bad_fast_speed_before_the_fit(tmp_path: Path,
                                                     capsys: pytest.CaptureFixture[str],
                                                     monkeypatch: pytest.MonkeyPatch) -> None:
    import rapidgen.sim.demo as demo

    def no_fit(*a: object, **k: object) -> None:
        raise AssertionError("the fit ran before --fast was checked")

    monkeypatch.setattr(demo, "fit_model", no_fit)
    for fast in ("0", "1e9"):
        rc, err = _run(["demo", "--fast", fast, "-q", "-o", str(tmp_path / "d")], capsys)
        assert rc == 1 and "--fast" in err, err
    assert list(tmp_path.iterdir()) == []


def test_a_second_run_into_the_same_directory_is_refused(model: str, tmp_path: Path,
                                                        capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "out"
    holder = subprocess.Popen(
        [sys.executable, "-c", "import sys, time\n"
         "from rapidgen.fileio import check_output_dir, command_scope\n"
         f"with command_scope():\n    check_output_dir({str(out)!r})\n"
         "    print('held', flush=True)\n    time.sleep(60)\n"],
        stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout is not None and holder.stdout.readline().strip() == "held"
        rc, err = _run(["generate", model, "--car-door", "-o", str(out)], capsys)
        assert rc == 1 and f"another rapidgen run (process {holder.pid})" in err, err
        assert not out.exists()
    finally:
        holder.kill()
        holder.wait()
    # Once the other run has ended (however it ended) the directory is free again.
    rc, err = _run(["generate", model, "--path", str(SIDE_CSV), "-o", str(out)], capsys)
    assert rc == 0, err
    assert (out / "side_panel.mod").is_file()


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGHUP])
def test_sigterm_and_sighup_clean_the_staging_as_ctrl_c_does(sig: signal.Signals,
                                                             tmp_path: Path) -> None:
    out = tmp_path / "demo"
    proc = subprocess.Popen([sys.executable, "-m", "rapidgen", "demo", "-q", "--samples", "20000",
                             "-o", str(out)], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                            text=True, cwd=tmp_path)
    try:
        deadline = time.monotonic() + 60
        while not list(tmp_path.glob(".demo.rapidgen-*")):
            assert proc.poll() is None, proc.stderr.read() if proc.stderr else ""
            assert time.monotonic() < deadline, "no staging folder appeared"
            time.sleep(0.05)
        proc.send_signal(sig)
        _, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == 128 + sig, err
    assert f"terminated ({sig.name})" in err and "Traceback" not in err, err
    assert list(tmp_path.iterdir()) == []


# ---- one budget for every run --------------------------------------------------------------
TRAP_DO = """MODULE T
  VAR intnum i1;
  PROC main()
    CONNECT i1 WITH tr;
    ISignalDO doS, 1, i1;
    SetDO doS, 1;
    WaitTime 1;
  ENDPROC
  TRAP tr
    SetDO doS, 0;
    SetDO doS, 1;
  ENDTRAP
ENDMODULE
"""
TIMER_SLOW_TRAP = """MODULE T
  VAR intnum i1;
  PROC main()
    CONNECT i1 WITH tr;
    ITimer 0.02, i1;
    WaitTime 1;
  ENDPROC
  TRAP tr
    WaitTime 0.1;
  ENDTRAP
ENDMODULE
"""
SINGLE_REARMED = """MODULE T
  VAR intnum i1;
  PROC main()
    CONNECT i1 WITH tr;
    ITimer \\Single, 0.02, i1;
    WaitTime 1;
  ENDPROC
  TRAP tr
    ITimer \\Single, 0.01, i1;
    WaitTime 0.05;
  ENDTRAP
ENDMODULE
"""
SLOW_MOVE = """MODULE S
  CONST robtarget p1:=[[500,0,600],[0,0,1,0],[0,0,0,0],[9E9,9E9,9E9,9E9,9E9,9E9]];
  CONST robtarget p2:=[[500,100,600],[0,0,1,0],[0,0,0,0],[9E9,9E9,9E9,9E9,9E9,9E9]];
  PROC main()
    MoveJ p1, v100, fine, tool0;
    MoveL p2, [0.001,500,5000,1000], fine, tool0;
  ENDPROC
ENDMODULE
"""


@pytest.mark.parametrize(("text", "options", "words"), [
    (TRAP_DO, ["--max-steps", "2000"], "--max-steps 2000"),
    (TRAP_DO, [], "TRAP tr was served 10000 times"),
    (TIMER_SLOW_TRAP, ["--max-time", "20"], "time budget of 20 s"),
    (SINGLE_REARMED, ["--max-time", "20"], "time budget of 20 s"),
    (SLOW_MOVE, [], "would end at 100001 s"),
], ids=["trap-do-steps", "trap-do-instant", "timer-slow-trap", "single-rearmed", "slow-move"])
def test_interrupt_service_and_slow_motion_are_bounded(text: str, options: list[str], words: str,
                                                       tmp_path: Path,
                                                       capsys: pytest.CaptureFixture[str]) -> None:
    mod = tmp_path / "T.mod"
    mod.write_text(text)
    t0 = time.perf_counter()
    rc, err = _run(["run", str(mod), *options], capsys)
    assert rc == 1 and words in err, err
    assert "--max-steps" in err or "--max-time" in err or "endless loop at one instant" in err
    assert time.perf_counter() - t0 < 10.0


@pytest.mark.parametrize("value", ["nan", "inf", "-1", "0", "abc", ""])
def test_a_time_budget_that_means_nothing_is_refused(value: str, tmp_path: Path,
                                                     capsys: pytest.CaptureFixture[str]) -> None:
    mod = tmp_path / "T.mod"
    mod.write_text(TIMER_SLOW_TRAP)
    capsys.readouterr()
    try:
        rc = main(["run", str(mod), "--max-time", value])
    except SystemExit as exc:  # argparse: not a number
        rc = int(exc.code or 0)
    err = capsys.readouterr().err
    assert rc != 0 and "--max-time" in err and "Traceback" not in err, err


def test_the_budget_api_names_what_ran_out() -> None:
    prog = load_sources({"t.mod": TIMER_SLOW_TRAP}, budget=Budget(steps=10**6, time=5.0))
    with pytest.raises(TimeBudgetExceeded) as exc:
        prog.run()
    assert (exc.value.resource, exc.value.limit, exc.value.option) == ("time", 5.0, "--max-time")
    assert prog.controller.now <= 5.0 + 1e-9
    loop = "MODULE L\n  PROC main()\n    WHILE TRUE DO\n    ENDWHILE\n  ENDPROC\nENDMODULE\n"
    with pytest.raises(StepBudgetExceeded) as sexc:
        load_sources({"l.mod": loop}, budget=Budget(steps=1000)).run()
    assert isinstance(sexc.value, BudgetExceeded) and sexc.value.limit == 1000
    with pytest.raises(ValueError):
        Budget(time=0.0)


def test_a_zero_time_output_loop_keeps_its_history_short() -> None:
    toggle = ("MODULE T\n  PROC main()\n    WHILE TRUE DO\n      SetDO doS, 1;\n"
              "      SetDO doS, 0;\n    ENDWHILE\n  ENDPROC\nENDMODULE\n")
    prog = load_sources({"t.mod": toggle}, budget=Budget(steps=30000))
    with pytest.raises(StepBudgetExceeded):
        prog.run()
    sig = prog.world.io.get("doS")
    assert sig is not None and len(sig.history) == 2  # the instant's first and last change
    assert len(prog.controller.signal_log) == 2


def test_itimer_at_its_smallest_time_is_accepted(tmp_path: Path,
                                                  capsys: pytest.CaptureFixture[str]) -> None:
    mod = tmp_path / "T.mod"
    mod.write_text("MODULE T\n  VAR intnum i1;\n  VAR num n;\n  PROC main()\n"
                   "    CONNECT i1 WITH tr;\n    ITimer 0.01, i1;\n    WaitTime 0.105;\n"
                   "    TPWrite \"served \"\\Num:=n;\n  ENDPROC\n  TRAP tr\n    n := n + 1;\n"
                   "  ENDTRAP\nENDMODULE\n")
    rc, err = _run(["run", str(mod)], capsys)
    assert rc == 0, err
    prog = load_sources({"t.mod": mod.read_text()})
    prog.run()
    assert prog.get("n") == 10.0


# ---- internal errors -------------------------------------------------------------------------
def _sum_module(terms: int) -> str:
    return ("MODULE R\n  PROC main()\n    VAR num a;\n    a := " + "+".join(["1"] * terms)
            + ";\n    TPWrite \"a=\"\\Num:=a;\n  ENDPROC\nENDMODULE\n")


def test_a_long_sum_runs_and_a_deeper_one_is_a_positioned_error(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    mod = tmp_path / "Sum.mod"
    mod.write_text(_sum_module(500))
    for cmd in ("check", "run"):
        rc, err = _run([cmd, str(mod)], capsys)
        assert rc == 0, err
    assert load_sources(_sum_module(1000)).call("main") is None
    mod.write_text(_sum_module(1001))
    for cmd in ("check", "run"):
        rc, err = _run([cmd, str(mod)], capsys)
        assert rc == 1 and "Sum.mod:4:10: error: the expression is nested more than 1000" in err


# ---- RobotWare built-ins ---------------------------------------------------------------------
def test_predefined_strings_and_hex_conversions() -> None:
    prog = load_sources("""MODULE S
  FUNC num FindIn(string s, string set)
    RETURN StrFind(s, 1, set);
  ENDFUNC
  FUNC num DigitAt(string s)
    RETURN StrFind(s, 1, STR_DIGIT);
  ENDFUNC
  FUNC bool UpperAt(string s, num i)
    RETURN StrMemb(s, i, STR_UPPER);
  ENDFUNC
  FUNC string Empty()
    RETURN stEmpty;
  ENDFUNC
  FUNC string ToHex(string s)
    RETURN DecToHex(s);
  ENDFUNC
  FUNC string ToDec(string s)
    RETURN HexToDec(s);
  ENDFUNC
ENDMODULE
""")
    assert prog.call("DigitAt", "Robot 7") == 7
    assert prog.call("UpperAt", "Robot", 1) and not prog.call("UpperAt", "Robot", 2)
    assert prog.get("STR_DIGIT") == "0123456789"
    upper, lower = prog.get("STR_UPPER"), prog.get("STR_LOWER")
    assert upper.startswith("ABCDEFGHIJKLMNOPQRSTUVWXYZ") and lower.startswith("abcdefghijklmn")
    # Every ISO 8859-1 letter is in exactly one of the two sets, with its case.
    letters = [chr(c) for c in range(0x20, 0x100) if chr(c).isalpha() and c not in (0xAA, 0xBA,
                                                                                     0xB5)]
    assert sorted(upper + lower) == sorted(letters)
    assert all(c.isupper() for c in upper) and all(c.islower() for c in lower)
    assert prog.get("STR_WHITE") == " "
    assert prog.call("FindIn", "ab cd", prog.get("STR_WHITE")) == 3
    assert prog.call("Empty") == ""
    rng = random.Random(19)
    for _ in range(200):
        v = rng.randrange(0, 2**64)
        h = prog.call("ToHex", str(v))
        assert h == f"{v:X}"
        assert prog.call("ToDec", h.lower() if rng.random() < 0.5 else h) == str(v)
    for bad, fn in (("12a", "ToHex"), ("", "ToHex"), ("-1", "ToHex"), ("G1", "ToDec"),
                    (str(2**64), "ToHex")):
        with pytest.raises(Exception, match="ERR_ARGVALERR"):
            prog.call(fn, bad)


def test_velset_scales_the_moves_and_accset_is_said_to_be_ignored(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    def timed(pre: str) -> tuple[float, str]:
        mod = tmp_path / "V.mod"
        mod.write_text(
            "MODULE V\n  VAR clock c;\n"
            "  CONST robtarget p1:=[[500,-200,600],[0,0,1,0],[-1,0,-1,0],"
            "[9E9,9E9,9E9,9E9,9E9,9E9]];\n"
            "  CONST robtarget p2:=[[500,200,600],[0,0,1,0],[0,0,0,0],"
            "[9E9,9E9,9E9,9E9,9E9,9E9]];\n"
            f"  PROC main()\n    {pre}\n    ConfL \\Off;\n    MoveJ p1, v100, fine, tool0;\n"
            "    ClkStart c;\n    MoveL p2, v200, fine, tool0;\n    ClkStop c;\n"
            "    TPWrite \"t=\"\\Num:=ClkRead(c);\n  ENDPROC\nENDMODULE\n")
        capsys.readouterr()
        assert main(["run", str(mod)]) == 0
        cap = capsys.readouterr()
        line = next(ln for ln in cap.out.splitlines() if ln.startswith("t="))
        return float(line[2:]), cap.err

    base, _ = timed("")
    half, _ = timed("VelSet 50, 5000;")
    capped, _ = timed("VelSet 100, 100;")
    acc, err = timed("AccSet 50, 100;")
    # 400 mm at 200 mm/s is 2 s plus the ramps; at 100 mm/s twice the constant part.
    assert 2.0 <= base < 2.1
    assert half == pytest.approx(2 * base - 0.016, abs=0.02)
    assert capped == pytest.approx(half, abs=0.004)
    assert acc == pytest.approx(base, abs=0.004)
    assert "AccSet 50, 100 is recorded, but the controller model plans at full acceleration" in err

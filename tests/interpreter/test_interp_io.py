"""Simulated I/O, waits, interrupts, triggers, clocks, pendant answers and string built-ins.

Expected times are computed by hand from the RecordingController's model (a move takes
distance / v_tcp seconds, the TCP starts at the origin) and RobotWare's documented rules.
"""

from __future__ import annotations

import datetime as dt

import pytest
from rapidinterp.api import IOSetup, load_sources
from rapidinterp.checker import check_sources
from rapidinterp.errors import NotSimulated, RapidError, RapidRuntimeError, RapidSemanticError
from rapidinterp.signals import parse_inputs, parse_signals
from rapidinterp.world import parse_answers

P0 = "[[0,0,0],[1,0,0,0],[0,0,0,0],[9E9,9E9,9E9,9E9,9E9,9E9]]"
P100 = "[[100,0,0],[1,0,0,0],[0,0,0,0],[9E9,9E9,9E9,9E9,9E9,9E9]]"
P300 = "[[300,0,0],[1,0,0,0],[0,0,0,0],[9E9,9E9,9E9,9E9,9E9,9E9]]"


def run(body: str, decls: str = "", io: IOSetup | None = None, **kw: object):  # type: ignore[no-untyped-def]
    src = f"MODULE m\n{decls}\nPROC main()\n{body}\nENDPROC\nENDMODULE\n"
    prog = load_sources({"m.mod": src}, io=io)
    return prog, prog.run("main")


def history(res, name: str) -> list[tuple[float, float]]:  # type: ignore[no-untyped-def]
    # Times come from float32 RAPID numbers (0.3 s is 0.30000001): compare to 1 us.
    return [(round(t, 6), v) for t, v in res.world.io.get(name).history]


SIGS = parse_signals("doGun, DO\ndoAux, DO\ndiReady, DI\naoFlow, AO\ngoProg, GO\n", "s.sig")


# ---- files ----------------------------------------------------------------------------------
def test_signal_file_errors_have_file_line_column() -> None:
    with pytest.raises(RapidError) as e:
        parse_signals("doGun, DO\n\n  doX, DX, 0\n", "io.sig")
    assert e.value.format().splitlines()[0] == (
        "io.sig:3:8: error: signal type 'DX' is not one of DI, DO, AI, AO, GI, GO")
    assert e.value.format().splitlines()[2] == "       ^"
    with pytest.raises(RapidError, match=r"io.sig:2:1: error: signal 'dogun' is declared twice"):
        parse_signals("doGun, DO\ndogun, DI\n", "io.sig")
    with pytest.raises(RapidError, match=r"io.sig:1:12: error: a digital signal is 0 or 1"):
        parse_signals("doGun, DO, 2\n", "io.sig")


def test_input_script_errors_have_file_line_column() -> None:
    with pytest.raises(RapidError, match=r"in.txt:2:1: error: the time must be a number"):
        parse_inputs("1, diReady, 1\nsoon, diReady, 0\n", "in.txt")
    with pytest.raises(RapidError, match=r"in.txt:1:1: error: an event is '@OUTPUT=VALUE'"):
        parse_inputs("@doGun, diReady, 1\n", "in.txt")
    events, rules = parse_inputs("# c\n0.5, diReady, 1\n@doGun=1+0.25, diReady, 0\n", "in.txt")
    assert [(e.time, e.signal, e.value) for e in events] == [(0.5, "diReady", 1.0)]
    assert [(r.when_signal, r.when_value, r.delay) for r in rules] == [("doGun", 1.0, 0.25)]


def test_a_script_may_only_set_declared_inputs() -> None:
    io = IOSetup(SIGS, parse_inputs("1, doGun, 1\n", "in.txt"))
    with pytest.raises(RapidError, match=r"in.txt:1:4: error: 'doGun' is an output"):
        run("WaitTime 1;", io=io)


# ---- outputs -------------------------------------------------------------------------------
def test_outputs_are_recorded_with_the_simulated_time() -> None:
    _, res = run("SetDO doGun, 1;\nWaitTime 0.5;\nReset doGun;\nSet doAux;\nInvertDO doAux;\n"
                 "SetAO aoFlow, 2.5;\nSetGO goProg, 5;\nSetDO \\SDelay:=0.3, doGun, 1;\n"
                 "WaitTime 1;", io=IOSetup(SIGS))
    assert history(res, "doGun") == [(0.0, 1.0), (0.5, 0.0), (0.8, 1.0)]
    assert history(res, "doAux") == [(0.5, 1.0), (0.5, 0.0)]  # Set, InvertDO: same instant
    assert res.world.io.get("doAux").value_at(0.5) == 0.0
    assert history(res, "aoFlow") == [(0.5, 2.5)]
    assert history(res, "goProg") == [(0.5, 5.0)]
    assert [n for _, n, _ in res.controller.signal_log] == ["doGun", "doGun", "doAux", "doAux",
                                                            "aoFlow", "goProg", "doGun"]


def test_pulse_do_lasts_its_length_and_the_program_goes_on() -> None:
    _, res = run("PulseDO doGun;\nPulseDO \\PLength:=0.5, doAux;\nWaitTime 1;",
                 io=IOSetup(SIGS))
    assert history(res, "doGun") == [(0.0, 1.0), (0.2, 0.0)]  # default 0.2 s
    assert history(res, "doAux") == [(0.0, 1.0), (0.5, 0.0)]


def test_waits_see_output_changes_scheduled_ahead() -> None:
    _, res = run("PulseDO \\PLength:=0.4, doGun;\nWaitDO doGun, 0;\n"
                 "SetDO \\SDelay:=0.25, doAux, 1;\nWaitUntil doAux = 1;", io=IOSetup(SIGS))
    assert res.controller.now == pytest.approx(0.65)


def test_setting_an_input_is_an_error_and_digital_values_are_checked() -> None:
    with pytest.raises(RapidSemanticError,
                       match="argument 'Signal' of 'SetDO' expects signaldo, got signaldi"):
        run("SetDO diReady, 1;", io=IOSetup(SIGS))
    with pytest.raises(RapidRuntimeError, match="ERR_ARGVALERR: SetDO: a digital value is 0 or 1"):
        run("SetDO doGun, 2;", io=IOSetup(SIGS))


def test_signals_read_as_values_and_by_functions() -> None:
    io = IOSetup(SIGS, parse_inputs("0.5, diReady, 1\n", "in"))
    _, res = run('SetDO doGun, 1;\nIF doGun = 1 TPWrite "gun on";\n'
                    'TPWrite "di " \\Num:=DInput(diReady);\nWaitTime 0.5;\n'
                    'IF TestDI(diReady) TPWrite "ready";\n'
                    'TPWrite "do " \\Num:=DOutput(doGun) + diReady;\n'
                    'TPWrite "valid " \\Bool:=ValidIO(doGun);', io=io)
    assert res.lines == ["gun on", "di 0", "ready", "do 2", "valid TRUE"]


def test_without_a_signal_file_undeclared_signal_names_are_signals() -> None:
    _, res = run("SetDO doSpray, 1;\nWaitTime 0.1;\nSetDO doSpray, 0;")
    assert history(res, "doSpray") == [(0.0, 1.0), (0.1, 0.0)]
    # With a signal file the same program is an error where the name is used.
    errs = check_sources({"m.mod": "MODULE m\nPROC main()\n  SetDO doSpray, 1;\nENDPROC\n"
                          "ENDMODULE\n"}, signals=SIGS)
    assert [(e.pos.line, e.pos.column, e.message) for e in errs if e.pos] == [
        (3, 9, "unknown data 'doSpray'")]


def test_signals_declared_in_rapid_and_alias_io() -> None:
    _, res = run('AliasIO "doGun", doAlias;\nSetDO doAlias, 1;\nSetDO doLocal, 1;',
                 decls="VAR signaldo doAlias;\nVAR signaldo doLocal;", io=IOSetup(SIGS))
    assert history(res, "doGun") == [(0.0, 1.0)]
    assert history(res, "doLocal") == [(0.0, 1.0)]


# ---- waits ---------------------------------------------------------------------------------
def test_waitdi_jumps_to_the_scripted_change() -> None:
    io = IOSetup(SIGS, parse_inputs("2.5, diReady, 1\n", "in"))
    _, res = run("WaitDI diReady, 1;", io=io)
    assert res.controller.now == pytest.approx(2.5)


def test_waitdi_on_an_event_rule_handshake() -> None:
    io = IOSetup(SIGS, parse_inputs("@doGun=1+0.25, diReady, 1\n@doGun=0, diReady, 0\n", "in"))
    _, res = run("WaitTime 1;\nSetDO doGun, 1;\nWaitDI diReady, 1;\nReset doGun;\n"
                 "WaitDI diReady, 0;", io=io)
    assert res.controller.now == pytest.approx(1.25)
    assert history(res, "diReady") == [(1.25, 1.0), (1.25, 0.0)]


def test_a_wait_that_can_never_end_is_an_error_not_a_hang() -> None:
    with pytest.raises(RapidError) as e:
        run("  WaitDI diReady, 1;", io=IOSetup(SIGS))
    text = e.value.format()
    assert text.splitlines()[0] == ("m.mod:4:3: error: WaitDI diReady = 1 can never be "
                                    "satisfied: no scripted input changes diReady")
    assert not isinstance(e.value, RapidRuntimeError)


def test_maxtime_with_and_without_timeflag() -> None:
    _, res = run('WaitDI diReady, 1 \\MaxTime:=1.5 \\TimeFlag:=late;\n'
                 'TPWrite "late " \\Bool:=late;', decls="VAR bool late;", io=IOSetup(SIGS))
    assert res.lines == ["late TRUE"] and res.controller.now == pytest.approx(1.5)
    _, res = run('WaitDI diReady, 1 \\MaxTime:=2;\nTPWrite "not here";\nERROR\n'
                 '  IF ERRNO = ERR_WAIT_MAXTIME TPWrite "timeout";', io=IOSetup(SIGS))
    assert res.lines == ["timeout"] and res.controller.now == pytest.approx(2.0)


def test_waituntil_on_signals_on_the_clock_and_on_a_trap() -> None:
    io = IOSetup(SIGS, parse_inputs("0.7, diReady, 1\n", "in"))
    _, res = run("WaitUntil diReady = 1 AND doGun = 0;", io=io)
    assert res.controller.now == pytest.approx(0.7)
    _, res = run("ClkStart c;\nWaitUntil ClkRead(c) >= 1.45;", decls="VAR clock c;")
    # polled every 0.1 s (the default \PollRate): the first poll at or after 1.45 s is 1.5 s
    assert res.controller.now == pytest.approx(1.5)
    _, res = run("CONNECT t WITH tick;\nITimer 0.3, t;\nWaitUntil n >= 3;\nIDelete t;",
                 decls="VAR intnum t;\nVAR num n;\nTRAP tick\n  Incr n;\nENDTRAP")
    assert res.controller.now == pytest.approx(0.9)


def test_waituntil_on_data_a_signal_trap_changes() -> None:
    io = IOSetup(SIGS, parse_inputs("0.4, diReady, 1\n", "in"))
    _, res = run("CONNECT i WITH tr;\nISignalDI diReady, 1, i;\nWaitUntil doGun = 0 AND seen;",
                 decls="VAR intnum i;\nVAR bool seen;\nTRAP tr\n  seen := TRUE;\nENDTRAP", io=io)
    assert res.controller.now == pytest.approx(0.4)


# ---- interrupts ----------------------------------------------------------------------------
def test_itimer_traps_run_between_instructions_at_their_times() -> None:
    _, res = run('CONNECT t WITH tick;\nITimer 0.25, t;\nWaitTime 1;\nIDelete t;\nWaitTime 1;\n'
                 'TPWrite "n " \\Num:=n;',
                 decls='VAR intnum t;\nVAR num n;\nTRAP tick\n  Incr n;\n'
                       '  TPWrite "at " \\Num:=ClkRead(c);\nENDTRAP\nVAR clock c;')
    assert res.lines == ["at 0", "at 0", "at 0", "at 0", "n 4"]


def test_isignaldi_single_isleep_idisable() -> None:
    io = IOSetup(SIGS, parse_inputs("1, diReady, 1\n2, diReady, 0\n3, diReady, 1\n"
                                    "4, diReady, 0\n5, diReady, 1\n", "in"))
    decls = ('VAR intnum i;\nVAR num n;\nTRAP onReady\n  Incr n;\n'
             '  TPWrite "trap " \\Num:=n;\nENDTRAP')
    _, res = run("CONNECT i WITH onReady;\nISignalDI diReady, 1, i;\nWaitTime 3.5;\n"
                 "ISleep i;\nWaitTime 1;\nIWatch i;\nIDisable;\nWaitTime 1;\n"
                 'TPWrite "enable";\nIEnable;', decls=decls, io=io)
    # rising edges at 1 and 3 s run the trap; the one at 5 s is queued until IEnable
    assert res.lines == ["trap 1", "trap 2", "enable", "trap 3"]
    _, res = run("CONNECT i WITH onReady;\nISignalDI \\Single, diReady, 2, i;\nWaitTime 5;",
                 decls=decls, io=io)
    assert res.lines == ["trap 1"]


def test_interrupt_errors() -> None:
    with pytest.raises(RapidRuntimeError, match="ERR_UNKINO"):
        run("ITimer 1, i;", decls="VAR intnum i;")
    with pytest.raises(RapidRuntimeError, match="ERR_ALRDYCNT"):
        run("CONNECT i WITH tr;\nCONNECT i WITH tr;", decls="VAR intnum i;\nTRAP tr\nENDTRAP")


# ---- triggers ------------------------------------------------------------------------------
def test_triggio_triggequip_triggint_fire_at_their_positions() -> None:
    # MoveL to p100 (100 mm at v100: 0..1 s), TriggL to p300 (200 mm at v100: 1..3 s)
    decls = ("VAR triggdata a;\nVAR triggdata b;\nVAR triggdata c;\nVAR triggdata d;\n"
             "VAR intnum i;\nVAR num at := -1;\n"
             f"CONST robtarget p100 := {P100};\nCONST robtarget p300 := {P300};\n"
             "TRAP hit\n  at := 1;\nENDTRAP")
    body = ("MoveL p100, v100, fine, tool0;\nCONNECT i WITH hit;\n"
            "TriggIO a, 50 \\Start \\DOp:=doGun, 1;\n"
            "TriggIO b, 30 \\DOp:=doGun, 0 \\DODelay:=0.05;\n"
            "TriggEquip c, 100 \\Start, 0.2 \\DOp:=doAux, 1;\n"
            "TriggInt d, 0.5 \\Time, i;\n"
            "TriggL p300, v100, a \\T2:=b \\T3:=c \\T4:=d, fine, tool0;")
    _, res = run(body, decls, io=IOSetup(SIGS))
    assert history(res, "doGun") == [(1.5, 1.0), (2.75, 0.0)]  # 1 + 0.5; 1 + 1.7 + 0.05
    assert history(res, "doAux") == [(1.8, 1.0)]  # 1 + 1.0 - 0.2 (lag)
    assert res.world.trigger_signals == ["doGun", "doAux"]
    assert res.controller.names() == ["MoveL", "MoveL"]


def test_a_trap_due_during_a_trigger_move_sees_its_trigger_outputs() -> None:
    # TriggL to p300 takes 3 s (300 mm at v100); doGun is set at its start, the timer's TRAP
    # falls due at 1 s, during the move: it runs after the move and must see doGun = 1.
    decls = ("VAR triggdata a;\nVAR intnum i;\n"
             'TRAP tick\n  TPWrite "gun " \\Num:=DOutput(doGun);\nENDTRAP')
    body = ("CONNECT i WITH tick;\nITimer \\Single, 1, i;\n"
            "TriggIO a, 0 \\Start \\DOp:=doGun, 1;\n"
            f"TriggL {P300}, v100, a, fine, tool0;")
    _, res = run(body, decls, io=IOSetup(SIGS))
    assert history(res, "doGun") == [(0.0, 1.0)]
    assert res.lines == ["gun 1"]


def test_an_error_in_a_trap_is_not_caught_by_the_interrupted_routine() -> None:
    decls = ("VAR intnum i;\nVAR num z;\nVAR num k;\n"
             "TRAP bad\n  k := 1 / z;\nENDTRAP")
    body = ("CONNECT i WITH bad;\nITimer \\Single, 1, i;\nWaitTime 2;\n"
            'TPWrite "after";\nERROR\n  TPWrite "caught";\n  TRYNEXT;')
    with pytest.raises(RapidError) as e:
        run(body, decls)
    assert not isinstance(e.value, RapidRuntimeError)
    assert "in TRAP bad, not handled there" in e.value.message


def test_undefined_triggdata_and_moveldo() -> None:
    with pytest.raises(RapidRuntimeError, match="has not been defined by TriggIO"):
        run(f"TriggL {P100}, v100, a, fine, tool0;", decls="VAR triggdata a;")
    _, res = run(f"MoveLDO {P300}, v100, fine, tool0, doGun, 1;", io=IOSetup(SIGS))
    assert history(res, "doGun") == [(3.0, 1.0)]


# ---- clocks, time, pendant -----------------------------------------------------------------
def test_clocks_and_calendar() -> None:
    io = IOSetup(start_time=dt.datetime(2026, 3, 6, 23, 59, 58))  # a Friday
    _, res = run('ClkReset c;\nClkStart c;\nWaitTime 1.25;\nClkStop c;\nWaitTime 1;\n'
                 'TPWrite "c " \\Num:=ClkRead(c);\nClkStart c;\nWaitTime 0.5;\n'
                 'TPWrite "c " \\Num:=ClkRead(c);\nTPWrite CDate() + " " + CTime();\n'
                 'TPWrite "d " \\Num:=GetTime(\\WDay);\nTPWrite "h " \\Num:=GetTime(\\Hour);',
                 decls="VAR clock c;", io=io)
    assert res.lines == ["c 1.25", "c 1.75", "2026-03-07 00:00:00", "d 6", "h 0"]


def test_pendant_answers() -> None:
    answers = parse_answers("TPReadFK, No\nTPReadNum, 12.5\nUIMsgBox, resYes\nTPReadFK, 1\n",
                            "a.txt")
    _, res = run('TPErase;\nTPReadFK k, "Go?", "Yes", "No", "", "", "";\n'
                 'TPReadNum x, "How many?";\nUIMsgBox "Sure?" \\Buttons:=btnYesNo \\Result:=r;\n'
                 'TPReadFK k2, "Again?", "Yes", "No", "", "", "";\nTPShow TP_LATEST;\n'
                 'TPWrite "k " \\Num:=k;\nTPWrite "x " \\Num:=x;\n'
                 'TPWrite "r " \\Bool:=(r = resYes);\nTPWrite "k2 " \\Num:=k2;',
                 decls="VAR num k;\nVAR num k2;\nVAR num x;\nVAR btnres r;",
                 io=IOSetup(answers=answers))
    assert res.lines == ["k 2", "x 12.5", "r TRUE", "k2 1"]
    with pytest.raises(RapidError, match=r"m.mod:4:1: error: TPReadNum waits for an answer"):
        run('TPReadNum x, "How many?";', decls="VAR num x;")


# ---- strings -------------------------------------------------------------------------------
def test_string_functions() -> None:
    _, res = run('TPWrite "f " \\Num:=StrFind("robot arm", 1, " ");\n'
                 'TPWrite "f " \\Num:=StrFind("aaab", 1, "a" \\NotInSet);\n'
                 'TPWrite "f " \\Num:=StrFind("abc", 1, "xyz");\n'
                 'TPWrite "m " \\Num:=StrMatch("robot arm", 3, "o");\n'
                 'TPWrite "m " \\Num:=StrMatch("robot", 1, "xyz");\n'
                 'TPWrite StrMap("Hello", "lo", "01");\n'
                 'TPWrite "b " \\Bool:=StrMemb("abc", 2, "xb");\n'
                 'TPWrite "o " \\Bool:=StrOrder("abc", "abd", "abcd");\n'
                 'TPWrite "o " \\Bool:=StrOrder("ba", "ab", "ba");\n'
                 'TPWrite "o " \\Bool:=StrOrder("ab", "ab", "ab");')
    assert res.lines == ["f 6", "f 4", "f 4", "m 4", "m 6", "He001", "b TRUE", "o TRUE",
                         "o TRUE", "o FALSE"]


def test_strtoval() -> None:
    _, res = run('ok := StrToVal("3.25", x);\nTPWrite "x " \\Num:=x;\n'
                 'ok := StrToVal("[1,2.5,-3]", p);\nTPWrite "p " \\Pos:=p;\n'
                 'ok := StrToVal("TRUE", b);\nTPWrite "b " \\Bool:=b;\n'
                 'ok := StrToVal("[1,2]", p);\nTPWrite "ok " \\Bool:=ok;\nTPWrite "p " \\Pos:=p;',
                 decls="VAR num x;\nVAR pos p;\nVAR bool b;\nVAR bool ok;")
    assert res.lines == ["x 3.25", "p [1,2.5,-3]", "b TRUE", "ok FALSE", "p [1,2.5,-3]"]


# ---- the catalogue -------------------------------------------------------------------------
def test_a_catalogue_builtin_is_checked_and_refused_at_run_time() -> None:
    src = ("MODULE m\nVAR socketdev s;\nPROC main()\n  TPWrite \"before\";\n"
           "  SocketCreate s;\n  TPWrite \"after\";\nENDPROC\nENDMODULE\n")
    assert check_sources({"m.mod": src}) == []
    prog = load_sources({"m.mod": src})
    with pytest.raises(NotSimulated) as e:
        prog.run("main")
    assert e.value.format().splitlines()[0] == (
        "m.mod:5:3: error: SocketCreate is a RobotWare built-in that is not simulated (check "
        "accepts it; run cannot execute it)")
    assert prog.lines == ["before"]
    bad = src.replace("SocketCreate s;", "SocketCreate 5;")
    errs = check_sources({"m.mod": bad})
    assert len(errs) == 1 and "SocketCreate" in errs[0].message and errs[0].pos.line == 5


def test_catalogue_types_and_data_are_known() -> None:
    src = ("MODULE m\nVAR egmident id;\nVAR iodev f;\nVAR rawbytes raw;\n"
           "CONST egm_minmax mm := [-1, 1];\nPERS tasks tl{2} := [[\"T_ROB1\"], [\"T_ROB2\"]];\n"
           "VAR syncident sync1;\nPROC main()\n  IF EGMGetState(id) = EGM_STATE_CONNECTED THEN\n"
           "    EGMRunJoint id, EGM_STOP_HOLD \\J1 \\J2 \\CondTime:=1;\n  ENDIF\n"
           "  WaitSyncTask sync1, tl;\n  Open \"HOME:\" \\File:=\"a.txt\", f \\Write;\n"
           "  PackRawBytes 5, raw, 1 \\IntX:=DINT;\n  AccSet 50, 50;\nENDPROC\nENDMODULE\n")
    assert check_sources({"m.mod": src}) == []

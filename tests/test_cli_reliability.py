"""Issue 13, part 2, the cases that must succeed or warn rather than fail: BOMs, European CSVs,
the module's own tool, an unusable model's exit code, metres."""

from __future__ import annotations

import copy
from pathlib import Path

import numpy as np
import pytest

from rapidgen.cli.main import main
from rapidgen.paths.load import load_path
from rapidgen.paths.scale import scale_warnings

EXAMPLES = Path(__file__).resolve().parents[1] / "examples" / "own_path"
SIDE_CSV = EXAMPLES / "side_panel.csv"


def test_semicolon_and_tab_csv_read_like_the_comma_file(tmp_path: Path) -> None:
    ref = load_path(SIDE_CSV)
    text = SIDE_CSV.read_text()
    semi = tmp_path / "semi.csv"
    semi.write_text("\n".join(";".join(f.replace(".", ",") for f in ln.split(","))
                              for ln in text.splitlines()) + "\n")
    tab = tmp_path / "tab.csv"
    tab.write_text(text.replace(",", "\t"))
    for f in (semi, tab):
        p = load_path(f)
        np.testing.assert_allclose(p.p, ref.p)
        np.testing.assert_allclose(p.q, ref.q)


def test_bom_in_module_tooldata_and_csv_is_accepted(tmp_path: Path,
                                                   capsys: pytest.CaptureFixture[str]) -> None:
    mod = tmp_path / "Bom.mod"
    mod.write_bytes(b"\xef\xbb\xbfMODULE Bom\n  PROC main()\n    TPWrite \"ok\";\n  ENDPROC\n"
                    b"ENDMODULE\n")
    assert main(["check", str(mod)]) == 0
    assert main(["run", str(mod)]) == 0
    assert capsys.readouterr().out == "ok\n"
    tool = tmp_path / "gun.tooldata"
    tool.write_bytes(b"\xef\xbb\xbf" + (EXAMPLES / "my_gun.tooldata").read_bytes())
    from rapidgen.robot.tooldata import read_tool_argument

    np.testing.assert_allclose(read_tool_argument(str(tool)).tframe[:3, 3], [0.15, 0, 0.25])
    csv = tmp_path / "bom.csv"
    csv.write_bytes(b"\xef\xbb\xbf" + SIDE_CSV.read_bytes())
    assert len(load_path(csv)) == 48


def test_metres_are_warned_about() -> None:
    p = load_path(SIDE_CSV)
    assert scale_warnings(p) == []
    p_m = copy.copy(p)
    p_m.p = p.p / 1000.0
    words = " ".join(scale_warnings(p_m))
    assert "were they given in metres" in words and "inside the robot" in words


def test_fit_refuses_a_tool_that_contradicts_the_module(tmp_path: Path,
                                                       capsys: pytest.CaptureFixture[str]
                                                       ) -> None:
    out = tmp_path / "m.json"
    rc = main(["fit", "--path", str(EXAMPLES / "SidePanel.mod"), "--tool",
               "[TRUE,[[173.205,0,200],[0.866025,0,0.5,0]],[1,[0,0,100],[1,0,0,0],0,0,0]]",
               "--samples", "50", "-o", str(out)])
    err = capsys.readouterr().err
    assert rc == 1 and "tMyGun" in err and "--force-tool" in err and not out.exists()


def test_fit_uses_the_module_tool_and_says_so(tmp_path: Path,
                                              capsys: pytest.CaptureFixture[str]) -> None:
    from rapidgen.fit.modelfile import load_model
    from rapidgen.robot.tooldata import parse_tooldata

    out = tmp_path / "m.json"
    rc = main(["fit", "--path", str(EXAMPLES / "SidePanel.mod"), "--samples", "300",
               "--force", "-o", str(out)])
    printed = capsys.readouterr().out
    assert rc == 0
    assert "tool: tMyGun, the tool the program's painting moves use" in printed
    assert "doSpray on" in printed
    tool = parse_tooldata(load_model(out).tooldata)
    np.testing.assert_allclose(tool.tframe[:3, 3], [0.15, 0, 0.25])


def test_unusable_model_exits_non_zero_and_writes_nothing(
        tmp_path: Path, capsys: pytest.CaptureFixture[str],
        monkeypatch: pytest.MonkeyPatch) -> None:
    import rapidgen.cli.fit as cli_fit

    monkeypatch.setattr(cli_fit, "unusable_reasons",
                        lambda out, path, robot: ["its held-out RMS error is 48.0 deg"])
    out = tmp_path / "m.json"
    args = ["fit", "--path", str(SIDE_CSV), "--tool", str(EXAMPLES / "my_gun.tooldata"),
            "--samples", "100", "-q", "-o", str(out)]
    assert main(args) == 1
    err = capsys.readouterr().err
    assert "not usable: its held-out RMS error is 48.0 deg" in err and "--force" in err
    assert not out.exists()
    assert main([*args, "--force"]) == 0
    assert out.exists() and "kept with --force" in capsys.readouterr().err


def test_unusable_rules_on_a_real_fit() -> None:
    from rapidgen.fit.pathfit import fit_model
    from rapidgen.rapid.usable import unusable_reasons
    from rapidgen.robot.spec import load_robot
    from rapidgen.robot.tooldata import read_tool_argument

    path = load_path(SIDE_CSV)
    robot = load_robot()
    out = fit_model(path, read_tool_argument(str(EXAMPLES / "my_gun.tooldata")), robot,
                    samples=400, seed=3, progress=False)
    base = [r for r in unusable_reasons(out, path, robot) if "RMS" not in r]
    assert base == []
    bad = copy.deepcopy(out)
    bad.model.errors["rms_deg"] = 48.0
    bad.model.errors["path"]["u_ratio_geomean"] = 0.5
    words = " ".join(unusable_reasons(bad, path, robot))
    assert "48.0 deg" in words and "only 50%" in words
    # A path the robot cannot paint (1 m further out): generate would refuse it, naming why.
    far = copy.copy(path)
    far.p = path.p + np.array([1.0, 0.0, 0.0])
    assert any("generate' would refuse the path: " in r and "not paintable" in r
               for r in unusable_reasons(out, far, robot))


def test_ctrl_c_during_demo_leaves_no_directory(tmp_path: Path,
                                                monkeypatch: pytest.MonkeyPatch,
                                                capsys: pytest.CaptureFixture[str]) -> None:
    import rapidgen.sim.demo as demo

    def interrupted(*a: object, **k: object) -> None:
        raise KeyboardInterrupt

    monkeypatch.setattr(demo, "fit_model", interrupted)
    out = tmp_path / "demo"
    assert main(["demo", "-o", str(out), "-q"]) == 130
    assert "interrupted" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


def test_failing_simulate_leaves_no_directory(side_model_100: str, tmp_path: Path,
                                              monkeypatch: pytest.MonkeyPatch,
                                              capsys: pytest.CaptureFixture[str]) -> None:
    import rapidgen.sim.plots as plots
    from rapidgen.errors import UserError

    model = tmp_path / "m.json"  # side_panel.csv, my_gun.tooldata, 100 samples (conftest.py)
    model.write_bytes(Path(side_model_100).read_bytes())

    def fails(*a: object, **k: object) -> None:
        raise UserError("plotting failed")

    monkeypatch.setattr(plots, "plot_all", fails)
    out = tmp_path / "sim"
    assert main(["simulate", "--model", str(model), "--path", str(SIDE_CSV), "-o",
                 str(out)]) == 1
    assert "plotting failed" in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["m.json"]


@pytest.fixture(scope="module")
def side_model(tmp_path_factory: pytest.TempPathFactory) -> Path:
    m = tmp_path_factory.mktemp("side") / "side.json"
    assert main(["fit", "--path", str(EXAMPLES / "SidePanel.mod"), "--samples", "600",
                 "--force", "-q", "-o", str(m)]) == 0
    return m


def test_generate_keeps_the_module_tool_wobj_speed_and_zone(side_model: Path,
                                                            tmp_path: Path) -> None:
    from rapidgen.sim.runner import run_program

    out = tmp_path / "rapid"
    assert main(["generate", str(side_model), "--path", str(EXAMPLES / "SidePanel.mod"),
                 "-o", str(out)]) == 0
    text = (out / "SidePanel.mod").read_text()
    assert "PERS tooldata tMyGun := [TRUE,[[150,0,250],[0.92388,0,0.382683,0]]," in text
    assert 'PERS wobjdata wobjPanel := [FALSE,TRUE,"",[[600,300,600],' in text
    assert "CONST speeddata vPaint := [200,500,5000,1000];" in text
    assert "vPaint, z5, tMyGun \\WObj:=wobjPanel;" in text
    assert "tSprayGun" not in text and "v500" not in text
    assert run_program([out / "Redundancy.mod", out / "SidePanel.mod"]).how == "end"


@pytest.mark.parametrize(("speed", "decl"), [
    ("V500", None), ("[300,500,5000,1000]", "CONST speeddata vSidePanel := [300,500,5000,1000];"),
    ("257", "CONST speeddata vSidePanel := [257,500,5000,1000];")])
def test_generate_speeds(side_model: Path, tmp_path: Path, speed: str,
                         decl: str | None) -> None:
    out = tmp_path / "rapid"
    assert main(["generate", str(side_model), "--path", str(EXAMPLES / "SidePanel.mod"),
                 "--speed", speed, "--zone", "Z10", "-o", str(out)]) == 0
    text = (out / "SidePanel.mod").read_text()
    if decl is None:
        assert ", v500, z10, tMyGun" in text
    else:
        assert decl in text and ", vSidePanel, z10, tMyGun" in text


def test_regenerating_into_a_directory_removes_stale_split_modules(
        side_model: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "rapid"
    base = ["generate", str(side_model), "--path", str(EXAMPLES / "SidePanel.mod"), "-o",
            str(out)]
    assert main([*base, "--max-targets", "10"]) == 0
    assert sorted(p.name for p in out.glob("SidePanel_*.mod")) == [
        f"SidePanel_{k}.mod" for k in range(1, 6)]
    (out / "SidePanel_9.mod").write_text("MODULE SidePanel_9\nENDMODULE\n")  # not ours: kept
    capsys.readouterr()
    assert main([*base, "--max-targets", "20"]) == 0
    assert sorted(p.name for p in out.glob("SidePanel_*.mod")) == [
        "SidePanel_1.mod", "SidePanel_2.mod", "SidePanel_3.mod", "SidePanel_9.mod"]
    printed = capsys.readouterr().out
    assert "removed" in printed and "SidePanel_4.mod" in printed and "SidePanel_5.mod" in printed


def test_a_model_split_into_segments_is_judged_on_each_targets_segment() -> None:
    """Segment 0's domain covers only part of the path, segment 1 the rest: the model is usable
    when every target lies in some segment, as generate programs it (issue 11 segments)."""
    import dataclasses

    from rapidgen.fit.modelfile import Segment
    from rapidgen.fit.pathfit import fit_model
    from rapidgen.rapid import codegen
    from rapidgen.rapid.usable import unusable_reasons
    from rapidgen.robot.spec import load_robot
    from rapidgen.robot.tooldata import read_tool_argument

    path = load_path(SIDE_CSV)
    robot = load_robot()
    out = fit_model(path, read_tool_argument(str(EXAMPLES / "my_gun.tooldata")), robot,
                    samples=400, seed=3, progress=False)
    model = out.model
    s = codegen.task_coordinates(model, path.matrices())
    cut = float(np.median(s[:, 0]))
    lo_max = model.domain_max.copy()
    lo_max[0] = cut
    # The rest segment covers every target (a fit may split the path into segments of its
    # own, which the split model below replaces).
    rest = Segment(np.minimum(model.domain_min, s.min(axis=0)),
                   np.maximum(model.domain_max, s.max(axis=0)), model.normalisation,
                   model.terms, model.coefs.copy(), {})
    split = copy.deepcopy(out)
    split.model = dataclasses.replace(model, domain_max=lo_max, extra_segments=[rest])
    assert np.any(s[:, 0] > cut + 1e-6)  # some targets lie outside segment 0 alone
    base = [r for r in unusable_reasons(out, path, robot) if "RMS" not in r]
    assert [r for r in unusable_reasons(split, path, robot) if "RMS" not in r] == base == []

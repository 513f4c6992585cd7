"""Issue 19: every number checked, one validation per file kind (spray, mesh, joint log, model
file, robtargets' confdata, paths in metres), and the film that scales to big meshes.

Each bad file is built from a good one by one change, so that the error can only come from that
change; every case ends in one positioned error and writes nothing.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
import trimesh
from hostile import run_cli

from rapidgen.cli.main import main
from rapidgen.errors import UserError
from rapidgen.fileio import json_text
from rapidgen.robot.rotations import matrix_from_quaternion
from rapidgen.sim import film

EXAMPLES = Path(__file__).resolve().parents[1] / "examples" / "own_path"
SIDE_MOD = EXAMPLES / "SidePanel.mod"
SIDE_CSV = EXAMPLES / "side_panel.csv"
TOOL_FILE = EXAMPLES / "my_gun.tooldata"
GUN = Path(film.__file__).parent / "data" / "gun_default.json"


@pytest.fixture(scope="module")
def model(side_model_100: str) -> str:
    return side_model_100


_run = run_cli


# ---- spray file ----------------------------------------------------------------------------
def _gun_text(change: str) -> bytes:
    d = json.loads(GUN.read_text())
    if change == "radius-inf":
        return GUN.read_text().replace('"value": 150', '"value": Infinity').encode()
    if change == "rate-huge":
        d["peak_rate"]["value"] = 1e308
    elif change == "standoff-huge":
        d["standoff"]["value"] = 1e9
    elif change == "beta-huge":
        d["beta"]["value"] = 1e6
    elif change == "duplicate":
        return GUN.read_text().rstrip().rstrip("}").rstrip() .encode() + (
            b',\n  "beta": {"value": 3, "unit": "", "source": "again"}\n}\n')
    elif change == "bom":
        return b"\xef\xbb\xbf" + GUN.read_bytes()
    return json.dumps(d).encode()


@pytest.mark.parametrize(("change", "words"), [
    ("radius-inf", "Infinity is not a number"),
    ("rate-huge", "'peak_rate' = 1e+308 um/s is outside"),
    ("standoff-huge", "'standoff' = 1e+09 mm is outside"),
    ("beta-huge", "'beta' = 1e+06 is outside"),
    ("duplicate", "the key 'beta' is given twice"),
])
def test_a_spray_file_with_numbers_that_mean_nothing_is_refused(change: str, words: str,
                                                                 tmp_path: Path) -> None:
    f = tmp_path / "gun.json"
    f.write_bytes(_gun_text(change))
    with pytest.raises(UserError) as exc:
        film.load_gun(f)
    assert words in exc.value.message and str(f) in exc.value.format()


def test_a_spray_file_with_a_bom_reads_as_without(tmp_path: Path) -> None:
    f = tmp_path / "gun.json"
    f.write_bytes(_gun_text("bom"))
    assert film.load_gun(f) == film.load_gun(GUN)


def test_json_outputs_never_hold_nan() -> None:
    text = json_text({"a": math.nan, "b": [1.0, math.inf, {"c": -math.inf}], "d": 2})
    assert json.loads(text) == {"a": None, "b": [1.0, None, {"c": None}], "d": 2}
    assert "NaN" not in text and "Infinity" not in text


# ---- mesh files ----------------------------------------------------------------------------
def _door(cell: float = 0.02) -> film.Mesh:
    return film.door_mesh(cell=cell)


def _write_stl(f: Path, vertices: np.ndarray, faces: np.ndarray) -> None:
    """A binary STL by its layout (80-byte header, count, 50 bytes a triangle), so that any
    number, NaN included, can be written without a library in between."""
    rec = np.zeros(faces.shape[0], dtype=[("n", "<f4", 3), ("v", "<f4", (3, 3)), ("a", "<u2")])
    rec["v"] = vertices[faces]
    f.write_bytes(b"rapidgen test".ljust(80, b" ") + np.uint32(faces.shape[0]).tobytes()
                  + rec.tobytes())


@pytest.mark.parametrize(("case", "words"), [
    ("truncated", "the binary STL is truncated or damaged: its header says"),
    ("obj-named-stl", "holds an OBJ mesh"),
    ("nan-vertex", "vertices are not finite numbers"),
    ("inf-vertex", "vertices are not finite numbers"),
])
def test_a_bad_mesh_file_is_one_clear_error(case: str, words: str, tmp_path: Path) -> None:
    door = _door()
    v = door.vertices * 1e3
    f = tmp_path / "mesh.stl"
    if case == "truncated":
        _write_stl(f, v, door.faces)
        f.write_bytes(f.read_bytes()[:-77])
    elif case == "obj-named-stl":
        obj = tmp_path / "mesh.obj"
        trimesh.Trimesh(v, door.faces, process=False).export(obj)
        f.write_bytes(obj.read_bytes())
    else:
        v = v.copy()
        v[7, 1] = math.nan if case == "nan-vertex" else math.inf
        _write_stl(f, v, door.faces)
    with pytest.raises(UserError) as exc:
        film.load_mesh(f)
    assert words in exc.value.message, exc.value.message


def test_a_good_stl_reads_back_as_written(tmp_path: Path) -> None:
    door = _door()
    f = tmp_path / "door.stl"
    _write_stl(f, door.vertices * 1e3, door.faces)
    mesh = film.load_mesh(f)
    assert mesh.faces.shape == door.faces.shape
    np.testing.assert_allclose(mesh.centroids(), door.centroids(), atol=1e-6)


@pytest.mark.parametrize(("scale", "offset", "words"), [
    (1.0, 0.0, "looks like metres"),          # metres read as mm: 0.7 mm across
    (1e3, 10_000.0, "from the nearest path target"),
])
def test_a_mesh_the_path_cannot_paint_is_refused_before_the_simulation(
        scale: float, offset: float, words: str, model: str, tmp_path: Path,
        capsys: pytest.CaptureFixture[str]) -> None:
    door = _door()
    f = tmp_path / "mesh.stl"
    _write_stl(f, door.vertices * scale + [offset, 0, 0], door.faces)
    rc, err = _run(["simulate", "--model", model, "--path", str(SIDE_CSV), "--mesh", str(f),
                    "--no-execute", "-o", str(tmp_path / "out")], capsys)
    assert rc == 1 and words in err and "mesh.stl: error:" in err, err
    assert not (tmp_path / "out").exists()


# ---- joint log -----------------------------------------------------------------------------
@pytest.fixture(scope="module")
def side_log(tmp_path_factory: pytest.TempPathFactory) -> str:
    log = tmp_path_factory.mktemp("side_log") / "joints.csv"
    assert main(["run", str(SIDE_MOD), "--log", str(log)]) == 0
    return log.read_text()


def test_the_log_run_writes_reads_back(side_log: str, tmp_path: Path) -> None:
    from rapidgen.sim.programs import read_joint_log

    log = tmp_path / "joints.csv"
    log.write_text(side_log)
    cols = read_joint_log(log)
    assert cols["t"].size == len(side_log.splitlines()) - 1 and np.all(np.diff(cols["t"]) >= 0)


@pytest.mark.parametrize(("change", "words"), [
    ("nan", "j3 is not a finite number"),
    ("backwards", "the time runs backwards"),
    ("radians", "they look like radians"),
])
def test_a_joint_log_that_means_nothing_is_refused(change: str, words: str, model: str,
                                                   side_log: str, tmp_path: Path,
                                                   capsys: pytest.CaptureFixture[str]) -> None:
    log = tmp_path / "joints.csv"
    lines = side_log.splitlines()
    head = lines[0].split(",")
    rows = [ln.split(",") for ln in lines[1:]]
    if change == "nan":
        rows[10][head.index("j3")] = "nan"
    elif change == "backwards":
        rows[20][0], rows[21][0] = rows[21][0], rows[20][0]
    else:
        for r in rows:
            for k in range(1, 7):
                j = head.index(f"j{k}")
                r[j] = repr(math.radians(float(r[j])))
    log.write_text("\n".join([",".join(head), *(",".join(r) for r in rows)]) + "\n")
    rc, err = _run(["simulate", "--model", model, "--path", str(SIDE_MOD), "--log", str(log),
                    "--no-cycle", "-o", str(tmp_path / "out")], capsys)
    assert rc == 1 and words in err and "joints.csv:" in err, err
    assert not (tmp_path / "out").exists()


# ---- confdata, model files, metres ---------------------------------------------------------
def test_a_robconf_that_is_not_whole_is_refused_by_run(tmp_path: Path,
                                                        capsys: pytest.CaptureFixture[str]) -> None:
    text = SIDE_MOD.read_text()
    bad = text.replace("pRow1_01:=[[-150,100,0],[1,0,0,0],[0,-2,-2,0]",
                       "pRow1_01:=[[-150,100,0],[1,0,0,0],[0.5,-2,-2,0]")
    assert bad != text
    mod = tmp_path / "SidePanel.mod"
    mod.write_text(bad)
    rc, err = _run(["run", str(mod)], capsys)
    assert rc == 1 and "cf1 = 0.5 is not a whole number" in err, err


@pytest.mark.parametrize(("change", "words"), [
    ("cfx", "branch.cfx: expected an integer 0 to 7"),
    ("terms", "5000 terms"),
    ("power", "expected three integers 0 to 32"),
    ("flange-tool", "spray axis (the tframe's z axis) is the axis-6 axis"),
])
def test_one_validation_of_the_model_file(change: str, words: str, model: str, tmp_path: Path,
                                          capsys: pytest.CaptureFixture[str]) -> None:
    d = json.loads(Path(model).read_text())
    if change == "cfx":
        d["branch"]["cfx"] = 9
    elif change == "terms":
        d["terms"] = [d["terms"][0]] * 5000  # the finding had 200,000: the same bound
    elif change == "power":
        d["terms"][0]["powers"] = [0, 10**9, 0]
    else:
        d["tool"]["tooldata"] = "[TRUE,[[0,0,200],[1,0,0,0]],[1.5,[60,0,80],[1,0,0,0],0,0,0]]"
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(d))
    rc, err = _run(["generate", str(bad), "--car-door", "-o", str(tmp_path / "out")], capsys)
    assert rc == 1 and words in err and "bad.json" in err, err
    assert not (tmp_path / "out").exists()


def test_a_path_outside_the_models_domain_is_refused(model: str, tmp_path: Path,
                                                     capsys: pytest.CaptureFixture[str]) -> None:
    rc, err = _run(["generate", model, "--car-door", "-o", str(tmp_path / "out")], capsys)
    assert rc == 1 and "outside the domain the model was fitted on" in err, err
    assert "121 of 121 targets" in err


def test_a_program_in_metres_is_refused_with_the_hint(tmp_path: Path,
                                                       capsys: pytest.CaptureFixture[str]) -> None:
    import re

    def metres(m: re.Match[str]) -> str:
        return "[[" + ",".join(repr(float(v) / 1000) for v in m.group(1).split(",")) + "]"

    text = re.sub(r"(?<=:=)\[\[([-\d.,]+)\]", metres, SIDE_MOD.read_text())
    mod = tmp_path / "SidePanel.mod"
    mod.write_text(text)
    for argv in (["fit", "--path", str(mod), "--samples", "100", "-q", "-o",
                  str(tmp_path / "m.json")],
                 ["optimize", str(mod), "--samples", "100", "-o", str(tmp_path / "out")]):
        rc, err = _run(argv, capsys)
        assert rc == 1 and "look like metres" in err and "SidePanel.mod: error:" in err, err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["SidePanel.mod"]


def test_samples_beyond_what_the_fit_can_use_are_capped_with_a_note(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    short = tmp_path / "p15.csv"
    short.write_text("\n".join(SIDE_CSV.read_text().splitlines()[:16]) + "\n")
    out = tmp_path / "m.json"
    rc, err = _run(["fit", "--path", str(short), "--tool", str(TOOL_FILE), "--samples",
                    "1000000", "--force", "-q", "-o", str(out)], capsys)
    # 15 targets: the floor of the cap, the default sample count.
    assert rc == 0 and "--samples 1000000 capped to 5000" in err, err
    assert json.loads(out.read_text())["samples"] <= 5000


# ---- the film at scale ---------------------------------------------------------------------
def _brute_film(gun: film.Gun, mesh: film.Mesh, xyz_mm: np.ndarray, quat: np.ndarray,
                period: float) -> np.ndarray:
    """The film from its definition (module docstring of rapidgen.sim.film), float64, every
    (sample, face) pair within REACH * R, no grouping, no culling structure."""
    cen = mesh.centroids()
    nrm, _ = mesh.normals_areas()
    p = xyz_mm * 1e-3
    z = matrix_from_quaternion(quat)[:, :, 2]
    out = np.zeros(cen.shape[0])
    for k in range(p.shape[0]):
        near = np.linalg.norm(cen - p[k], axis=1) <= film.REACH * gun.radius
        c = cen[near]
        nozzle = p[k] - gun.standoff * z[k]
        h = (c - nozzle) @ z[k]
        r = np.linalg.norm((c - nozzle) - h[:, None] * z[k], axis=1)
        out[near] += gun.rate(r, h) * np.abs(nrm[near] @ z[k]) * period
    return out


def test_the_scaled_film_equals_its_definition() -> None:
    gun = film.load_gun()
    rng = np.random.default_rng(19)
    mesh = film.door_mesh(cell=0.012)
    from rapidgen.paths.cardoor import car_door_path

    path = car_door_path()
    k = np.sort(rng.choice(len(path), size=40, replace=False))
    xyz = path.p[k] * 1e3 + rng.normal(0.0, 2.0, (k.size, 3))
    quat = path.q[k]
    fast = film.film_thickness(gun, mesh, xyz, quat, 0.004)
    ref = _brute_film(gun, mesh, xyz, quat, 0.004)
    assert ref.max() > 0
    np.testing.assert_allclose(fast, ref, rtol=2e-4, atol=2e-5 * ref.max())

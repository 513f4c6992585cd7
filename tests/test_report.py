"""``report.html``: the page's data against the CSVs and an independent computation, its
self-containedness and size, and the page itself in headless Chromium (Playwright).

The demo's page is generated once per run (``rapidgen demo --samples 300``, tests/conftest.py). The
browser tests need Playwright for Python and Debian's ``chromium`` (``.ci/run`` installs both);
without them they are skipped with the reason, except on CI, where that is a failure.
Screenshots of every view are kept in ``test-artifacts/report/`` (git-ignored).
"""

from __future__ import annotations

import html.parser
import io
import json
import math
import os
import re
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from rapidgen.cli.main import main
from rapidgen.report import page as page_mod
from rapidgen.report.arm import FLANGE, arm_points, joint_frames
from rapidgen.robot.kinematics import fk
from rapidgen.robot.spec import load_robot
from rapidgen.sim.simulate import read_strategy_csv

CHROMIUM = "/usr/bin/chromium"
ARTIFACTS = Path(__file__).resolve().parents[1] / "test-artifacts" / "report"
BROWSER_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
                "--no-first-run", "--disable-background-networking",
                "--disable-component-update", "--disable-sync"]


# demo_dir (tests/conftest.py): ``rapidgen demo --samples 300 -q``, built once per run and read
# by test_cmd_simulate_demo.py too.


class _Scan(html.parser.HTMLParser):
    """Every tag with its attributes, and the text of ``<script id="report-data">``."""

    def __init__(self) -> None:
        super().__init__()
        self.tags: list[tuple[str, dict[str, str | None]]] = []
        self.data_text = ""
        self._in_data = False

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        a = dict(attrs)
        self.tags.append((tag, a))
        self._in_data = tag == "script" and a.get("id") == "report-data"

    def handle_endtag(self, tag: str) -> None:
        self._in_data = False

    def handle_data(self, data: str) -> None:
        if self._in_data:
            self.data_text += data


def _scan(path: Path) -> _Scan:
    s = _Scan()
    s.feed(path.read_text(encoding="utf-8"))
    return s


def _data(path: Path) -> dict[str, Any]:
    out: dict[str, Any] = json.loads(_scan(path).data_text)
    return out


def _arr(v: list[Any]) -> np.ndarray:
    return np.array([np.nan if x is None else x for x in v], dtype=float)


# ----------------------------------------------------------------------------- no browser


def test_dh_chain_ends_at_tool0_and_the_arm_reaches_the_tcp() -> None:
    robot = load_robot()
    rng = np.random.default_rng(7)
    q = rng.uniform(robot.q_min, robot.q_max, size=(200, 6))
    np.testing.assert_allclose(joint_frames(robot, q)[:, 6], fk(robot, q), atol=1e-12)
    tool = np.eye(4)
    tool[:3, 3] = [0.17, 0.0, 0.2]
    pts = arm_points(robot, q, tool, standoff=0.15)
    tcp = (fk(robot, q) @ tool)[:, :3, 3]
    np.testing.assert_allclose(pts[:, -1], tcp, atol=1e-12)
    np.testing.assert_allclose(pts[:, FLANGE], fk(robot, q)[:, :3, 3], atol=1e-12)
    # The nozzle is 150 mm before the TCP along the TCP's z axis.
    z = (fk(robot, q) @ tool)[:, :3, 2]
    np.testing.assert_allclose(pts[:, -2] + 0.15 * z, tcp, atol=1e-12)
    # The floor point and frame 0 are where the robot data puts the base.
    np.testing.assert_allclose(pts[:, 0], 0.0)
    np.testing.assert_allclose(pts[:, 1, 2], robot.base_height)


def test_script_json_cannot_end_the_script_element() -> None:
    nasty = {"label": "</script><script>alert(1)</script><!-- & \u2028\u2029 </SCRIPT>",
             "n": [1.5, None]}
    text = page_mod.script_json(nasty)
    assert "<" not in text and ">" not in text and "&" not in text
    assert "\u2028" not in text and "\u2029" not in text
    assert json.loads(text) == nasty


def test_samples_keep_the_extremes() -> None:
    idx = page_mod.pick_samples(10_000, 600, [4321, 17])
    assert idx[0] == 0 and idx[-1] == 9999 and 4321 in idx and 17 in idx
    assert len(idx) <= 602 and np.all(np.diff(idx) > 0)
    v = np.concatenate([np.linspace(0, 500, 20), np.full(50, 500.0), [300.0],
                        np.full(50, 500.0), np.linspace(500, 0, 20)])
    assert page_mod.lowest_speed_index(v) == 70
    # Nothing slows the TCP between its start and its stop: no "lowest speed" marker.
    assert page_mod.lowest_speed_index(np.concatenate([v[:70], v[71:]])) is None


def test_a_fine_mesh_is_drawn_coarsened_on_its_surface() -> None:
    import trimesh
    from scipy.spatial import cKDTree

    sphere = trimesh.creation.icosphere(subdivisions=6, radius=0.4)   # 81,920 faces
    v0, f0 = np.asarray(sphere.vertices), np.asarray(sphere.faces, dtype=np.int64)
    v, f = page_mod.coarsen_mesh(v0, f0, 5000)
    assert 1000 < f.shape[0] <= 5000
    assert f.min() >= 0 and f.max() < v.shape[0]
    # Every merged vertex lies near the sphere, and the sphere stays covered.
    np.testing.assert_allclose(np.linalg.norm(v, axis=1), 0.4, atol=0.01)
    d, _ = cKDTree(v).query(v0)
    assert d.max() < 0.05
    same_v, same_f = page_mod.coarsen_mesh(v0, f0, 100_000)
    assert same_v is v0 and same_f is f0


def test_demo_page_is_self_contained_and_small(demo_dir: Path) -> None:
    path = demo_dir / "report.html"
    size = path.stat().st_size
    assert size < page_mod.SIZE_BUDGET, f"report.html is {size / 1e6:.2f} MB"
    scan = _scan(path)
    loads = [(t, a) for t, a in scan.tags
             for key in ("src", "href", "data", "srcset", "poster") if a.get(key)
             and not str(a[key]).startswith("#")]
    assert loads == [], f"the page refers to outside files: {loads[:3]}"
    assert not [a for t, a in scan.tags if t == "link"]
    # The markup and the page's own script and style name no address; plotly.js's strings
    # (its logo's link, hidden; "get.webgl.org" where WebGL is missing) are left to the
    # browser test, which sees every request the page makes.
    text = path.read_text(encoding="utf-8")
    markup = re.sub(r"(?s)<script>.*?</script>", "<script></script>", text)
    assert not re.search(r"(?i)https?:|//[a-z]", markup.replace("<!DOCTYPE html>", ""))
    own = (Path(page_mod.__file__).parent / "static")
    for f in ("report.js", "report.css"):
        assert not re.search(r"(?i)https?:|@import|url\(", (own / f).read_text()), f


def test_demo_page_data_equals_the_csvs(demo_dir: Path) -> None:
    data = _data(demo_dir / "report.html")
    names = [r["name"] for r in data["runs"]]
    assert names == ["fit", "reference", "phi0", "own", "const"]
    for r in data["runs"]:
        csv = read_strategy_csv((demo_dir / f"{r['name']}.csv").read_text())
        rows = np.array(r["rows"])
        assert rows[0] == 0 and rows[-1] == len(csv["t"]) - 1
        assert len(rows) <= page_mod.SERIES_CAP + 2
        np.testing.assert_allclose(_arr(r["t"]), csv["t"][rows], atol=6e-5)
        for c in "xyz":
            np.testing.assert_allclose(_arr(r[c]), csv[c][rows], atol=0.06)
        for i in range(6):
            np.testing.assert_allclose(_arr(r["q"][i]), csv[f"j{i + 1}"][rows], atol=6e-4)
        np.testing.assert_allclose(_arr(r["U"]), csv["manipulability"][rows], atol=6e-8)
        np.testing.assert_allclose(_arr(r["ratio"]), csv["ratio_to_reference"][rows],
                                   atol=6e-5)
        np.testing.assert_allclose(_arr(r["qdn"]), csv["qdot_norm"][rows], atol=0.02)
        # The worst U the page marks is the CSV's lowest U.
        k = r["worst"]
        assert _arr(r["U"])[k] == pytest.approx(np.nanmin(csv["manipulability"]), abs=6e-8)
        # The arm's TCP point is the CSV's TCP position (FK of the CSV's joints, mm).
        arm = _arr(r["arm"]).reshape(len(rows), len(data["points"]), 3)
        np.testing.assert_allclose(arm[:, -1, 0], csv["x"][rows], atol=0.2)
        np.testing.assert_allclose(arm[:, -1, 2], csv["z"][rows], atol=0.2)
        # The TCP speed is the controller's at the programmed speed: never above it.
        speed = _arr(r["speed"])
        assert np.nanmax(speed) <= data["programmed_speed"] + 0.1


def test_demo_film_maps_equal_the_film_csvs(demo_dir: Path) -> None:
    data = _data(demo_dir / "report.html")
    film = data["film"]
    cycle = json.loads((demo_dir / "cycle.json").read_text())
    labels = {r["strategy"]: r["label"] for r in cycle}
    assert [m["label"] for m in film["maps"]] == [labels[n] for n in
                                                   ("phi0", "own", "const", "fit", "reference")]
    name_of = {v: k for k, v in labels.items()}
    at_500 = {r["label"]: r["film"] for r in cycle if r["speed_mm_s"] == 500 and "film" in r}
    for m in film["maps"]:
        f = at_500[m["label"]]
        assert m["caption"].startswith(f"mean {f['mean_um']:.1f} um, "
                                       f"{f['area_below_minimum_m2']:.3f} m")
        rows = np.loadtxt(io.StringIO((demo_dir / f"film_{name_of[m['label']]}.csv")
                                      .read_text()), delimiter=",", skiprows=1)
        u, v, f = rows[:, 3], rows[:, 4], rows[:, 5]
        # Independently: the grid over the centroids' map coordinates, at most 160 cells along
        # the longer side, each cell the mean film of the centroids inside it.
        cell = film["cell"]
        assert cell >= max(u.max() - u.min(), v.max() - v.min()) / page_mod.FILM_CELLS - 1e-3
        ix = np.clip(((u - u.min()) / cell).astype(int), 0, film["nx"] - 1)
        iy = np.clip(((v - v.min()) / cell).astype(int), 0, film["ny"] - 1)
        # Centroids within 0.01 mm of a cell edge may fall either side after the CSV's
        # rounding to 0.001 mm: leave their cells out.
        fu, fv = (u - u.min()) / cell, (v - v.min()) / cell
        edge = (np.abs(fu - np.round(fu)) * cell < 0.01) | (np.abs(fv - np.round(fv)) * cell
                                                            < 0.01)
        flat = iy * film["nx"] + ix
        total = np.bincount(flat, weights=f, minlength=film["nx"] * film["ny"])
        count = np.bincount(flat, minlength=film["nx"] * film["ny"])
        page = _arr(m["film"])
        fine = np.ones(count.size, dtype=bool)
        fine[flat[edge]] = False
        has = (count > 0) & fine
        assert has.sum() > 0.9 * (count > 0).sum()
        np.testing.assert_allclose(page[has], total[has] / count[has], atol=0.051)
        # The door's skin is a rectangle in its map: no cell of the map is empty.
        assert np.all(count > 0) and not np.isnan(page).any()
    assert film["vmax"] > film["vmin"] == 0.0


def test_demo_page_tables_equal_cycle_json(demo_dir: Path) -> None:
    text = (demo_dir / "report.html").read_text(encoding="utf-8")
    for rec in json.loads((demo_dir / "cycle.json").read_text()):
        if rec["ran"]:
            assert f"<td>{rec['cycle_time_s']:.3f}</td>" in text


def _small_page(label: str) -> page_mod.Page:
    """A page of one synthetic run: the arm moving axis 1 over 2 s (seeded)."""
    robot = load_robot()
    t = np.linspace(0.0, 2.0, 101)
    q = np.tile(robot.home, (t.size, 1))
    q[:, 0] = np.radians(30.0) * np.sin(t)
    tool = np.eye(4)
    tool[:3, 3] = [0.0, 0.0, 0.2]
    xyz = (fk(robot, q) @ tool)[:, :3, 3]
    run = page_mod.Run(name="r", label=label, t=t, q=q, xyz=xyz, U=np.full(t.size, 0.02),
                       tcp_speed=np.full(t.size, 0.1), limit=np.zeros(t.size, dtype=np.int64))
    return page_mod.Page(title=label, subtitle="test", robot=robot, tool_T=tool,
                         gun_radius=0.03, gun_standoff=0.15, runs=[run],
                         summary=[(label, "<i>v</i>")])


def test_text_is_escaped_in_the_page() -> None:
    html_text = page_mod.render_page(_small_page("<b>mine</b> & </script>"))
    assert "<b>mine</b>" not in html_text
    assert "&lt;b&gt;mine&lt;/b&gt; &amp; &lt;/script&gt;" in html_text
    assert "<i>v</i>" not in html_text
    assert html_text.count("</script>") == 3   # data, plotly.js, the page's script


def test_no_report_reaches_the_work(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    """``--no-report`` of simulate and demo is passed to the work (which writes the page only
    when asked, :func:`rapidgen.sim.programs.run_simulation`'s ``report``)."""
    import rapidgen.cli.demo as cli_demo
    import rapidgen.cli.simulate as cli_sim

    seen: dict[str, object] = {}

    def fake_sim(*args: object, **kw: object) -> dict[str, object]:
        seen["simulate"] = kw["report"] is not None
        step = kw["step"]
        assert callable(step)
        step("plots")   # the progress bar takes each stage's name (off: not a terminal)
        return {"painting": "p", "rows": [], "files": []}

    class Stop(BaseException):   # past main's handler of Exception
        pass

    def fake_demo(*args: object, **kw: object) -> object:
        seen["demo"] = kw["write_report"] is not None
        raise Stop

    monkeypatch.setattr(cli_sim, "run_simulation", fake_sim)
    monkeypatch.setattr(cli_demo, "run_demo", fake_demo)
    for flag, want in (([], True), (["--no-report"], False)):
        assert main(["simulate", "--model", "m.json", "-o", str(tmp_path / "s"), *flag]) == 0
        assert seen["simulate"] is want
        with pytest.raises(Stop):
            main(["demo", "-o", str(tmp_path / "d"), "-q", *flag])
        assert seen["demo"] is want


# ----------------------------------------------------------------------------- browser


def _playwright() -> Any:
    why = None
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        why = "Playwright for Python is not installed (pip install playwright)"
    if why is None and not os.access(CHROMIUM, os.X_OK):
        why = f"no browser at {CHROMIUM} (apt-get install chromium)"
    if why is not None:
        if os.environ.get("CI", "").lower() in ("1", "true", "yes"):
            pytest.fail(f"CI must run the browser tests, but {why}: .ci/run installs them")
        pytest.skip(why)
    return sync_playwright


@pytest.fixture(scope="module")
def loaded(demo_dir: Path) -> Iterator[dict[str, Any]]:
    """The demo's page loaded in headless Chromium: the page, its console and its requests."""
    sync_playwright = _playwright()
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=BROWSER_ARGS)
        pg = browser.new_page(viewport={"width": 1500, "height": 1000})
        console: list[str] = []
        pg.on("console", lambda m: console.append(f"{m.type}: {m.text}"))
        pg.on("pageerror", lambda e: console.append(f"pageerror: {e}"))
        requests: list[str] = []
        pg.on("request", lambda r: requests.append(r.url))
        pg.goto((demo_dir / "report.html").as_uri())
        pg.wait_for_function("window.rapidgenReport && window.rapidgenReport.ready",
                             timeout=60_000)
        yield {"page": pg, "console": console, "requests": requests, "browser": browser}
        browser.close()


def _pixels(png: bytes) -> np.ndarray:
    from PIL import Image

    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), dtype=np.int16)


def _shot(pg: Any, selector: str, name: str) -> np.ndarray:
    png = pg.locator(selector).screenshot(path=str(ARTIFACTS / f"{name}.png"))
    return _pixels(png)


def test_page_loads_offline_without_console_errors(loaded: dict[str, Any],
                                                   demo_dir: Path) -> None:
    errors = [m for m in loaded["console"] if m.startswith(("error", "pageerror"))]
    assert errors == []
    assert loaded["page"].evaluate("window.rapidgenReport.errors") == []
    outside = [u for u in loaded["requests"]
               if not u.startswith(("data:", "blob:")) and u != (demo_dir / "report.html")
               .as_uri()]
    assert outside == []


def test_every_view_renders(loaded: dict[str, Any]) -> None:
    pg = loaded["page"]
    pg.screenshot(path=str(ARTIFACTS / "page.png"), full_page=True)
    view = _shot(pg, "#view3d", "view3d")
    # The 3D view is drawn: the canvas is not one flat colour.
    assert pg.locator("#view3d canvas").count() >= 1
    assert view.std() > 10
    for pid in ("plot-u", "plot-ratio", "plot-qdn", "plot-axes", "plot-speed"):
        n = pg.evaluate(f"""Array.from(document.querySelectorAll(
            '#{pid} .scatterlayer path.js-line'))
            .filter(p => (p.getAttribute('d') || '').length > 20).length""")
        assert n >= 1, pid
        assert _shot(pg, f"#{pid}", pid).std() > 5
    # Film maps: one canvas per strategy, painted in more than one colour.
    maps = pg.locator("#film-maps canvas")
    assert maps.count() == 5
    for i in range(5):
        assert _pixels(maps.nth(i).screenshot()).std() > 5
    _shot(pg, "#sec-film", "film")
    _shot(pg, "#sec-tables", "tables")


def test_slider_moves_the_arm(loaded: dict[str, Any]) -> None:
    pg = loaded["page"]
    pg.select_option("#run-select", "0")
    pg.locator("#time-slider").fill("0")
    pg.wait_for_timeout(300)
    arm0 = pg.evaluate("window.rapidgenReport.armTrace()")
    before = _shot(pg, "#view3d", "arm_t0")
    n = int(pg.locator("#time-slider").get_attribute("max") or 0)
    pg.locator("#time-slider").fill(str(n // 2))
    pg.wait_for_timeout(300)
    arm1 = pg.evaluate("window.rapidgenReport.armTrace()")
    after = _shot(pg, "#view3d", "arm_tmid")
    assert arm0 != arm1
    assert np.mean(np.any(before != after, axis=2)) > 0.002
    assert "t = " in pg.locator("#time-readout").inner_text()
    assert pg.locator("#time-readout").inner_text() != "t = 0.000 s"


def _nulls(values: list[Any]) -> list[Any]:
    return [None if v is None or (isinstance(v, float) and math.isnan(v)) else v
            for v in values]


def test_strategy_selector_recolours_the_path(loaded: dict[str, Any]) -> None:
    pg = loaded["page"]
    pg.select_option("#colour-select", "ratio")
    pg.select_option("#run-select", "0")   # the fit
    pg.wait_for_timeout(300)
    c0 = pg.evaluate("window.rapidgenReport.pathColours()")
    s0 = _shot(pg, "#view3d", "path_fit_ratio")
    pg.select_option("#run-select", "2")   # phi = 0
    pg.wait_for_timeout(300)
    c1 = pg.evaluate("window.rapidgenReport.pathColours()")
    s1 = _shot(pg, "#view3d", "path_phi0_ratio")
    assert c0 != c1
    assert np.mean(np.any(s0 != s1, axis=2)) > 0.002
    # The colour follows the data: the page's colours are that strategy's ratio.
    data = pg.evaluate("window.rapidgenReport.D.runs[2].ratio")
    assert _nulls(c1) == data
    pg.select_option("#colour-select", "limit")
    pg.wait_for_timeout(300)
    _shot(pg, "#view3d", "path_phi0_limit")
    assert _nulls(pg.evaluate("window.rapidgenReport.pathColours()")) == pg.evaluate(
        "window.rapidgenReport.D.runs[2].limit.map(c => c < 0 ? null : c)")


def test_markers_jump_the_slider(loaded: dict[str, Any]) -> None:
    pg = loaded["page"]
    button = pg.locator("#jumps button[data-kind=worst]").nth(1)
    run, k = button.get_attribute("data-run"), button.get_attribute("data-k")
    button.click()
    pg.wait_for_timeout(300)
    assert pg.locator("#run-select").input_value() == run
    assert pg.locator("#time-slider").input_value() == k
    _shot(pg, "#sec-3d", "jump_worst")


def test_optimize_page_holds_targets_diff_and_both_runs() -> None:
    from rapidgen.report.optimize import OptimizeReportData, optimize_page, unified_diff

    before = _small_page("b").runs[0]
    after = _small_page("a").runs[0]
    after.U = 2.0 * before.U   # the same path, twice the manipulability
    old = {"dir/P.mod": "MODULE P\n  CONST robtarget p1 := [[1,2,3],[1,0,0,0]];\nENDMODULE\n"}
    new = {"dir/P.mod": "MODULE P\n  CONST robtarget p1 := [[1,2,3],[0,1,0,0]];\nENDMODULE\n"}
    diff = unified_diff(old, new)
    assert "-  CONST robtarget p1 := [[1,2,3],[1,0,0,0]];" in diff
    assert "+  CONST robtarget p1 := [[1,2,3],[0,1,0,0]];" in diff
    targets = [page_mod.TargetChange("p1", "P.mod", 2, 0.02, 0.03, False, "rewritten"),
               page_mod.TargetChange("p<2>", "P.mod", 3, 0.02, float("nan"), True,
                                     "out of reach rewritten", (0.5, 0.0, 0.6))]
    data = OptimizeReportData("P.mod", targets, diff, before=before, after=after)
    page = optimize_page([data], load_robot(), np.eye(4), gun_radius=0.03, gun_standoff=0.1)
    text = page_mod.render_page(page)
    assert "p&lt;2&gt;" in text and "out of reach" in text
    assert '<span class="add">+  CONST robtarget p1 := [[1,2,3],[0,1,0,0]];</span>' in text
    js = page_mod.page_data(page)
    prog = js["programs"][0]
    assert (prog["before"], prog["after"]) == (0, 1)
    assert prog["targets"][1]["x"] == 500.0 and prog["targets"][0]["x"] is None
    assert prog["targets"][1]["u_new"] is None
    # The optimized run against the run as given at the same TCP position: 2 everywhere.
    np.testing.assert_allclose(_arr(js["runs"][1]["ratio"]), 2.0)
    np.testing.assert_allclose(_arr(js["runs"][0]["ratio"]), 1.0)


def test_optimize_page_renders(loaded: dict[str, Any], tmp_path: Path) -> None:
    from rapidgen.report.optimize import OptimizeReportData, write_optimize_report

    before = _small_page("b").runs[0]
    after = _small_page("a").runs[0]
    after.U = 1.5 * before.U
    targets = [page_mod.TargetChange(f"p{i}", "P.mod", 10 + i, 0.02, 0.03, i == 2,
                                     "kept" if i == 2 else "rewritten",
                                     (float(before.xyz[20 * i, 0]), float(before.xyz[20 * i, 1]),
                                      float(before.xyz[20 * i, 2])))
               for i in range(4)]
    diff = ("--- P.mod\n+++ P.mod\n@@ -10 +10 @@\n-  CONST robtarget p0 := a;\n"
            "+  CONST robtarget p0 := b;\n")
    path = write_optimize_report([OptimizeReportData("P.mod", targets, diff, before, after)],
                                 tmp_path / "report.html", load_robot(), np.eye(4),
                                 gun_radius=0.03, gun_standoff=0.1)
    tab = loaded["browser"].new_page(viewport={"width": 1500, "height": 1000})
    errors: list[str] = []
    tab.on("pageerror", lambda e: errors.append(str(e)))
    tab.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
    tab.goto(path.as_uri())
    tab.wait_for_function("window.rapidgenReport && window.rapidgenReport.ready", timeout=60_000)
    assert errors == []
    assert tab.locator("#run-select option").count() == 2
    assert tab.locator("table.targets tbody tr").count() == 4
    assert tab.locator("table.targets tr.kept").count() == 1
    assert tab.locator("pre.diff span.add").inner_text() == "+  CONST robtarget p0 := b;"
    shot = _pixels(tab.locator("#prog-0-3d").screenshot(path=str(ARTIFACTS / "optimize.png")))
    assert shot.std() > 5
    ratio = tab.evaluate("window.rapidgenReport.D.runs[1].ratio")
    np.testing.assert_allclose(np.array(ratio, dtype=float), 1.5)
    tab.close()

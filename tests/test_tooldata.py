"""RAPID tooldata / wobjdata parsing: values, units and error positions."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rapidgen.errors import UserError
from rapidgen.robot.tooldata import DEFAULT_TOOLDATA, default_tool, parse_tooldata, parse_wobjdata

TOOL0 = "[TRUE,[[0,0,0],[1,0,0,0]],[0.001,[0,0,0.001],[1,0,0,0],0,0,0]]"


def test_default_tool_geometry() -> None:
    t = default_tool()
    assert t.text == DEFAULT_TOOLDATA
    # Spray axis (tool z) tilted 60 deg from flange z about flange y.
    z = t.tframe[:3, 2]
    np.testing.assert_allclose(z, [np.sin(np.pi / 3), 0, np.cos(np.pi / 3)], atol=1e-6)
    # TCP = nozzle (100 mm along flange z) + 200 mm along the spray axis, in metres.
    np.testing.assert_allclose(t.tframe[:3, 3], np.array([0, 0, 0.1]) + 0.2 * z, atol=1e-6)
    assert t.robhold and t.mass > 0


def test_tool0_literal() -> None:
    t = parse_tooldata(TOOL0)
    np.testing.assert_allclose(t.tframe, np.eye(4))
    assert t.mass == pytest.approx(0.001)
    np.testing.assert_allclose(t.cog, [0, 0, 1e-6])


def test_declaration_spaces_case_and_exponents() -> None:
    t = parse_tooldata(
        "PERS tooldata tGun := [ true , [[1E2, -2.5, .5], [0.7071, 0, 0.7071, 0]],\n"
        "  [2, [0, 0, 50], [1, 0, 0, 0], 0.01, 0.02, 0.03]];"
    )
    np.testing.assert_allclose(t.tframe[:3, 3], [0.1, -0.0025, 0.0005])
    np.testing.assert_allclose(t.inertia, [0.01, 0.02, 0.03])
    # 4-decimal quaternions are accepted and normalised.
    np.testing.assert_allclose(np.linalg.det(t.tframe[:3, :3]), 1.0, atol=1e-12)


@pytest.mark.parametrize(
    ("text", "col", "message"),
    [
        (
            "[TRUE,[[0,0,0],[1,0,0]],[1,[0,0,0],[1,0,0,0],0,0,0]]",
            16,
            "tframe.rot: .*4 components, found 3",
        ),
        (
            "[TRUE,[[0,0,x],[1,0,0,0]],[1,[0,0,0],[1,0,0,0],0,0,0]]",
            13,
            "tframe.trans.z: expected a number, found 'x'",
        ),
        (
            "[TRUE,[[0,0,0],[1,0,0,0.5]],[1,[0,0,0],[1,0,0,0],0,0,0]]",
            16,
            "quaternion norm is 1.11803",
        ),
        ("[TRUE,[[0,0,0],[1,0,0,0]],[0,[0,0,0],[1,0,0,0],0,0,0]]", 28, "tload.mass: .*mass > 0"),
        ("[TRUE,[[0,0,0],[1,0,0,0]],[-1,[0,0,0],[1,0,0,0],0,0,0]]", 28, "tload.mass"),
        ("[TRUE,[[0,0,0],[1,0,0,0]],[1,[0,0,0],[2,0,0,0],0,0,0]]", 38, "tload.aom"),
        ("[TRUE,[[0,0,0],[1,0,0,0]],[1,[0,0,0],[1,0,0,0],0,-1,0]]", 50, "tload.iy"),
        (
            "[1,[[0,0,0],[1,0,0,0]],[1,[0,0,0],[1,0,0,0],0,0,0]]",
            2,
            "robhold: expected TRUE or FALSE",
        ),
        ("[TRUE,[[0,0,0],[1,0,0,0]]]", 1, "4 components|3 components, found 2"),
        ("[TRUE,[[0,0,0],[1,0,0,0]],[1,[0,0,0],[1,0,0,0],0,0,0]", 54, "missing"),
        ("[TRUE;[[0,0,0],[1,0,0,0]],[1,[0,0,0],[1,0,0,0],0,0,0]]", 6, "unexpected character ';'"),
        ("", 1, "unexpected end"),
    ],
)
def test_malformed_tooldata(text: str, col: int, message: str) -> None:
    with pytest.raises(UserError, match=message) as exc:
        parse_tooldata(text, source="cell.mod")
    assert exc.value.pos.file == "cell.mod"
    assert exc.value.pos.column == col
    # The column points at the offending component in the text.
    formatted = exc.value.format()
    assert formatted.startswith(f"cell.mod:1:{col}: error: tooldata")
    assert formatted.splitlines()[-1] == " " * (col - 1) + "^"


def test_error_position_offset_into_a_file() -> None:
    with pytest.raises(UserError) as exc:
        parse_tooldata(
            "[TRUE,[[0,0,x],[1,0,0,0]],[1,[0,0,0],[1,0,0,0],0,0,0]]",
            source="prog.mod",
            line=12,
            column=30,
        )
    assert (exc.value.pos.line, exc.value.pos.column) == (12, 42)


def test_multiline_error_line() -> None:
    with pytest.raises(UserError) as exc:
        parse_tooldata("[TRUE,[[0,0,0],[1,0,0,0]],\n [1,[0,0,0],[1,0,0,0],0,0,zz]]")
    assert (exc.value.pos.line, exc.value.pos.column) == (2, 27)


def test_wobjdata() -> None:
    w = parse_wobjdata('[FALSE,TRUE,"",[[100,0,0],[1,0,0,0]],[[0,50,0],[0,0,1,0]]]')
    assert (w.robhold, w.ufprog, w.ufmec) == (False, True, "")
    # Rotation by 180 deg about y of the object frame, offset (0, 50, 0) mm in the user frame.
    expected = np.array([[-1, 0, 0, 0.1], [0, 1, 0, 0.05], [0, 0, -1, 0], [0, 0, 0, 1.0]])
    np.testing.assert_allclose(w.frame(), expected, atol=1e-15)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ('[FALSE,TRUE,"",[[0,0,0],[1,0,0,0]]]', "5 components, found 4"),
        ("[FALSE,TRUE,0,[[0,0,0],[1,0,0,0]],[[0,0,0],[1,0,0,0]]]", "ufmec: expected a string"),
        ('[FALSE,TRUE,"",[[0,0,0],[1,1,0,0]],[[0,0,0],[1,0,0,0]]]', "uframe.rot: quaternion"),
    ],
)
def test_malformed_wobjdata(text: str, message: str) -> None:
    with pytest.raises(UserError, match=message):
        parse_wobjdata(text)


num = st.floats(-2000, 2000, allow_nan=False).map(lambda x: round(x, 3))


@settings(max_examples=100, deadline=None)
@given(
    st.tuples(num, num, num),
    st.tuples(*[st.floats(-1, 1)] * 4).filter(lambda q: sum(x * x for x in q) > 0.01),
    st.floats(0.01, 50),
)
def test_property_format_and_parse(
    p: tuple[float, float, float], q: tuple[float, ...], mass: float
) -> None:
    qn = np.array(q) / np.linalg.norm(q)
    text = (
        f"[TRUE,[[{p[0]!r},{p[1]!r},{p[2]!r}],[{','.join(repr(float(x)) for x in qn)}]],"
        f"[{mass!r},[0,0,0],[1,0,0,0],0,0,0]]"
    )
    t = parse_tooldata(text)
    np.testing.assert_allclose(t.tframe[:3, 3], np.array(p) / 1000.0, atol=1e-12)
    # Independent: the rotation maps the quaternion's axis to itself.
    axis = qn[1:]
    if np.linalg.norm(axis) > 1e-3:
        np.testing.assert_allclose(t.tframe[:3, :3] @ axis, axis, atol=1e-9)
    assert t.mass == mass


def test_text_of_a_declaration_is_the_literal_alone() -> None:
    # The model file and generated headers carry tool.text: it must be a tooldata literal
    # that RAPID (and parse_tooldata) read back, not the declaration around it.
    decl = "  PERS tooldata tMyGun:=[TRUE,[[150,0,250],[1,0,0,0]],[2,[40,0,90],[1,0,0,0],0,0,0]];"
    tool = parse_tooldata(decl)
    assert tool.text == "[TRUE,[[150,0,250],[1,0,0,0]],[2,[40,0,90],[1,0,0,0],0,0,0]]"
    assert parse_tooldata(tool.text).mass == 2.0

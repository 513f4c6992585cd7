"""The model file: save, load, schema checks and the documented evaluation formula."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from rapidgen.errors import UserError
from rapidgen.fit.basis import Normalisation, Term
from rapidgen.fit.modelfile import (
    SCHEMA,
    Model,
    apply_model,
    dumps_model,
    load_model,
    loads_model,
    save_model,
    task_of_pose,
)
from rapidgen.robot.rotations import matrix_from_zyz, quaternion_from_matrix, zyz_from_matrix
from rapidgen.robot.tooldata import DEFAULT_TOOLDATA


def _model(task_R: np.ndarray | None = None) -> Model:
    R = np.eye(3) if task_R is None else task_R
    return Model(
        robot_name="IRB 140", robot_file="irb140", tooldata=DEFAULT_TOOLDATA,
        task_quaternion=quaternion_from_matrix(R),
        branch={"cf1": 0, "cf4": 0, "cf6": 0, "cfx": 0, "description": "test"},
        family={"description": "test family", "seed_phi": 0.3},
        criterion={"name": "manipulability", "limit_margin": math.radians(5)},
        domain_min=np.array([0.4, -0.3, 0.3, -0.2, 1.3]),
        domain_max=np.array([0.7, 0.3, 0.9, 0.2, 1.8]),
        normalisation=Normalisation(center=np.array([0.55, 0.0, 0.6, 0.0, 1.55]),
                                    scale=np.array([0.15, 0.3, 0.3, 0.2, 0.25])),
        terms=[Term((0, 0, 0)), Term((1, 0, 0), ("cos", 0.5 * math.pi)),
               Term((0, 2, 1), ("one", 0.0), ("sin", 1.5 * math.pi)),
               Term((0, 0, 0), ("sin", math.pi), ("cos", 2 * math.pi))],
        coefs=np.array([0.5, -0.8, 1.25, 0.1]),
        errors={"rms_deg": 1.5, "max_deg": 4.0, "held_out": 100, "warnings": ["w"]},
        samples=500, seed=3,
    )


def _p_by_hand(s: np.ndarray) -> float:
    """docs/model-format.md, evaluated term by term with the numbers of _model()."""
    ux = (s[0] - 0.55) / 0.15
    uy = (s[1] - 0.0) / 0.3
    uz = (s[2] - 0.6) / 0.3
    up = (s[3] - 0.0) / 0.2
    ut = (s[4] - 1.55) / 0.25
    return (0.5
            - 0.8 * ux * math.cos(0.5 * math.pi * up)
            + 1.25 * uy ** 2 * uz * math.sin(1.5 * math.pi * ut)
            + 0.1 * math.sin(math.pi * up) * math.cos(2 * math.pi * ut))


def test_evaluation_follows_the_documented_formula() -> None:
    m = _model()
    s = np.random.default_rng(0).uniform(m.domain_min, m.domain_max, size=(20, 5))
    np.testing.assert_allclose(m.p(s), [_p_by_hand(r) for r in s], atol=1e-13)
    np.testing.assert_allclose(m.phi(s), -m.p(s))
    # Batched over any leading shape.
    assert m.p(s.reshape(4, 5, 5)).shape == (4, 5)
    assert bool(m.in_domain(s).all())
    assert not bool(m.in_domain(m.domain_max + 0.01))


def test_save_and_load_round_trip(tmp_path: Path) -> None:
    m = _model(matrix_from_zyz(np.array([0.2, 1.0, -0.3])))
    f = tmp_path / "sub" / "model.json"
    save_model(m, f)
    doc = json.loads(f.read_text(encoding="utf-8"))
    assert doc["schema"] == SCHEMA
    assert doc["terms"][1] == {"powers": [1, 0, 0], "psi": ["cos", 0.5 * math.pi],
                               "theta": ["one", 0.0], "coef": -0.8}
    back = load_model(f)
    assert back.terms == m.terms
    np.testing.assert_array_equal(back.coefs, m.coefs)
    np.testing.assert_allclose(back.task_rotation, m.task_rotation, atol=1e-15)
    assert back.branch == m.branch and back.family == m.family and back.seed == 3
    assert back.errors == m.errors and back.samples == 500
    s = np.random.default_rng(1).uniform(m.domain_min, m.domain_max, size=(10, 5))
    np.testing.assert_array_equal(back.p(s), m.p(s))
    assert not list(tmp_path.glob("sub/.*.tmp"))  # nothing left behind by the atomic write


def test_apply_model_sets_phi_and_keeps_position_and_spray_axis() -> None:
    R_task = matrix_from_zyz(np.array([0.0, math.pi / 2, 0.0]))
    m = _model(R_task)
    rng = np.random.default_rng(2)
    s = rng.uniform(m.domain_min, m.domain_max, size=(15, 5))
    T = np.zeros((15, 4, 4))
    T[:, :3, :3] = R_task @ matrix_from_zyz(np.column_stack([s[:, 3], s[:, 4],
                                                             rng.uniform(-3, 3, 15)]))
    T[:, :3, 3] = s[:, :3]
    T[:, 3, 3] = 1
    s2, _ = task_of_pose(m, T)
    np.testing.assert_allclose(s2, s, atol=1e-12)
    out = apply_model(m, T)
    np.testing.assert_allclose(out[:, :3, 3], T[:, :3, 3])
    np.testing.assert_allclose(out[:, :3, 2], T[:, :3, 2], atol=1e-12)
    phi = zyz_from_matrix(R_task.T @ out[:, :3, :3])[:, 2]
    d = np.remainder(phi + m.p(s) + math.pi, 2 * math.pi) - math.pi
    np.testing.assert_allclose(d, 0.0, atol=1e-12)


def test_unknown_schema_is_refused() -> None:
    doc = json.loads(dumps_model(_model()))
    doc["schema"] = "rapidgen.model/99"
    with pytest.raises(UserError, match="unknown schema"):
        loads_model(json.dumps(doc), "m.json")


@pytest.mark.parametrize(("path", "value", "message"), [
    (("terms", 0, "psi"), ["tan", 1.0], "terms\\[0\\].psi"),
    (("terms", 1, "powers"), [1, -1, 0], "terms\\[1\\].powers"),
    (("normalisation", "scale"), [1, 1, 0, 1, 1], "normalisation.scale"),
    (("domain", "min"), [0, 0, 0], "domain.min"),
    (("task_frame", "quaternion"), [2, 0, 0, 0], "unit quaternion"),
    (("samples",), -1, "samples"),
])
def test_malformed_fields_are_named(path: tuple[object, ...], value: object,
                                    message: str) -> None:
    doc = json.loads(dumps_model(_model()))
    node = doc
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value
    with pytest.raises(UserError, match=message) as exc:
        loads_model(json.dumps(doc), "m.json")
    assert exc.value.format().startswith("m.json: error: model file:")


def test_json_syntax_errors_have_a_position(tmp_path: Path) -> None:
    f = tmp_path / "bad.json"
    f.write_text('{\n  "schema": "rapidgen.model/1",\n  "robot": {,\n}\n', encoding="utf-8")
    with pytest.raises(UserError) as exc:
        load_model(f)
    text = exc.value.format()
    assert text.startswith(f"{f}:3:13: error: model file is not valid JSON")
    with pytest.raises(UserError, match="model file does not exist"):
        load_model(tmp_path / "missing.json")

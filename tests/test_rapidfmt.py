"""The one number filter and the identifier checks of the code generator
(rapidgen.rapid.formatting)."""

from __future__ import annotations

import locale
import math
import re
import struct

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from rapidinterp.reserved import RESERVED_WORDS

from rapidgen.errors import UserError
from rapidgen.rapid.formatting import (
    UNUSED_EXTAX,
    check_identifier,
    check_unique,
    format_int,
    format_num,
    format_string,
    identifier_problem,
    sanitise_identifier,
)

# A RAPID num literal as rapidgen writes it (the kernel grammar allows more, e.g. ".5").
NUM_RE = re.compile(r"-?(0|[1-9][0-9]*)(\.[0-9]+)?(E[+-][0-9]{2,})?\Z")


def f32(x: float) -> float:
    return float(np.float32(x))


def significant_digits(text: str) -> int:
    mant = text.lstrip("-").split("E")[0].replace(".", "").lstrip("0")
    return len(mant.rstrip("0")) or 1


finite_f32 = st.integers(0, 2**32 - 1).map(
    lambda b: struct.unpack("<f", struct.pack("<I", b))[0]).filter(math.isfinite)


@settings(max_examples=3000, deadline=None)
@given(finite_f32)
def test_every_float32_round_trips_exactly_and_shortest(x: float) -> None:
    text = format_num(x)
    assert NUM_RE.match(text), text
    assert f32(float(text)) == f32(x) or (x == 0 and float(text) == 0)
    # Shortest: no literal with one significant digit less reads back to the same float32.
    d = significant_digits(text)
    if d > 1 and x != 0:
        shorter = f"{x:.{d - 2}e}"
        assert f32(float(shorter)) != f32(x), (x, text, shorter)


@settings(max_examples=500, deadline=None)
@given(st.floats(allow_nan=False, allow_infinity=False, min_value=-3.4e38, max_value=3.4e38))
def test_doubles_print_their_float32_rounding(x: float) -> None:
    text = format_num(x)
    assert f32(float(text)) == f32(x)


@pytest.mark.parametrize(("value", "text"), [
    (0.0, "0"), (-0.0, "0"), (1.0, "1"), (-2.0, "-2"), (100.0, "100"), (0.1, "0.1"),
    (173.205, "173.205"), (0.866025, "0.866025"), (1 / 3, "0.33333334"),
    (8.62312e-05, "8.62312E-05"), (9e9, "9E+09"), (1e7, "1E+07"), (9999999.0, "9999999"),
    (-1.5e-30, "-1.5E-30"),
])
def test_known_literals(value: float, text: str) -> None:
    assert format_num(value) == text


def test_unused_external_axis_is_robotstudios_9e09() -> None:
    assert UNUSED_EXTAX == "9E+09"
    assert format_num(9e9) == UNUSED_EXTAX
    assert f32(float(UNUSED_EXTAX)) == f32(9e9)


@pytest.mark.parametrize(("value", "words"), [
    (float("nan"), "NaN"), (float("inf"), "infinity"), (-float("inf"), "infinity"),
    (1e39, "beyond the range"), (-3.5e38, "beyond the range"), ("abc", "not a number"),
])
def test_bad_numbers_are_refused_with_what_they_are(value: object, words: str) -> None:
    with pytest.raises(UserError) as exc:
        format_num(value, "term 3 coefficient")  # type: ignore[arg-type]
    assert words in exc.value.message
    assert "term 3 coefficient" in exc.value.message


def test_numbers_ignore_the_locale() -> None:
    old = locale.setlocale(locale.LC_NUMERIC)
    tried = 0
    for name in ("de_DE.UTF-8", "de_DE.utf8", "fr_FR.UTF-8", "fr_FR.utf8", "nl_NL.UTF-8"):
        try:
            locale.setlocale(locale.LC_NUMERIC, name)
        except locale.Error:
            continue
        try:
            assert locale.localeconv()["decimal_point"] == ","
            assert format_num(1234.5) == "1234.5"
            assert format_num(-0.25) == "-0.25"
            tried += 1
        finally:
            locale.setlocale(locale.LC_NUMERIC, old)
    if not tried:
        pytest.skip("no locale with a decimal comma is installed")


def test_integers() -> None:
    assert format_int(3) == "3"
    assert format_int(-8388608) == "-8388608"
    assert format_int(np.int64(7)) == "7"
    with pytest.raises(UserError, match="expected an integer"):
        format_int(2.5, "cf4")
    with pytest.raises(UserError, match="8388608"):
        format_int(8388609)


def test_strings() -> None:
    assert format_string('say "hi"') == '"say ""hi"""'
    assert format_string("a\\b") == '"a\\\\b"'
    assert format_string("x" * 80) == '"' + "x" * 80 + '"'
    with pytest.raises(UserError, match="at most 80"):
        format_string("x" * 81, "message")
    with pytest.raises(UserError, match="printable ASCII"):
        format_string("Größe")


@pytest.mark.parametrize("name", ["a", "main", "pPath_1", "X" * 32, "RedTarget", "v500z"])
def test_valid_identifiers(name: str) -> None:
    assert identifier_problem(name) is None
    assert check_identifier(name) == name


@pytest.mark.parametrize(("name", "words"), [
    ("", "empty"),
    ("X" * 33, "33 characters"),
    ("1path", "start with a letter"),
    ("_path", "start with a letter"),
    ("my-path", "'-' is not allowed"),
    ("my path", "' ' is not allowed"),
    ("pfad\u00e4", "is not allowed"),
    ("\u00e4pfad", "start with a letter"),
    ("MODULE", "reserved word"),
    ("endIf", "reserved word"),
    ("while", "reserved word"),
])
def test_invalid_identifiers_are_refused_with_the_reason(name: str, words: str) -> None:
    with pytest.raises(UserError) as exc:
        check_identifier(name, "program name")
    assert words in exc.value.message
    assert "program name" in exc.value.message


def test_every_reserved_word_is_refused_in_any_case() -> None:
    assert "ENDMODULE" in RESERVED_WORDS
    for w in RESERVED_WORDS:
        for spelling in (w, w.lower(), w.capitalize()):
            assert identifier_problem(spelling) is not None


@pytest.mark.parametrize(("raw", "expected"), [
    ("car_door", "car_door"),
    ("car-door path", "car_door_path"),
    ("  door (v2)  ", "door_v2"),
    ("3d-stroke", "P3d_stroke"),
    ("while", "while_"),
    ("Module", "Module_"),
    ("a" * 40, "a" * 32),
    ("tür", "t_r"),
])
def test_sanitised_names(raw: str, expected: str) -> None:
    out = sanitise_identifier(raw)
    assert out == expected
    assert identifier_problem(out) is None


def test_sanitise_respects_a_shorter_limit_and_refuses_nothing_to_keep() -> None:
    assert sanitise_identifier("abcdefghijklmnop_qrs", max_length=17) == "abcdefghijklmnop"
    for raw in ("", "---", "   ", "äöü"):
        with pytest.raises(UserError, match="no letters or digits"):
            sanitise_identifier(raw, "path name")


def test_names_that_differ_only_in_case_clash() -> None:
    check_unique(["pDoor", "tGun", "main"])
    with pytest.raises(UserError, match="ignores case"):
        check_unique(["pDoor", "tGun", "PDOOR"], "program names")

"""The function space of the paper's eqs. (11)-(12): polynomials times modified Fourier factors.

A basis function of the task s = (x, y, z, psi, theta) is evaluated on the *normalised* task
``u = (s - center) / scale`` (the box normalisation maps the fit's domain onto [-1, 1]^5;
the fit may move the centres and widen the angle scales, see :mod:`rapidgen.fit.fitting`):

    p_k(u) = u_x^a * u_y^b * u_z^c * f(u_psi) * g(u_theta)

with f, g each one of ``("one", 0)`` (the factor 1), ``("cos", w)`` = cos(w u) or
``("sin", w)`` = sin(w u). The Fourier factors are the *modified* truncated Fourier series of
Huybrechs and Olver (2009) on [-1, 1], the one the paper's eq. (15) uses:
{1, cos(k pi u), sin((k - 1/2) pi u)}, k = 1, 2, ... The half-integer sine frequencies make the
series converge fast on a non-periodic interval (no Gibbs jump at the ends), which is why the
paper's fit has terms such as cos(0.5 psi) and cos(1.5 psi).

The exact evaluation formula is the contract of ``docs/model-format.md``; the generated RAPID
must compute the same thing.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]

FACTOR_KINDS = ("one", "cos", "sin")


@dataclass(frozen=True)
class Term:
    """One basis function: polynomial powers of (u_x, u_y, u_z) and two Fourier factors.

    ``psi`` and ``theta`` are ``(kind, w)`` with kind in ``FACTOR_KINDS``; w is the angular
    frequency applied to the normalised angle u (dimensionless, so cos(w u) with u in [-1, 1]).
    """

    powers: tuple[int, int, int]
    psi: tuple[str, float] = ("one", 0.0)
    theta: tuple[str, float] = ("one", 0.0)

    def __post_init__(self) -> None:
        if len(self.powers) != 3 or any(int(a) != a or a < 0 for a in self.powers):
            raise ValueError(f"powers must be three non-negative integers, got {self.powers}")
        for name, (kind, w) in (("psi", self.psi), ("theta", self.theta)):
            if kind not in FACTOR_KINDS:
                raise ValueError(f"{name} factor kind must be one of {FACTOR_KINDS}, got {kind!r}")
            if kind == "one" and w != 0:
                raise ValueError(f"{name} factor 'one' takes frequency 0, got {w}")
            if kind != "one" and not (math.isfinite(w) and w > 0):
                raise ValueError(f"{name} factor frequency must be positive, got {w}")

    @property
    def degree(self) -> int:
        """Total polynomial degree a + b + c."""
        return int(sum(self.powers))

    def label(self) -> str:
        """A readable formula in the normalised variables, e.g. ``ux*cos(1pi*upsi)``."""
        parts: list[str] = []
        for name, a in zip(("ux", "uy", "uz"), self.powers, strict=True):
            if a == 1:
                parts.append(name)
            elif a > 1:
                parts.append(f"{name}^{a}")
        for name, (kind, w) in (("upsi", self.psi), ("utheta", self.theta)):
            if kind != "one":
                parts.append(f"{kind}({w / math.pi:.4g}pi*{name})")
        return "*".join(parts) if parts else "1"


def modified_fourier_factors(order: int) -> list[tuple[str, float]]:
    """``[one, cos(pi u), sin(pi u / 2), cos(2 pi u), sin(3 pi u / 2), ...]`` up to ``order``."""
    if order < 0:
        raise ValueError("order must be >= 0")
    out: list[tuple[str, float]] = [("one", 0.0)]
    for k in range(1, order + 1):
        out.append(("cos", k * math.pi))
        out.append(("sin", (k - 0.5) * math.pi))
    return out


def polynomial_powers(max_degree: int) -> list[tuple[int, int, int]]:
    """All (a, b, c) with a + b + c <= max_degree, by increasing degree."""
    out = [(a, b, c)
           for deg in range(max_degree + 1)
           for a in range(deg, -1, -1)
           for b in range(deg - a, -1, -1)
           for c in [deg - a - b]]
    return out


def candidate_terms(max_degree: int = 2, fourier_order: int = 2) -> list[Term]:
    """The dictionary the term selection picks from: every polynomial of total degree
    <= ``max_degree`` times every pair of modified Fourier factors up to ``fourier_order``.
    The constant term comes first."""
    factors = modified_fourier_factors(fourier_order)
    return [Term(pw, fp, ft)
            for pw in polynomial_powers(max_degree)
            for fp in factors
            for ft in factors]


def _factor(kind: str, w: float, u: FloatArray) -> FloatArray:
    if kind == "one":
        return np.ones_like(u)
    if kind == "cos":
        return np.cos(w * u)
    if kind == "sin":
        return np.sin(w * u)
    raise ValueError(f"unknown factor kind {kind!r}")


def design_matrix(terms: Sequence[Term], u: FloatArray) -> FloatArray:
    """Basis functions evaluated on normalised task points: ``A[..., k] = p_k(u)``.

    ``u[..., 5]`` is (u_x, u_y, u_z, u_psi, u_theta), dimensionless.
    """
    u = np.asarray(u, dtype=float)
    if u.shape[-1] != 5:
        raise ValueError(f"u must have a last axis of 5, got shape {u.shape}")
    cache: dict[tuple[int, object], FloatArray] = {}

    def power(i: int, a: int) -> FloatArray:
        key = (i, a)
        if key not in cache:
            cache[key] = u[..., i] ** a
        return cache[key]

    def factor(i: int, f: tuple[str, float]) -> FloatArray:
        key = (i, f)
        if key not in cache:
            cache[key] = _factor(f[0], f[1], u[..., i])
        return cache[key]

    cols = []
    for t in terms:
        col = power(0, t.powers[0]) * power(1, t.powers[1]) * power(2, t.powers[2])
        col = col * factor(3, t.psi) * factor(4, t.theta)
        cols.append(col)
    if not cols:
        return np.zeros((*u.shape[:-1], 0))
    return np.stack(cols, axis=-1)


@dataclass(frozen=True)
class Normalisation:
    """``u = (s - center) / scale`` per task component (x, y, z in m; psi, theta in rad)."""

    center: FloatArray
    scale: FloatArray

    @staticmethod
    def from_box(lo: FloatArray, hi: FloatArray, min_scale: Sequence[float] | None = None
                 ) -> Normalisation:
        """Maps the box [lo, hi] onto [-1, 1]^5. A degenerate side (a flat panel has a constant
        x, say) gets at least ``min_scale`` (default 1 mm and 0.1 deg) so u stays finite."""
        lo = np.asarray(lo, dtype=float)
        hi = np.asarray(hi, dtype=float)
        floor = np.asarray(min_scale if min_scale is not None
                           else [1e-3, 1e-3, 1e-3, math.radians(0.1), math.radians(0.1)])
        return Normalisation(center=(lo + hi) / 2, scale=np.maximum((hi - lo) / 2, floor))

    def apply(self, s: FloatArray) -> FloatArray:
        """Normalised task u[..., 5] (dimensionless) from s[..., 5] (m, rad)."""
        return (np.asarray(s, dtype=float) - self.center) / self.scale


def evaluate(terms: Sequence[Term], coefs: FloatArray, norm: Normalisation, s: FloatArray
             ) -> FloatArray:
    """p(s) in rad for task points s[..., 5] (m, rad): ``sum_k coef_k p_k((s - c) / h)``."""
    a = design_matrix(terms, norm.apply(s))
    return np.asarray(a @ np.asarray(coefs, dtype=float), dtype=float)

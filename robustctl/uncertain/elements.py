"""Uncertain elements: small, validated, immutable value objects whose arithmetic builds LFTs.

:class:`UReal` (a real parameter in a range), :class:`UComplex` (a complex parameter in a disc)
and :class:`ULTIDyn` (a stable ``p × m`` dynamic uncertainty with ``‖Δ‖∞ ≤ bound``). Each is the
upper LFT of a constant matrix and its normalised perturbation (``δ ∈ [−1, 1]``, ``|δ| ≤ 1`` or
``‖Δ_n‖∞ ≤ 1``).

Arithmetic on elements (``2 + 0.5*k``, ``1/k``, products, ``umat`` of them) builds a
:class:`~robustctl.uncertain.UMatrix` ``X = F_u(M, Δ)``; with a system it builds an
:class:`~robustctl.uncertain.UncertainSystem`. As MATLAB's ``ureal``/``umat`` do, each operation
is exact and keeps the LFT small: inversion reuses the same δ (so ``1/(J0 (1 + w δ))`` needs one
δ), the same element appearing twice becomes one repeated block, and redundant repetitions are
removed by a structured controllability/observability reduction
(:func:`~robustctl.uncertain.reduce_lft`).

A :class:`UReal` whose nominal is not the centre of its range uses MATLAB's bilinear
normalisation ``p = nominal + b δ / (1 − a δ)`` (with ``p(−1) = lo``, ``p(0) = nominal``,
``p(1) = hi``); with the harmonic-mean nominal, ``1/p`` is then exactly affine in δ.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from numbers import Number

import numpy as np

from .._validate import finite_real
from ..errors import UncertaintyError
from ._algebra import Operand
from ._kernel import Lft, element_block_structure, evaluate, of_element
from .blocks import BlockStructure

__all__ = ["UComplex", "ULTIDyn", "UReal"]


def _check_name(name) -> str:
    if not isinstance(name, str) or not name:
        raise UncertaintyError(f"an uncertain element needs a non-empty string name; got {name!r}")
    return name


class _Element(Operand):
    """Immutability, equality by value, and the element's own LFT."""

    __slots__ = ()

    def __setattr__(self, key, value):
        raise AttributeError(
            f"{type(self).__name__} is immutable; build a new one instead of setting {key!r}"
        )

    def __eq__(self, other) -> bool:
        return type(other) is type(self) and self._key() == other._key()

    def __hash__(self) -> int:
        return hash(self._key())

    def _as_lft(self) -> Lft:
        return of_element(self)

    @property
    def blocks(self) -> BlockStructure:
        """The element's own block (named)."""
        return element_block_structure(((self, 1),))

    def evaluate(self, values: Mapping | None = None, *, normalized: bool = False) -> np.ndarray:
        """The element's value as a matrix (see :meth:`UMatrix.evaluate`)."""
        return evaluate(self._as_lft(), values, normalized=normalized)


class UReal(_Element):
    """An uncertain real parameter.

    Parameters
    ----------
    name : str
        Identifies the parameter: the same name in two expressions is the same parameter.
    nominal : float
    range : (lo, hi), optional
        ``lo < nominal < hi``.
    percent : float or (float, float), optional
        ``±percent`` of ``|nominal|``, or (minus, plus) percentages, e.g. ``(-10, 20)``.
    plusminus : float or (float, float), optional
        ``±plusminus``, or (minus, plus) deviations, e.g. ``(-0.2, 0.3)``.
    Give exactly one of range, percent, plusminus.

    Examples
    --------
    >>> k = UReal("k", 2.0, percent=25)
    >>> k.range
    (1.5, 2.5)
    >>> float((1 / k).evaluate({"k": 2.5})[0, 0])
    0.4
    """

    __slots__ = ("_a", "_b", "name", "nominal", "range")
    kind = "real"

    def __init__(
        self, name: str, nominal: float, range=None, *, percent=None, plusminus=None
    ) -> None:
        set_ = object.__setattr__
        set_(self, "name", _check_name(name))
        nom = finite_real(f"UReal {name!r}: nominal", nominal, UncertaintyError)
        given = [g for g in (range, percent, plusminus) if g is not None]
        if len(given) != 1:
            raise UncertaintyError(
                f"UReal {name!r}: give exactly one of range=(lo, hi), percent= or plusminus=; "
                f"got {len(given)}"
            )
        if percent is not None and nom == 0:
            raise UncertaintyError(
                f"UReal {name!r}: percent={percent!r} of a zero nominal is zero, so the range "
                "would be the single point 0; give the deviation in absolute terms, e.g. "
                "plusminus=0.1 or range=(-0.1, 0.1)"
            )
        if range is not None:
            lo, hi = self._pair("range", range)
        else:
            spec = percent if percent is not None else plusminus
            scale = abs(nom) / 100.0 if percent is not None else 1.0
            dlo, dhi = self._deviation("percent" if percent is not None else "plusminus", spec)
            lo, hi = nom + dlo * scale, nom + dhi * scale
        if not lo < hi:
            raise UncertaintyError(f"UReal {name!r}: the range needs lo < hi; got ({lo}, {hi})")
        if not lo < nom < hi:
            raise UncertaintyError(
                f"UReal {name!r}: the nominal {nom} must lie strictly inside the range ({lo}, {hi})"
            )
        up, down = hi - nom, nom - lo
        set_(self, "nominal", nom)
        set_(self, "range", (lo, hi))
        set_(self, "_a", (up - down) / (up + down))
        set_(self, "_b", 2.0 * up * down / (up + down))

    def _pair(self, label: str, value) -> tuple[float, float]:
        try:
            lo, hi = value
        except (TypeError, ValueError):
            raise UncertaintyError(
                f"UReal {self.name!r}: {label} must be a pair (lo, hi); got {value!r}"
            ) from None
        where = f"UReal {self.name!r}: {label}"
        return (
            finite_real(f"{where}[0]", lo, UncertaintyError),
            finite_real(f"{where}[1]", hi, UncertaintyError),
        )

    def _deviation(self, label: str, value) -> tuple[float, float]:
        if isinstance(value, Number):
            v = finite_real(f"UReal {self.name!r}: {label}", value, UncertaintyError)
            if v <= 0:
                raise UncertaintyError(f"UReal {self.name!r}: {label} must be positive; got {v}")
            return -v, v
        dlo, dhi = self._pair(label, value)
        if not dlo < 0 < dhi:
            raise UncertaintyError(
                f"UReal {self.name!r}: {label} as a pair is (minus, plus) with minus < 0 < plus; "
                f"got {value!r}"
            )
        return dlo, dhi

    def _key(self):
        return ("real", self.name, self.nominal, self.range)

    def __repr__(self) -> str:
        return f"UReal({self.name!r}, {self.nominal!r}, range={self.range!r})"

    @property
    def shape(self) -> tuple[int, int]:
        """Size ``(rows, cols)`` of the normalised block."""
        return (1, 1)

    def lft_matrix(self) -> np.ndarray:
        """``[[a, 1], [b, nominal]]``: the element is ``F_u(·, δ) = nominal + b δ/(1 − a δ)``."""
        return np.array([[self._a, 1.0], [self._b, self.nominal]])

    def normalize(self, value) -> float:
        """The δ at which the parameter equals ``value`` (±1 at the ends of the range)."""
        v = finite_real(f"value of {self.name!r}", value, UncertaintyError)
        dv = v - self.nominal
        den = self._b + self._a * dv
        if den == 0:
            raise UncertaintyError(
                f"{self.name!r} = {v} is not reachable by this parameterisation (it is the pole "
                "of the "
                "bilinear map); choose a value nearer the range"
            )
        return dv / den

    def denormalize(self, delta) -> float:
        """The physical value at the normalised ``delta``."""
        d = finite_real(f"δ of {self.name!r}", delta, UncertaintyError)
        return self.nominal + self._b * d / (1.0 - self._a * d)


class UComplex(_Element):
    """An uncertain complex parameter ``nominal + radius·δ``, ``|δ| ≤ 1``.

    Examples
    --------
    >>> c = UComplex("c", 1.0, 0.5)
    >>> complex(c.evaluate({"c": 1.5j})[0, 0])
    1.5j
    """

    __slots__ = ("name", "nominal", "radius")
    kind = "complex"

    def __init__(self, name: str, nominal: complex, radius: float) -> None:
        set_ = object.__setattr__
        set_(self, "name", _check_name(name))
        try:
            nom = complex(nominal)
        except (TypeError, ValueError):
            raise UncertaintyError(
                f"UComplex {name!r}: nominal must be a number; got {nominal!r}"
            ) from None
        if not (math.isfinite(nom.real) and math.isfinite(nom.imag)):
            raise UncertaintyError(f"UComplex {name!r}: nominal must be finite; got {nom}")
        r = finite_real(f"UComplex {name!r}: radius", radius, UncertaintyError)
        if r <= 0:
            raise UncertaintyError(f"UComplex {name!r}: radius must be positive; got {r}")
        set_(self, "nominal", nom)
        set_(self, "radius", r)

    def _key(self):
        return ("complex", self.name, self.nominal, self.radius)

    def __repr__(self) -> str:
        return f"UComplex({self.name!r}, {self.nominal!r}, {self.radius!r})"

    @property
    def shape(self) -> tuple[int, int]:
        return (1, 1)

    def lft_matrix(self) -> np.ndarray:
        M = np.array([[0.0, 1.0], [self.radius, self.nominal]], dtype=complex)
        return M.real if self.nominal.imag == 0 else M

    def normalize(self, value) -> complex:
        v = complex(value)
        if not (math.isfinite(v.real) and math.isfinite(v.imag)):
            raise UncertaintyError(f"value of {self.name!r} must be finite; got {v}")
        return (v - self.nominal) / self.radius

    def denormalize(self, delta) -> complex:
        return self.nominal + self.radius * complex(delta)


class ULTIDyn(_Element):
    """A stable, ``p × m`` linear time-invariant uncertainty with ``‖Δ‖∞ ≤ bound``.

    Examples
    --------
    >>> d = ULTIDyn("unmod", shape=(1, 2), bound=0.1)
    >>> (0.5 * d).blocks
    BlockStructure([('full', 1, 2)])
    """

    __slots__ = ("bound", "name", "shape")
    kind = "full"

    def __init__(self, name: str, shape=(1, 1), bound: float = 1.0) -> None:
        set_ = object.__setattr__
        set_(self, "name", _check_name(name))
        try:
            p, m = (int(s) for s in shape)
            ok = all(int(s) == s for s in shape) and p >= 1 and m >= 1
        except (TypeError, ValueError):
            ok = False
        if not ok:
            raise UncertaintyError(
                f"ULTIDyn {name!r}: shape must be (p, m) of positive integers; got {shape!r}"
            )
        b = finite_real(f"ULTIDyn {name!r}: bound", bound, UncertaintyError)
        if b <= 0:
            raise UncertaintyError(f"ULTIDyn {name!r}: bound must be positive; got {b}")
        set_(self, "shape", (p, m))
        set_(self, "bound", b)

    def _key(self):
        return ("full", self.name, self.shape, self.bound)

    def __repr__(self) -> str:
        return f"ULTIDyn({self.name!r}, shape={self.shape!r}, bound={self.bound!r})"

    @property
    def nominal(self) -> np.ndarray:
        return np.zeros(self.shape)

    def lft_matrix(self) -> np.ndarray:
        """``[[0, I_m], [bound·I_p, 0]]``: the element is ``bound·Δ_n``."""
        p, m = self.shape
        return np.block([[np.zeros((m, p)), np.eye(m)], [self.bound * np.eye(p), np.zeros((p, m))]])

    def normalize(self, value):
        """``value / bound`` (a matrix or a system, of shape p × m)."""
        return value * (1.0 / self.bound)

    def denormalize(self, delta):
        return delta * self.bound

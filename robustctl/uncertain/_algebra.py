"""The operators of everything uncertain: elements, UMatrix and UncertainSystem share them.

``a + b``, ``a − b``, ``a * b``, ``a @ b``, ``a / b``, ``−a``, ``a ** n`` turn both operands into
kernel LFTs (numbers and arrays into constants, python-control systems into LFTs with states),
apply the interconnection of the kernel, and wrap the result: an uncertain matrix when both sides
are static, an uncertain system (a plain ``StateSpace`` when no uncertainty is left) when either
is a system. As in python-control and MATLAB, a static 1 × 1 operand broadcasts: times a matrix
it is a scalar (``c I``, on the side that repeats it less), plus a matrix it is added to every
entry (``ones · c · ones``, so an uncertain c enters once).

Why the two wrapper classes register here (a hook, kept to two entries): an operator method can
return an instance of a class defined above its own module only by importing it, and
``UReal * tf`` must return an UncertainSystem, while UncertainSystem needs UReal (the element
behind a block given only by its kind) and ``umat``; so one direction has to be bound late.
:class:`Operand` is that one place: ``class UMatrix(Operand, wraps="static")`` and
``class UncertainSystem(Operand, wraps="dynamic")`` fill the table when they are defined, which
is before any operand exists (every module of the package is imported through its
``__init__``, which defines both). Conversion, broadcasting and the choice of interconnection
are written once, here.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from numbers import Number
from typing import ClassVar, Literal

import control
import numpy as np

from ..errors import DimensionError, UncertaintyError
from ..lft import as_statespace
from ._kernel import Lft, constant, inv, matmul, of_statespace
from ._structured import add, append, postmul, premul, scale

__all__ = ["Operand", "as_lft", "is_system", "wrap"]


class Operand(ABC):
    """Operators shared by uncertain elements, matrices and systems (see the module text).

    A subclass provides :meth:`_as_lft`; a wrapper class (``wraps="static"`` or
    ``"dynamic"``) also ``_from_lft(lft)``, building itself around a kernel LFT.
    """

    __slots__ = ()
    # numpy must not broadcast over an uncertain operand: defer to our reflected operators
    __array_ufunc__ = None
    _wrappers: ClassVar[dict[bool, type]] = {}
    _is_system: ClassVar[bool] = False

    def __init_subclass__(cls, *, wraps: Literal["static", "dynamic"] | None = None, **kwargs):
        super().__init_subclass__(**kwargs)
        if wraps is not None:
            cls._is_system = wraps == "dynamic"
            Operand._wrappers[cls._is_system] = cls

    @abstractmethod
    def _as_lft(self) -> Lft:
        """The kernel LFT of this operand."""

    def __add__(self, other):
        return _binary(self, other, _add)

    def __radd__(self, other):
        return _binary(other, self, _add)

    def __sub__(self, other):
        return _binary(self, other, _sub)

    def __rsub__(self, other):
        return _binary(other, self, _sub)

    def __mul__(self, other):
        return _binary(self, other, _mul)

    def __rmul__(self, other):
        return _binary(other, self, _mul)

    def __matmul__(self, other):
        return _binary(self, other, _product)

    def __rmatmul__(self, other):
        return _binary(other, self, _product)

    def __truediv__(self, other):
        return _binary(self, other, _div)

    def __rtruediv__(self, other):
        return _binary(other, self, _div)

    def __neg__(self):
        return wrap(scale(self._as_lft(), -1.0), dynamic=self._is_system)

    def __pos__(self):
        return wrap(self._as_lft(), dynamic=self._is_system)

    def __pow__(self, n: int):
        if not isinstance(n, int | np.integer) or isinstance(n, bool):
            raise UncertaintyError(
                f"only integer powers of uncertain quantities are exact LFTs; got {n!r}"
            )
        lft = self._as_lft()
        base = lft if n >= 0 else inv(lft)
        if base.shape[0] != base.shape[1]:
            raise DimensionError(f"a power needs a square quantity; got shape {base.shape}")
        out = constant(np.eye(base.shape[0]))
        for _ in range(abs(int(n))):
            out = _product(out, base)
        return wrap(out, dynamic=self._is_system)


def is_system(x) -> bool:
    """Whether ``x`` is a (plain or uncertain) system rather than a static quantity."""
    return isinstance(x, control.InputOutputSystem) or (isinstance(x, Operand) and x._is_system)


def as_lft(x, argname: str, *, dynamic: bool) -> Lft:
    """``x`` as a kernel LFT; ``dynamic``: in an interconnection of systems.

    Raises
    ------
    UncertaintyError, DimensionError
        For what cannot take part: an uncertain system among static entries, a non-number,
        NaN; in an interconnection of systems, what :func:`robustctl.lft.as_statespace` refuses.
    """
    if isinstance(x, Operand):
        if x._is_system and not dynamic:
            raise UncertaintyError(
                f"{argname} is an uncertain system, but an uncertain matrix has static entries "
                "only; combine the system with * and + instead"
            )
        return x._as_lft()
    if dynamic:
        return of_statespace(as_statespace(x, argname))
    if isinstance(x, bool) or not isinstance(x, Number | np.ndarray | list | tuple):
        raise UncertaintyError(f"cannot combine an uncertain quantity with {type(x).__name__}")
    D = np.atleast_2d(np.asarray(x))
    if D.ndim != 2 or not np.issubdtype(D.dtype, np.number):
        raise DimensionError(
            f"a constant in uncertain arithmetic must be a scalar or 2-D matrix; got {x!r}"
        )
    if not np.all(np.isfinite(D)):
        raise UncertaintyError("a constant in uncertain arithmetic has NaN or infinite entries")
    return constant(D)


def wrap(lft: Lft, *, dynamic: bool):
    """The UMatrix (static) or the UncertainSystem / StateSpace (dynamic) around ``lft``."""
    return Operand._wrappers[dynamic]._from_lft(lft)


def _binary(a, b, op):
    dynamic = is_system(a) or is_system(b)
    la = as_lft(a, "left operand", dynamic=dynamic)
    lb = as_lft(b, "right operand", dynamic=dynamic)
    return wrap(op(la, lb), dynamic=dynamic)


def _static_scalar(lft: Lft) -> bool:
    return lft.shape == (1, 1) and lft.nstates == 0


def _add(la: Lft, lb: Lft) -> Lft:
    if la.shape != lb.shape:
        if _static_scalar(lb):
            lb = _spread(lb, la.shape)
        elif _static_scalar(la):
            la = _spread(la, lb.shape)
    return add(la, lb)


def _sub(la: Lft, lb: Lft) -> Lft:
    return _add(la, scale(lb, -1.0))


def _mul(la: Lft, lb: Lft) -> Lft:
    """``*``: a matrix product (series connection), or scaling when one side is a static scalar."""
    if _static_scalar(la) and lb.shape != (1, 1):
        return _scalar_times(la, lb)
    if _static_scalar(lb) and la.shape != (1, 1):
        return _scalar_times(lb, la)
    return _product(la, lb)


def _product(la: Lft, lb: Lft) -> Lft:
    """``@``: by a constant a structured scaling (shared operands stay visible), else series."""
    if la.is_constant:
        return premul(la, lb)
    if lb.is_constant:
        return postmul(la, lb)
    return matmul(la, lb)


def _div(la: Lft, lb: Lft) -> Lft:
    return _mul(la, inv(lb))


def _scalar_times(s: Lft, X: Lft) -> Lft:
    """``s · X`` for a static 1 × 1 ``s``: ``(s I_p) X`` or ``X (s I_m)``, whichever repeats s
    less."""
    p, m = X.shape
    diag = s
    for _ in range(min(p, m) - 1):
        diag = append(diag, s)
    return _product(diag, X) if p <= m else _product(X, diag)


def _spread(c: Lft, shape: tuple[int, int]) -> Lft:
    """``ones(p, 1) · c · ones(1, m)``: the scalar c in every entry, entering once."""
    row = postmul(c, constant(np.ones((1, shape[1]))))
    return premul(constant(np.ones((shape[0], 1))), row)

"""Signal names carried from a generalized plant to its controller and closed loops.

python-control labels every signal; when the user named a group of P's channels (anything other
than its default ``u[i]``/``y[i]``), the controller ``u = K y`` reads P's measurement names and
drives P's control names, and the closed loop ``F_l(P, K)`` keeps P's exogenous input and
performance output names, as MATLAB's ``hinfsyn`` and ``lft`` do. A group left at the defaults
stays at the defaults of the new system.
"""

from __future__ import annotations

import re
from collections.abc import Sequence

import control as ct

__all__ = ["closed_loop_named", "controller_named", "feedback_controller_named", "given"]

_DEFAULT = re.compile(r"^[uyx]\[\d+\]$")  # python-control's generated labels


def given(labels: Sequence[str]) -> bool:
    """Whether any of ``labels`` was chosen by the user (not a python-control default)."""
    return any(_DEFAULT.match(label) is None for label in labels)


def _relabelled(sys: ct.StateSpace, inputs: Sequence[str] | None,
                outputs: Sequence[str] | None) -> ct.StateSpace:
    """``sys`` labelled with ``inputs``/``outputs`` where the user chose them, else defaults.

    Relabels in place (``update_names``, 30 times cheaper than a new StateSpace): every caller
    passes a system it has just built.
    """
    names = {}
    for key, labels, own, n in (("inputs", inputs, sys.input_labels, sys.ninputs),
                                ("outputs", outputs, sys.output_labels, sys.noutputs)):
        if labels is not None and given(labels):
            names[key] = list(labels)
        elif given(own):
            names[key] = n  # back to python-control's defaults
    if names:
        sys.update_names(**names)
    return sys


def controller_named(K: ct.StateSpace, P: ct.StateSpace, nmeas: int, ncon: int) -> ct.StateSpace:
    """``K`` with inputs named as P's last ``nmeas`` outputs and outputs as P's last ``ncon``
    inputs (defaults where P's are defaults)."""
    return _relabelled(K, P.output_labels[P.noutputs - nmeas:],
                       P.input_labels[P.ninputs - ncon:])


def closed_loop_named(CL: ct.StateSpace, P: ct.StateSpace, nmeas: int, ncon: int,
                      ) -> ct.StateSpace:
    """``CL = F_l(P, K)`` with P's exogenous input and performance output names (``CL`` as it
    is when its channels are not exactly P's ``w`` and ``z``, e.g. after a regularization)."""
    nw, nz = P.ninputs - ncon, P.noutputs - nmeas
    if (CL.ninputs, CL.noutputs) != (nw, nz):
        return CL
    return _relabelled(CL, P.input_labels[:nw], P.output_labels[:nz])


def feedback_controller_named(K: ct.StateSpace, G, *, reads_outputs: bool = True,
                              ) -> ct.StateSpace:
    """``K`` in a loop with the plant ``G``: outputs named as G's inputs; inputs as G's outputs
    when ``reads_outputs`` (``u = K y``), else left at the defaults (``u = K (r − y)``: K reads
    an error, not G's outputs)."""
    inputs = G.output_labels if reads_outputs else None
    return _relabelled(K, inputs, G.input_labels)

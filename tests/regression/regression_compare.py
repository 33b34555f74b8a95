"""Compare a report's numbers with the committed reference, quantity by quantity.

The reference (``reference_quick.json``) holds, per section, the ``numbers`` dict and the ``ours``
value of each comparison of a ``robustctl report bosch-scara --quick`` run, and the
*conditioning* of each float: how far it moved across the portability matrix (``make
portability``: OpenBLAS kernels, 1 and 2 threads, two hash seeds). A float passes when

    |ours − ref| <= max(atol + rtol·|ref|,  MARGIN · spread)

with ``(rtol, atol)`` the floor of the first rule in :data:`TOLERANCES` whose pattern matches the
quantity's path ``<section>.<key>.<subkey>...`` (list indices are ``[i]``), and ``spread`` the
measured conditioning. Ints, bools and strings are compared exactly, except

- the quantities of :data:`TOLERANCES` with an infinite tolerance (timings, quantities that are
  not unique: each says why), never compared;
- discrete outcomes chosen by a rule of the study (a reduced order, a D-K path, an LPV box):
  :data:`CRITERIA` checks the rule that chose them on the new numbers, instead of equality with a
  stored integer; the quantities that follow from such a choice (:data:`DEPENDS`) are compared
  only when the choice is the reference's.

Regenerate the reference with ``python tests/regression/make_reference.py`` after a deliberate
change, and say why in the commit message.
"""

from __future__ import annotations

import fnmatch
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

__all__ = ["CRITERIA", "DEPENDS", "MARGIN", "TOLERANCES", "Tolerance", "check_criteria",
           "compare", "reference_view", "spread_of", "tolerance_for"]


@dataclass(frozen=True)
class Tolerance:
    """Floor ``atol + rtol·|ref|`` of the tolerance of floats at paths matching ``pattern``."""

    pattern: str
    rtol: float
    atol: float
    why: str


# The measured spread is multiplied by this: six runs sample the rounding differences, they do
# not bound them; 5x leaves room for a kernel not in the matrix without reaching the percent-level
# moves of a deliberate model or weight change (the weight-change test proves one is caught).
MARGIN = 5.0

# First match wins: specific rules first. The finite rules are floors at the precision each
# computation is converged to; the measured spread raises them where rounding moves a quantity
# more (D-K iterations, LMI solves inside searches).
TOLERANCES: tuple[Tolerance, ...] = (
    Tolerance("*wall_time*", math.inf, math.inf,
              "timings are machine load, not results: recorded, never compared"),
    Tolerance("*figures_time_s", math.inf, math.inf,
              "time spent drawing a section's figures: recorded, never compared (a pattern "
              "'*time_s' also skipped results such as the LPV spiral's rise and settling times)"),
    Tolerance("*seconds*", math.inf, math.inf, "timings: recorded, never compared"),
    Tolerance("*wall_s", math.inf, math.inf, "timings (a simulation's wall time): never compared"),
    Tolerance("*controller_poles*", math.inf, math.inf,
              "not unique: the central H∞ controller near γ_opt has a pole that runs off to −∞ "
              "as γ → γ_opt, so its place depends on where the bisection stops (design 2: −7220 "
              "on one BLAS kernel, −2654 on another); γ and the loop's norms are compared"),
    Tolerance("*synthesis_iterations*", math.inf, math.inf,
              "count of γ-bisection steps: depends on where rounding puts the bracket; γ itself "
              "is compared"),
    Tolerance("lpv.numbers.lpv_conditioning", math.inf, math.inf,
              "a solver-path description (the backoff and ε reached), not a result"),
    Tolerance("lpv.numbers.gamma_opt_by_box_scale*", math.inf, math.inf,
              "the box search's trace: a scale whose LMI solve fails on one BLAS kernel may "
              "succeed on another; the chosen box is checked by its rule (CRITERIA)"),
    Tolerance("*omega_peak*", 0.5, 0.0,
              "frequency where a curve peaks: on a flat-topped curve the argmax jumps between "
              "near-equal local maxima (μ_RS of the μ design moved 142.5 -> 112.7 rad/s while its "
              "peak value moved 0.2 %, after a change of the μ upper-bound solver's start); the "
              "peak values are compared tightly, this only catches a different resonance"),
    Tolerance("robot_core.*", 1e-7, 1e-9,
              "closed-form kinematics/dynamics (RNE, Jacobians, calibrated masses): only rounding; "
              "1e-7 leaves room for the 2x2 mass calibration's conditioning and eig/det on grids"),
    Tolerance("plant_family.*", 1e-6, 1e-9,
              "state-space assembly, poles and frequency responses of a fixed model: rounding "
              "only, amplified by the 6-state eigenproblem (pole spread 0.5 ... 1800 rad/s)"),
    Tolerance("mu_synthesis.*", 1e-3, 1e-6,
              "D-K iteration: each D-scale fit (least squares on a frequency grid) and each "
              "γ bisection (rtol 1e-4) feeds the next step; the measured spread raises this "
              "where rounding grows along the iteration"),
    Tolerance("hinf_vs_mu.*", 1e-3, 1e-6, "reuses the D-K controller (see mu_synthesis)"),
    Tolerance("order_reduction.*", 1e-3, 1e-6,
              "Hankel SVs and reduced controllers of the D-K controller (see mu_synthesis)"),
    Tolerance("lpv.*", 2e-3, 1e-6,
              "LMI optimum from an interior-point solver (Clarabel, tolerances ~1e-8) inside a "
              "γ search; the simulated trajectory integrates it over many steps"),
    Tolerance("*", 1e-3, 1e-8,
              "H∞ γ found by bisection to rtol 1e-4 (two runs can stop at different points of "
              "the final bracket), μ upper bounds from an optimisation over D (and G) scalings "
              "and lower bounds from a power iteration, each converged to ~1e-4 relative; "
              "time-response metrics read off a fixed time grid"),
)


def tolerance_for(path: str) -> Tolerance:
    """The first tolerance rule whose pattern matches ``path``."""
    for rule in TOLERANCES:
        if fnmatch.fnmatchcase(path, rule.pattern):
            return rule
    raise LookupError(path)  # unreachable: the last rule matches everything


def reference_view(results: dict[str, Any]) -> dict[str, Any]:
    """The part of a results.json that is compared: per section, numbers and comparisons' ours."""
    return {
        sid: {
            "numbers": section["numbers"],
            "comparisons": {c["quantity"]: c["ours"] for c in section["comparisons"]},
        }
        for sid, section in results["sections"].items()
    }


def _is_number(x: Any) -> bool:
    return isinstance(x, int | float) and not isinstance(x, bool)


def _matches(path: str, patterns) -> bool:
    return any(fnmatch.fnmatchcase(path, p) for p in patterns)


def _never(path: str) -> bool:
    """A quantity that is recorded but never compared (an infinite tolerance rule)."""
    return math.isinf(tolerance_for(path).rtol)


# --- discrete outcomes: the rule that chose them, checked on the new numbers -----------------

# robustctl_plants.bosch_scara.sections.order_reduction.RP_TOLERANCE (checked in tests)
RP_TOLERANCE = 0.02
BOX_SCALES = (0.5, 0.45, 0.4, 0.35, 0.3, 0.25)  # ...sections.lpv.SCALES (checked in tests)
GAMMA_GROWTH = 1.25  # ...sections.lpv.GAMMA_GROWTH (checked in tests)


def _order_reduction(n: dict) -> list[str]:
    """The chosen order is the smallest tried whose loop is stable with RP within 2 % of full."""
    out, cands = [], n["candidates"]
    limit = (1 + RP_TOLERANCE) * n["full"]["rp"]["peak_upper"]
    passes = [c["stable"] and c["rp_peak_upper"] <= limit for c in cands]
    orders = [c["order"] for c in cands]
    if orders != sorted(orders):
        out.append(f"candidates are not tried in increasing order: {orders}")
    if not cands or not passes[-1] or any(passes[:-1]):
        out.append(f"chosen order {n['chosen_order']} is not the first candidate that passes "
                   f"(stable, RP <= {limit:.5g}): {list(zip(orders, passes, strict=True))}")
    elif cands[-1]["order"] != n["chosen_order"]:
        out.append(f"chosen_order {n['chosen_order']} != the passing candidate's {orders[-1]}")
    if passes and passes[-1] and n["reduced"]["rp"]["peak_upper"] > limit * (1 + 1e-9):
        out.append("the chosen controller's re-analysed RP peak exceeds the 2 % limit")
    return out


def _dk_path(iterations: list[dict], best: int, stop: str, order: int) -> list[str]:
    """Orders add up, bounds are ordered, the best iterate is the least stable μ_RP peak."""
    out = []
    if not iterations:
        return ["no D-K iterations recorded"]
    n0 = iterations[0]["controller_order"]
    for it in iterations:
        i = it["iteration"]
        if "dscale_orders" in it and it["dscale_order"] != 2 * sum(it["dscale_orders"]):
            out.append(f"iteration {i}: D-scale states {it['dscale_order']} != 2 x Σ "
                       f"{it['dscale_orders']} (each scaling enters as D and D⁻¹)")
        if it["controller_order"] != n0 + it["dscale_order"]:
            out.append(f"iteration {i}: controller order {it['controller_order']} != plant "
                       f"{n0} + D-scales {it['dscale_order']}")
        if it["stable"] and not it["peak_mu_lower"] <= it["peak_mu_upper"] * (1 + 1e-9):
            out.append(f"iteration {i}: μ lower {it['peak_mu_lower']} > upper "
                       f"{it['peak_mu_upper']}")
    stable = [it for it in iterations if it["stable"]]
    if stable:
        want = min(stable, key=lambda it: it["peak_mu_upper"])
        if iterations[best]["peak_mu_upper"] > want["peak_mu_upper"] * (1 + 1e-12):
            out.append(f"best iterate {best} is not the smallest stable μ_RP peak "
                       f"(iteration {want['iteration']})")
    if order != iterations[best]["controller_order"]:
        out.append(f"controller order {order} != the best iterate's "
                   f"{iterations[best]['controller_order']}")
    if stop not in ("max_iter", "converged", "target", "no improvement", "fit failed"):
        out.append(f"unknown stop reason {stop!r}")
    return out


def _mu_synthesis(n: dict) -> list[str]:
    return _dk_path(n["iterations"], n["best_iteration"], n["stop_reason"],
                    n["controller_order"])


def _jm_dk(n: dict) -> list[str]:
    out = []
    for case, d in n.items():
        if not (isinstance(d, dict) and isinstance(d.get("dk"), dict)):
            continue
        dk = d["dk"]
        if not 0 <= dk["best_iterate"] < dk["iterates"]:
            out.append(f"{case}: best iterate {dk['best_iterate']} outside 0..{dk['iterates']}")
        if not dk["mu_rp"] <= dk["mu_rp_start"] * (1 + 1e-9):
            out.append(f"{case}: the best D-K iterate ({dk['mu_rp']}) is worse than the start "
                       f"({dk['mu_rp_start']})")
    return out


LPV_BACKOFF_LADDER = tuple(5e-4 * 4.0**k for k in range(6))  # robustctl.lpv.synthesis._design


def _lpv_backoff(n: dict) -> list[str]:
    """The backoff ε is a step of lpv_hinfsyn's ladder (5e-4, then ×4 after each failure)."""
    eps = n["lpv_backoff"]
    if any(abs(eps - step) <= 1e-12 for step in LPV_BACKOFF_LADDER):
        return []
    return [f"lpv_backoff {eps} is not a step of the ladder {LPV_BACKOFF_LADDER}"]


def _lpv(n: dict) -> list[str]:
    return _lpv_box(n) + _lpv_backoff(n)


def _lpv_box(n: dict) -> list[str]:
    """The box is the largest scale tried whose γ* is within 25 % of the centre's."""
    scan, chosen = n["gamma_opt_by_box_scale"], n["reduced_box_scale"]
    limit = GAMMA_GROWTH * n["gamma_opt_centre_plant"]
    for s in BOX_SCALES:
        g = scan.get(f"{s:g}")
        ok = _is_number(g) and g <= limit
        if ok or s == BOX_SCALES[-1]:
            return [] if s == chosen else [
                f"reduced_box_scale {chosen} but the rule picks {s:g} (γ* {g} vs limit "
                f"{limit:.5g}): {scan}"]
    return []


@dataclass(frozen=True)
class Criterion:
    section: str
    check: Callable[[dict], list[str]]
    governs: tuple[str, ...]  # paths not compared by equality: the check decides them
    why: str


CRITERIA: tuple[Criterion, ...] = (
    Criterion("order_reduction", _order_reduction,
              ("order_reduction.numbers.chosen_order",
               "order_reduction.comparisons.kept order*"),
              "the smallest Hankel-norm order with a stable loop and RP within 2 % of full"),
    Criterion("mu_synthesis", _mu_synthesis,
              ("mu_synthesis.numbers.best_iteration", "mu_synthesis.numbers.stop_reason",
               "mu_synthesis.numbers.controller_order", "mu_synthesis.comparisons.μ controller "
               "order", "hinf_vs_mu.numbers.mu.order"),
              "automatic D-scale orders: the path may change where two fits are near-equal; "
              "orders must add up and the best iterate must be the least μ_RP"),
    Criterion("jm_sensitivity", _jm_dk,
              ("jm_sensitivity.numbers.*.dk.best_iterate",
               "jm_sensitivity.numbers.*.dk.controller_order",
               "jm_sensitivity.numbers.*.dk.stop_reason"),
              "short D-K runs: best iterate in range and no worse than the start"),
    Criterion("lpv", _lpv, ("lpv.numbers.reduced_box_scale", "lpv.comparisons.reduced box*",
                            "lpv.numbers.lpv_backoff"),
              "the largest box scale whose γ* stays within 25 % of the centre's; the smallest "
              "backoff of the ladder whose controller reconstruction succeeds"),
)

# Lists of records along a path chosen by a rule: compared record by record while the records'
# keys agree with the reference's, then no further (the rule is checked by CRITERIA).
PATH_LISTS: dict[str, tuple[str, ...]] = {
    "mu_synthesis.numbers.iterations": ("controller_order", "dscale_orders"),
    "order_reduction.numbers.candidates": ("order",),
}

# (choice, dependents): the dependents are compared only when the choice equals the reference's.
DEPENDS: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("mu_synthesis.numbers.controller_order",
     ("order_reduction.numbers.hsv", "order_reduction.numbers.full_order",
      "order_reduction.comparisons.full controller order")),
    ("order_reduction.numbers.chosen_order",
     ("order_reduction.numbers.reduced.*", "order_reduction.numbers.balanced_truncation.*",
      "order_reduction.comparisons.*order*", "order_reduction.comparisons.‖K − K_r‖∞*")),
    ("lpv.numbers.reduced_box_scale",
     ("lpv.numbers.lpv_*", "lpv.numbers.spiral_*", "lpv.numbers.frozen_*",
      "lpv.numbers.lti_frozen_reduced_box_vertices", "lpv.numbers.lti_quadratic_reduced_box",
      "lpv.comparisons.*")),
    # the controller is rebuilt at γ = (1 + ε)·γ*: a different ε is a different controller
    ("lpv.numbers.lpv_backoff",
     ("lpv.numbers.lpv_gamma", "lpv.numbers.lpv_frozen_*", "lpv.numbers.lpv_quadratic_*",
      "lpv.numbers.lpv_order", "lpv.numbers.spiral_*", "lpv.numbers.frozen_lpv_*",
      "lpv.comparisons.LPV gamma (reduced box, achieved)", "lpv.comparisons.spiral*")),
)


def _lookup(tree: dict, path: str) -> Any:
    node: Any = tree
    for key in path.split("."):
        if not isinstance(node, dict) or key not in node:
            return None
        node = node[key]
    return node


def skipped_paths(ours: dict, ref: dict) -> tuple[str, ...]:
    """Patterns not compared by equality for this pair: criteria-governed, and dependents of a
    choice that differs from the reference's."""
    out = [p for c in CRITERIA for p in c.governs]
    for choice, dependents in DEPENDS:
        if _lookup(ours, choice) != _lookup(ref, choice):
            out += [choice, *dependents]
    return tuple(out)


def check_criteria(ours: dict) -> list[str]:
    """Every discrete outcome of ``ours`` (a reference view) checked by its rule."""
    out = []
    for c in CRITERIA:
        if c.section in ours:
            out += [f"{c.section}: {p} ({c.why})" for p in c.check(ours[c.section]["numbers"])]
    return out


# --- floats: tolerance from the floor and the measured conditioning ---------------------------

def tolerance_of(path: str, ref: float, spread: dict[str, float] | None) -> float:
    """``max(atol + rtol·|ref|, MARGIN·spread)`` for the float at ``path`` (inf: not compared)."""
    rule = tolerance_for(path)
    floor = rule.atol + rule.rtol * abs(ref)
    return max(floor, MARGIN * (spread or {}).get(path, 0.0))


def _close(ours: Any, ref: Any, path: str, spread: dict[str, float] | None) -> str | None:
    if isinstance(ref, float) or isinstance(ours, float):
        if math.isinf(tolerance_for(path).rtol):
            return None
        if not (_is_number(ours) and _is_number(ref)):
            if isinstance(ours, float) and isinstance(ref, float) and math.isnan(ours) \
                    and math.isnan(ref):
                return None
            return f"{path}: {ours!r} is not comparable with reference {ref!r}"
        if math.isnan(ours) or math.isnan(ref) or math.isinf(ours) or math.isinf(ref):
            return None if (ours == ref or (math.isnan(ours) and math.isnan(ref))) else (
                f"{path}: {ours!r} != reference {ref!r}")
        tol = tolerance_of(path, ref, spread)
        if abs(ours - ref) <= tol:
            return None
        rule = tolerance_for(path)
        return (f"{path}: {ours!r} differs from reference {ref!r} by more than {tol:.3g} "
                f"(floor rtol={rule.rtol:g}, atol={rule.atol:g} ({rule.pattern}); measured "
                f"spread {(spread or {}).get(path, 0.0):.3g} x {MARGIN:g})")
    if type(ours) is not type(ref) or ours != ref:
        if math.isinf(tolerance_for(path).rtol):
            return None
        return f"{path}: {ours!r} != reference {ref!r}"
    return None


def compare(ours: Any, ref: Any, path: str = "", *, spread: dict[str, float] | None = None,
            skip: tuple[str, ...] | None = None) -> list[str]:
    """Every difference between ``ours`` and ``ref`` beyond tolerance, as readable lines.

    ``spread`` maps paths to their measured conditioning (the reference's ``conditioning``);
    ``skip`` defaults to :func:`skipped_paths` of the pair when called on whole views.

    Examples
    --------
    >>> compare({"a": {"gamma": 1.0001, "order": 5}}, {"a": {"gamma": 1.0, "order": 6}})
    ['a.order: 5 != reference 6']
    """
    if skip is None:
        skip = skipped_paths(ours, ref) if isinstance(ours, dict) and isinstance(ref, dict) \
            and not path else ()
    if path and _matches(path, skip):
        return []
    if isinstance(ref, dict):
        if not isinstance(ours, dict):
            return [f"{path}: expected a mapping, got {type(ours).__name__}"]
        sub = lambda k: f"{path}.{k}".lstrip(".")  # noqa: E731
        kept = lambda k: not (_matches(sub(k), skip) or _never(sub(k)))  # noqa: E731
        out = [sub(k) + ": missing (in the reference)" for k in ref if k not in ours and kept(k)]
        out += [sub(k) + ": new quantity (not in the reference)" for k in ours
                if k not in ref and kept(k)]
        for key in ref:
            if key in ours:
                out += compare(ours[key], ref[key], sub(key), spread=spread, skip=skip)
        return out
    if isinstance(ref, list):
        keys = PATH_LISTS.get(path)
        if not isinstance(ours, list) or (keys is None and len(ours) != len(ref)):
            size = len(ours) if isinstance(ours, list) else type(ours).__name__
            return [f"{path}: length {size} != reference length {len(ref)}"]
        out = []
        for i, (a, b) in enumerate(zip(ours, ref, strict=False)):
            if keys is not None and any(a.get(k) != b.get(k) for k in keys):
                break  # the path chosen by the rule parts here; CRITERIA checks the rest
            out += compare(a, b, f"{path}[{i}]", spread=spread, skip=skip)
        return out
    problem = _close(ours, ref, path, spread)
    return [] if problem is None else [problem]


def _floats(tree: Any, path: str = ""):
    if isinstance(tree, dict):
        for k, v in tree.items():
            yield from _floats(v, f"{path}.{k}".lstrip("."))
    elif isinstance(tree, list):
        for i, v in enumerate(tree):
            yield from _floats(v, f"{path}[{i}]")
    elif isinstance(tree, float) and math.isfinite(tree):
        yield path, tree


def comparable_floats(ours: Any, ref: Any, path: str = "", skip: tuple[str, ...] | None = None):
    """``(path, value)`` of every finite float of ``ours`` that :func:`compare` would compare
    with ``ref`` (the same skips: criteria, dependents of a different choice, diverged paths)."""
    if skip is None:
        skip = skipped_paths(ours, ref) if not path else ()
    if path and _matches(path, skip):
        return
    if isinstance(ref, dict) and isinstance(ours, dict):
        for key in ref:
            if key in ours:
                yield from comparable_floats(ours[key], ref[key], f"{path}.{key}".lstrip("."),
                                             skip)
    elif isinstance(ref, list) and isinstance(ours, list):
        keys = PATH_LISTS.get(path)
        if keys is None and len(ours) != len(ref):
            return
        for i, (a, b) in enumerate(zip(ours, ref, strict=False)):
            if keys is not None and any(a.get(k) != b.get(k) for k in keys):
                return
            yield from comparable_floats(a, b, f"{path}[{i}]", skip)
    elif isinstance(ours, float) and math.isfinite(ours) and _is_number(ref):
        yield path, ours


def spread_of(views: list[dict], ref: dict | None = None) -> dict[str, float]:
    """``max − min`` of every finite float over several reference views.

    With ``ref`` (the view the reference is made from), a view contributes a value only where
    :func:`compare` would compare it with ``ref``: the dependents of a discrete choice are
    measured among the runs that made the reference's choice, not across different choices.
    """
    values: dict[str, list[float]] = {}
    for view in views:
        pairs = _floats(view) if ref is None else comparable_floats(view, ref)
        for path, v in pairs:
            values.setdefault(path, []).append(v)
    return {p: max(vs) - min(vs) for p, vs in values.items() if len(vs) > 1}

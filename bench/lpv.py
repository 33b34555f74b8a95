"""SCARA joint-1 polytopic LPV synthesis (4 vertices): Clarabel vs SCS through cvxpy.

Run: python bench/lpv.py  (``--full-box``: only the SCARA full-box forms)

Same problem, same code path (:func:`robustctl.lpv.lpv_hinfsyn`), two conic solvers: prints each
solver's wall time for the whole synthesis (γ-optimal SDP, two back-off SDPs, four vertex-
controller SDPs), their ratio, the γ* and achieved γ of each and their relative difference, and
the a-posteriori quadratic H∞ bound of each closed loop checked with Clarabel. The design box is
the reduced box of the ``lpv`` study section (full-box synthesis is not well posed, see there);
the γ* of the full box is compared too (one SDP each). A seeded random 3-state, 4-vertex family
(well conditioned) is run the same way, to separate solver speed from the SCARA conditioning.

The badly scaled family (:func:`scaled_case`, also used by tests/test_lpv_scaled.py): one-vertex
mixed-sensitivity plants with weight poles at 1e-5 .. 1e-3 rad/s, actuator poles at 1e3 .. 1e4
rad/s, SISO and 2x2, states scaled by 1e±4. For each, γ* of :func:`lpv_hinfsyn` against
``hinfsyn`` (Riccati bisection, rtol 1e-6) on the unscaled and on the scaled realization, the
success rate, and the same run of the code at commit ``OLD`` (``git archive`` into a temporary
directory, one subprocess), so the old and new behaviour are measured side by side.

The SCARA full box with rate bounds (:func:`full_box_forms`): quadratic γ* against the affine
and the gridded-basis parameter-dependent Lyapunov designs, with their times; and the same basis
design on the joint model sampled on a 3 x 3 grid of the box (a :class:`GriddedSystem`, the
input form of a model known only on a grid) against the polytope, γ and time from the same run.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import control as ct
import numpy as np
from threadpoolctl import threadpool_limits

from robustctl.errors import RobustCtlError
from robustctl.hinf import augw, hinfsyn
from robustctl.lpv import (
    GriddedSystem,
    PolytopicSystem,
    lpv_gamma_opt,
    lpv_hinfsyn,
    quadratic_hinf,
    system_matrix,
)
from robustctl_plants.bosch_scara.designs import lpv_box_plants, lpv_generalized_plant, lpv_joint

SCALE = 0.35  # the reduced box the lpv section selects (largest with γ* <= 1.25 × centre)
OLD = "4868e31"  # the code before the scaled LMIs (explicit controller formulas, balancing)
FAMILY = range(16)  # seeds of the scaled family


@dataclass(frozen=True)
class ScaledCase:
    """One badly scaled mixed-sensitivity plant ``augw(G, W1, W2)`` and what makes it so."""

    seed: int
    plant: ct.StateSpace
    unscaled: ct.StateSpace
    channels: int
    weight_pole: float
    actuator_pole: float


def _diag(systems) -> ct.StateSpace:
    return systems[0] if len(systems) == 1 else ct.append(*systems)


def scaled_case(seed: int) -> ScaledCase:
    """Seeded plant: G = mix · diag(w0² wa / ((s + wa)(s² + 1.4 w0 s + w0²))), W1 = (0.5 s + wb)
    / (s + wp), W2 constant; SISO for even seeds, 2x2 for odd; states scaled by 10^U(-4, 4)."""
    rng = np.random.default_rng(seed)
    m = 1 + seed % 2
    wp, wa = 10.0 ** rng.uniform(-5, -3), 10.0 ** rng.uniform(3, 4)
    w0 = 10.0 ** rng.uniform(-0.5, 0.5, m)
    chans = [ct.tf2ss(ct.tf([w0[i] ** 2 * wa], [1.0, wa]) * ct.tf([1.0], [1.0, 1.4 * w0[i],
                                                                          w0[i] ** 2]))
             for i in range(m)]
    mix = np.eye(m) if m == 1 else (np.array([[1.0, 0.4], [-0.3, 1.0]])
                                    + 0.2 * rng.standard_normal((m, m)))
    G = _diag(chans) * ct.ss(np.zeros((0, 0)), np.zeros((0, m)), np.zeros((m, 0)), mix)
    wb = 10.0 ** rng.uniform(-1.5, -0.5)
    W1 = _diag([ct.tf2ss(ct.tf([0.5, wb], [1.0, wp]))] * m)
    W2 = ct.ss(np.zeros((0, 0)), np.zeros((0, m)), np.zeros((m, 0)),
               10.0 ** rng.uniform(-1.5, -0.5) * np.eye(m))
    P = augw(G, W1, W2)
    t = 10.0 ** rng.uniform(-4, 4, P.nstates)
    A, B, C, D = (np.asarray(x, dtype=float) for x in (P.A, P.B, P.C, P.D))
    scaled = ct.ss(A * t[None, :] / t[:, None], B / t[:, None], C * t[None, :], D)
    return ScaledCase(seed, scaled, P, m, wp, wa)


def _timed(fn):
    t0 = time.perf_counter()
    try:
        out = fn()
    except RobustCtlError as exc:
        return None, time.perf_counter() - t0, f"{type(exc).__name__}: {exc}"
    return out, time.perf_counter() - t0, ""


def random_family(seed: int = 0, n: int = 3) -> PolytopicSystem:
    """Affine family on [-1, 1]^2 with B2, C2, D12, D21 fixed (as in tests/test_lpv_synthesis)."""
    rng = np.random.default_rng(seed)
    A0 = rng.standard_normal((n, n))
    A0 -= (np.max(np.linalg.eigvals(A0).real) + 0.5) * np.eye(n)
    B, C = rng.standard_normal((n, 2)), rng.standard_normal((3, n))
    C[1] = 0.0
    dA = [0.3 * rng.standard_normal((n, n)) for _ in range(2)]
    D = np.array([[0.0, 0.0], [0.0, 1.0], [1.0, 0.0]])
    return PolytopicSystem.from_box(
        lambda p: ct.ss(A0 + p[0] * dA[0] + p[1] * dA[1], B, C, D), [-1.0, -1.0], [1.0, 1.0])


def benign() -> None:
    fam, out = random_family(), {}
    with threadpool_limits(1):
        for solver in ("CLARABEL", "SCS"):
            res, sec, err = _timed(lambda s=solver: lpv_hinfsyn(fam, 1, 1, solver=s))
            out[solver] = (res, sec)
            print(f"{solver:8s} random 4-vertex family: {sec:7.2f} s  "
                  f"{err or f'gamma* = {res.gamma_opt:.6g}, gamma = {res.gamma:.6g}'}")
    (rc, tc), (rs, ts) = out["CLARABEL"], out["SCS"]
    if rc is not None and rs is not None:
        print(f"random family: time ratio SCS/Clarabel {ts / tc:.2f}x, relative gamma* "
              f"difference {abs(rs.gamma_opt - rc.gamma_opt) / rc.gamma_opt:.2e}")


def _family_gammas() -> dict[int, tuple[float | None, str, float, float | None]]:
    """γ*, error, seconds and back-off ε of lpv_hinfsyn on each family member, with this code."""
    out = {}
    for seed in FAMILY:
        c = scaled_case(seed)
        res, sec, err = _timed(lambda c=c: lpv_hinfsyn(PolytopicSystem([c.plant], [[0.0]]),
                                                       c.channels, c.channels))
        out[seed] = (None if res is None else res.gamma_opt, err, sec,
                     None if res is None else res.backoff)
    return out


def _old_family() -> dict[int, tuple[float | None, str, float, float | None]] | None:
    """The family through the code at ``OLD``, in a subprocess (None where git is unavailable)."""
    root = Path(__file__).resolve().parents[1]
    with tempfile.TemporaryDirectory() as tmp:
        try:
            tar = subprocess.run(["git", "-C", str(root), "archive", OLD, "robustctl"],
                                 check=True, capture_output=True).stdout
            subprocess.run(["tar", "-x", "-C", tmp], input=tar, check=True)
        except (OSError, subprocess.CalledProcessError):
            return None
        code = ("import json, sys; sys.path.insert(1, sys.argv[1]); import bench.lpv as b; "
                "print(json.dumps(b._family_gammas()))")
        env = {**os.environ, "PYTHONPATH": os.pathsep.join([tmp, str(root)])}
        run = subprocess.run([sys.executable, "-c", code, str(root)], env=env, cwd=tmp,
                             capture_output=True, text=True)
        if run.returncode:
            return None
        return {int(k): tuple(v) for k, v in json.loads(run.stdout.splitlines()[-1]).items()}


def family() -> None:
    """Success rate and γ* against hinfsyn on the scaled family, beside the old code's."""
    with threadpool_limits(1):
        new, old = _family_gammas(), _old_family()
        ok = {"new": 0, "old": 0}
        n_ref = 0
        for seed in FAMILY:
            c = scaled_case(seed)
            ref, _, err_ref = _timed(lambda c=c: hinfsyn(c.unscaled, c.channels, c.channels,
                                                         rtol=1e-6).gamma)
            if ref is None:
                print(f"seed {seed:2d}: hinfsyn fails ({err_ref.split(':')[0]}); skipped")
                continue
            n_ref += 1
            raw, *_ = _timed(lambda c=c: hinfsyn(c.plant, c.channels, c.channels,
                                                 rtol=1e-6).gamma)
            cells = []
            for tag, runs in (("new", new), ("old", old)):
                if runs is None:
                    cells.append(f"{tag}: not measured")
                    continue
                g, err, sec, eps = runs[seed]
                good = g is not None and abs(g / ref - 1) <= 1e-3
                ok[tag] += good
                cells.append(f"{tag}: " + (f"gamma* {g:.6g} ({g / ref - 1:+.1e}, {sec:.1f} s, "
                                           f"backoff {eps:g})"
                                           if g is not None else err.split(" (")[0][:60]))
            raw_txt = "fails" if raw is None else f"{raw:.6g}"
            print(f"seed {seed:2d} ({c.channels}x{c.channels}, wp {c.weight_pole:.0e}, "
                  f"wa {c.actuator_pole:.0e}): hinfsyn {ref:.6g} (on the scaled realization "
                  f"{raw_txt}); " + "; ".join(cells))
        rate = {k: f"{v}/{n_ref}" for k, v in ok.items()}
        print(f"scaled family: gamma* within 1e-3 of hinfsyn: new {rate['new']}, old "
              f"{rate['old'] if old is not None else 'not measured'}")


#: Wu's basis functions for the full-box "basis" design: multi-affine in (p1, p2)
FULL_BOX_BASIS = (lambda p: 1.0, lambda p: p[0], lambda p: p[1], lambda p: p[0] * p[1])


def full_box_forms() -> None:
    """SCARA full box: quadratic vs affine vs gridded-basis γ and time (issue 14 part 5).

    The reference for every γ is the worst frozen H∞ optimum (hinfsyn) over a 5 x 5 grid of the
    box, a lower bound for any scheduled controller; times are ratios to the quadratic γ* SDP.
    """
    from robustctl_plants.bosch_scara import lpv_rate_bounds
    from robustctl_plants.bosch_scara.designs import lpv_frozen_optima

    _, full = lpv_box_plants(1.0)
    nu = lpv_rate_bounds()
    frozen = lpv_frozen_optima(5)["worst"]
    with threadpool_limits(1):
        gq, tq, eq = _timed(lambda: lpv_gamma_opt(full, 1, 1))
        print(f"full box, worst frozen optimum {frozen:.6g}; quadratic gamma* "
              f"{eq or f'{gq:.6g}'} ({tq:.1f} s)")
        runs = (("affine", {"lyapunov": "affine"}),
                ("affine, grid 4", {"lyapunov": "affine", "grid": 4}),
                ("basis (1, p1, p2, p1 p2)", {"lyapunov": "basis", "basis": FULL_BOX_BASIS}))
        out = {}
        for label, kw in runs:
            res, sec, err = _timed(lambda kw=kw: lpv_hinfsyn(full, 1, 1, rate_bounds=nu, **kw))
            out[label] = (res, sec, err)
            cell = err or (f"gamma* {res.gamma_opt:.6g}, gamma {res.gamma:.6g} "
                           f"({res.gamma / frozen:.3f} x frozen)")
            print(f"  {label:26s} {sec:7.1f} s ({sec / tq:5.1f} x quadratic): {cell}; under "
                  f"30 s: {sec < 30}")
        gridded_basis(full, nu, out["basis (1, p1, p2, p1 p2)"])


def gridded_basis(full: PolytopicSystem, nu, polytopic) -> None:
    """The basis design on the joint model sampled on the 3 x 3 grid of the box (the default
    design grid of the polytope, so both impose the LMIs at the same points) vs the polytope."""
    axes = {n: np.linspace(a, b, 3) for n, a, b in zip(full.names, full.lower, full.upper,
                                                       strict=True)}
    gsys = GriddedSystem(axes, lambda q: lpv_generalized_plant(lpv_joint(q)))
    dev = max(float(np.max(np.abs(S - system_matrix(full.at(q)))))
              for S, q in zip(gsys.system_matrices, gsys.points, strict=True))
    res, sec, err = _timed(lambda: lpv_hinfsyn(gsys, 1, 1, lyapunov="basis", rate_bounds=nu,
                                               basis=FULL_BOX_BASIS))
    rp, sp, ep = polytopic
    cell = err or f"gamma* {res.gamma_opt:.6g}, gamma {res.gamma:.6g}"
    ref = ep or f"gamma* {rp.gamma_opt:.6g}, gamma {rp.gamma:.6g}"
    print(f"  {'basis, GriddedSystem 3 x 3':26s} {sec:7.1f} s: {cell} (model deviation from the "
          f"polytope at the grid points {dev:.1e}); the PolytopicSystem: {sp:.1f} s, {ref}; "
          f"time ratio gridded/polytopic {sec / sp:.2f}x")


def main() -> int:
    if "--full-box" in sys.argv[1:]:
        full_box_forms()
        return 0
    family()
    benign()
    full_box_forms()
    _, gen = lpv_box_plants(SCALE)
    _, full = lpv_box_plants(1.0)
    rows = {}
    with threadpool_limits(1):
        for solver in ("CLARABEL", "SCS"):
            res, sec, err = _timed(lambda s=solver: lpv_hinfsyn(gen, 1, 1, solver=s))
            gfull, sec_full, err_full = _timed(lambda s=solver: lpv_gamma_opt(full, 1, 1, solver=s))
            rows[solver] = (res, sec, err, gfull, sec_full, err_full)
            status = err or f"gamma* = {res.gamma_opt:.6g}, gamma = {res.gamma:.6g}"
            print(f"{solver:8s} reduced box synthesis: {sec:7.2f} s  {status}")
            print(f"{'':8s} full box gamma* only:  {sec_full:7.2f} s  "
                  f"{err_full or f'gamma* = {gfull:.6g}'}")
            if res is not None:
                gq = quadratic_hinf(res.closed_loop_polytope())[0]
                print(f"{'':8s} a-posteriori quadratic H-inf of the closed loop: {gq:.6g}")
    (rc, tc, _, gc, tcf, _), (rs, ts, _, gs, tsf, _) = rows["CLARABEL"], rows["SCS"]
    print(f"time ratio SCS/Clarabel: synthesis {ts / tc:.2f}x, full-box gamma* {tsf / tcf:.2f}x")
    if rc is not None and rs is not None:
        d_opt = abs(rs.gamma_opt - rc.gamma_opt) / rc.gamma_opt
        d_ach = abs(rs.gamma - rc.gamma) / rc.gamma
        print(f"relative gamma difference: gamma* {d_opt:.2e}, achieved gamma {d_ach:.2e} "
              f"(target 1e-3); Clarabel under 5 s: {tc < 5.0}")
    if gc is not None and gs is not None:
        print(f"full-box gamma* difference: {abs(gs - gc) / gc:.2e}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

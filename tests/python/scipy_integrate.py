#!/usr/bin/env python3
"""Cross-check and benchmark ``squeal integrate`` against scipy's ``solve_ivp``.

This script shares no code with the Rust implementation (numpy + scipy only).
It reads a model in the squeal interchange format (a TOML file plus Matrix
Market files beside it) and integrates the equation of motion

    M u'' + D u' + K u + F_nl(u) = F_out

in first-order form ``y = [u, v]``, ``y' = [v, M^-1 (F_out - D v - K u - F_nl(u))]``.

Usage::

    # accuracy: re-integrate a squeal run with DOP853 at rtol 1e-11
    squeal integrate MODEL.toml --mu MU --t-end T --method rk --rtol R --atol A \
        --fixed-end --json OUT.json
    python3 tests/python/scipy_integrate.py check MODEL.toml OUT.json [--tol 1e-5]

    # speed: run both integrators with the same rtol/atol from the same state
    python3 tests/python/scipy_integrate.py bench MODEL.toml --squeal target/release/squeal \
        --mu MU --t-end T [--rtol 1e-6] [--atol 1e-9] [--repeat 3] [--json FILE]

    # self-test (no binary needed): RHS and solve_ivp against an exact solution
    python3 tests/python/scipy_integrate.py --selftest

``check`` and ``--selftest`` finish with the line ``N passed, M failed`` and
exit with 0 only if every check passed.

Contact law (as in docs/model-format.md)
----------------------------------------
Penetration ``delta = u[pad_normal] - u[disc_normal] - gap`` (no disc term on
rigid ground); ``F_c = kl delta + knl delta^3`` if ``delta > 0`` else 0.
``F_nl`` (left-hand side) is ``+F_c`` on pad_normal, ``-F_c`` on disc_normal,
``-mu sliding F_c`` on pad_tangent and ``+mu sliding F_c`` on disc_tangent.

Error measure of ``check``
--------------------------
For the final displacement (and, separately, velocity) vector::

    rel = max_i |u_squeal(T)_i - u_ref(T)_i| / max_t max_i |u_ref(t)_i - u_ref(t0)_i|

i.e. the error is measured against the amplitude of the motion over the run,
not against the (possibly much larger) static offset.  The reference uses
``rtol = 1e-11`` and ``atol = 1e-14 * scale`` with one scale per block (u, v):
the largest absolute entry of that block in the JSON's initial and final states.
The reference's own error is estimated by a second run at ``rtol = 1e-10``; the
check is only trusted (and passes) if that estimate is below ``tol / 10``.

Benchmark fairness
------------------
The scipy baseline is not handicapped: ``M^-1`` is formed once and folded into
``A = -M^-1 [K, D]`` and ``f0 = M^-1 F_out``, so one RHS call is one dense
mat-vec ``A @ y`` plus the contact terms.  The contacts are evaluated without
a Python loop: penetrations are gathered with integer index arrays
(``u[pad] - u[disc] - gap``), the force law is applied branch-free with
``np.maximum(delta, 0)``, and the forces are scattered through the precomputed
``M^-1 B`` (B = contact force directions at the given mu) in one mat-vec.  The
RHS is a closure (no attribute look-ups per call).  Only the ``solve_ivp`` call
is timed (model loading and set-up excluded, like squeal's ``wall_time_s``);
the minimum over ``--repeat`` runs is reported for both tools.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
import time
import tomllib
from dataclasses import dataclass, field

import numpy as np
import scipy.io
import scipy.linalg
from scipy.integrate import solve_ivp

# Reference integrator settings of `check`.
REF_METHOD = "DOP853"
REF_RTOL = 1e-11
REF_ATOL_FACTOR = 1e-14
# Looser run used to estimate the reference's own error.
EST_RTOL = 1e-10
EST_ATOL_FACTOR = 1e-13
# The reference is trusted if its estimated error is below tol * this.
REF_TRUST = 0.1
# Self-test tolerance against the matrix-exponential solution.
SELFTEST_TOL = 1e-8


# --------------------------------------------------------------------------
# Model (parsing copied from independent_cea.py; no imports between scripts)
# --------------------------------------------------------------------------
@dataclass
class Contact:
    """One node-to-node (or node-to-ground) contact element with friction."""

    pad_normal: int
    pad_tangent: int
    kl: float
    knl: float
    sliding: float
    disc_normal: int | None = None
    disc_tangent: int | None = None
    gap: float = 0.0


@dataclass
class Model:
    """Structural matrices, static load and contact elements."""

    name: str
    mass: np.ndarray
    stiffness: np.ndarray
    damping: np.ndarray
    load: np.ndarray
    contacts: list[Contact] = field(default_factory=list)
    mu_nominal: float | None = None

    @property
    def ndof(self) -> int:
        return self.mass.shape[0]


def _read_mtx(path: str) -> np.ndarray:
    """Read a Matrix Market file into a dense float array."""
    mat = scipy.io.mmread(path)
    if hasattr(mat, "toarray"):
        mat = mat.toarray()
    return np.asarray(mat, dtype=float)


def load_model(toml_path: str) -> Model:
    """Parse a squeal interchange model (TOML + Matrix Market files)."""
    with open(toml_path, "rb") as fh:
        doc = tomllib.load(fh)
    base = os.path.dirname(os.path.abspath(toml_path))
    sec = doc["model"]
    ndof = int(sec["dofs"])

    mass = _read_mtx(os.path.join(base, sec["mass"]))
    stiff = _read_mtx(os.path.join(base, sec["stiffness"]))
    if "damping" in sec:
        damp = _read_mtx(os.path.join(base, sec["damping"]))
    elif "rayleigh" in sec:
        alpha = float(sec["rayleigh"]["alpha"])
        beta = float(sec["rayleigh"]["beta"])
        damp = alpha * stiff + beta * mass
    else:
        damp = np.zeros((ndof, ndof))
    for label, mat in (("mass", mass), ("stiffness", stiff), ("damping", damp)):
        if mat.shape != (ndof, ndof):
            raise ValueError(f"{label} matrix is {mat.shape}, expected ({ndof}, {ndof})")

    load = np.zeros(ndof)
    if "load" in doc:
        for dof, val in zip(doc["load"]["dofs"], doc["load"]["values"], strict=True):
            load[int(dof)] += float(val)

    contacts = []
    for c in doc.get("contact", []):
        contacts.append(
            Contact(
                pad_normal=int(c["pad_normal"]),
                pad_tangent=int(c["pad_tangent"]),
                disc_normal=int(c["disc_normal"]) if "disc_normal" in c else None,
                disc_tangent=int(c["disc_tangent"]) if "disc_tangent" in c else None,
                kl=float(c["kl"]),
                knl=float(c["knl"]),
                sliding=float(c["sliding"]),
                gap=float(c.get("gap", 0.0)),
            )
        )
    mu_nom = doc.get("friction", {}).get("mu")
    return Model(sec.get("name", "model"), mass, stiff, damp, load, contacts,
                 None if mu_nom is None else float(mu_nom))


def write_model(model: Model, directory: str, rayleigh: tuple[float, float] | None = None) -> str:
    """Write a model in the interchange format (used by the self-test).

    With ``rayleigh=(alpha, beta)`` the damping is written as a Rayleigh table
    instead of a matrix file.
    """
    mats = [("M.mtx", model.mass), ("K.mtx", model.stiffness)]
    if rayleigh is None:
        mats.append(("D.mtx", model.damping))
    for fname, mat in mats:
        scipy.io.mmwrite(os.path.join(directory, fname), mat, precision=17)
    damping = ('damping = "D.mtx"' if rayleigh is None
               else f"rayleigh = {{ alpha = {rayleigh[0]!r}, beta = {rayleigh[1]!r} }}")
    nz = np.nonzero(model.load)[0]
    lines = ["[model]", f'name = "{model.name}"', f"dofs = {model.ndof}",
             'mass = "M.mtx"', 'stiffness = "K.mtx"', damping, "",
             "[load]", f"dofs = [{', '.join(str(int(i)) for i in nz)}]",
             f"values = [{', '.join(repr(float(model.load[i])) for i in nz)}]", "",
             "[friction]", f"mu = {model.mu_nominal or 0.0!r}"]
    for c in model.contacts:
        lines += ["", "[[contact]]", f"pad_normal = {c.pad_normal}",
                  f"pad_tangent = {c.pad_tangent}"]
        if c.disc_normal is not None:
            lines.append(f"disc_normal = {c.disc_normal}")
        if c.disc_tangent is not None:
            lines.append(f"disc_tangent = {c.disc_tangent}")
        lines += [f"kl = {c.kl!r}", f"knl = {c.knl!r}", f"sliding = {int(c.sliding)}",
                  f"gap = {c.gap!r}"]
    path = os.path.join(directory, "model.toml")
    with open(path, "w") as fh:
        fh.write("\n".join(lines) + "\n")
    return path


# --------------------------------------------------------------------------
# First-order right-hand side
# --------------------------------------------------------------------------
def contact_arrays(model: Model, mu: float) -> dict:
    """Index and parameter arrays of all contacts (the vectorised form).

    Returns ``pad`` (pad normal dofs), ``disc_rows``/``disc`` (positions in the
    contact list that have a disc normal dof, and those dofs), ``gap``, ``kl``,
    ``knl`` and ``B`` (n x nc): column j is dF_nl/dF_c of contact j at this mu.
    """
    n, cs = model.ndof, model.contacts
    b = np.zeros((n, len(cs)))
    for j, c in enumerate(cs):
        b[c.pad_normal, j] += 1.0
        b[c.pad_tangent, j] -= mu * c.sliding
        if c.disc_normal is not None:
            b[c.disc_normal, j] -= 1.0
        if c.disc_tangent is not None:
            b[c.disc_tangent, j] += mu * c.sliding
    disc_rows = [j for j, c in enumerate(cs) if c.disc_normal is not None]
    return {
        "pad": np.array([c.pad_normal for c in cs], dtype=np.intp),
        "disc_rows": np.array(disc_rows, dtype=np.intp),
        "disc": np.array([cs[j].disc_normal for j in disc_rows], dtype=np.intp),
        "gap": np.array([c.gap for c in cs], dtype=float),
        "kl": np.array([c.kl for c in cs], dtype=float),
        "knl": np.array([c.knl for c in cs], dtype=float),
        "B": b,
    }


def penetrations(model: Model, u: np.ndarray) -> np.ndarray:
    """Penetration delta of every contact (> 0: closed).

    u is one displacement vector (n,) or a trajectory (n, nt).
    """
    ca = contact_arrays(model, 0.0)
    gap = ca["gap"].reshape((-1,) + (1,) * (u.ndim - 1))
    d = u[ca["pad"]] - gap
    d[ca["disc_rows"]] -= u[ca["disc"]]
    return d


def make_rhs(model: Model, mu: float):
    """Fast first-order RHS ``f(t, y)`` for solve_ivp (see module docstring).

    ``M^-1`` is computed once; per call the work is one (n x 2n) mat-vec, two
    integer gathers, a few element-wise operations on nc contacts and one
    (n x nc) mat-vec.
    """
    n = model.ndof
    minv = np.linalg.inv(model.mass)
    a = -minv @ np.hstack([model.stiffness, model.damping])  # n x 2n
    f0 = minv @ model.load
    n2 = 2 * n
    empty = np.empty

    if not model.contacts:
        def rhs_linear(t, y):
            out = empty(n2)
            out[:n] = y[n:]
            out[n:] = a @ y + f0
            return out
        return rhs_linear

    ca = contact_arrays(model, mu)
    pad, gap, kl, knl = ca["pad"], ca["gap"], ca["kl"], ca["knl"]
    minv_b = minv @ ca["B"]  # n x nc
    maximum = np.maximum
    all_disc = ca["disc_rows"].size == len(model.contacts)
    some_disc = ca["disc_rows"].size > 0
    disc, disc_rows = ca["disc"], ca["disc_rows"]

    if all_disc:
        def rhs_disc(t, y):
            d = maximum(y[pad] - y[disc] - gap, 0.0)
            out = empty(n2)
            out[:n] = y[n:]
            out[n:] = a @ y + f0 - minv_b @ (d * (kl + knl * d * d))
            return out
        return rhs_disc

    def rhs_mixed(t, y):
        d = y[pad] - gap
        if some_disc:
            d[disc_rows] -= y[disc]
        d = maximum(d, 0.0)
        out = empty(n2)
        out[:n] = y[n:]
        out[n:] = a @ y + f0 - minv_b @ (d * (kl + knl * d * d))
        return out
    return rhs_mixed


def make_rhs_loop(model: Model, mu: float):
    """Plain, loop-based RHS straight from the contact law (self-test only)."""
    n = model.ndof

    def rhs(t, y):
        u, v = y[:n], y[n:]
        f_nl = np.zeros(n)
        for c in model.contacts:
            disc = u[c.disc_normal] if c.disc_normal is not None else 0.0
            delta = u[c.pad_normal] - disc - c.gap
            if delta > 0.0:
                fc = c.kl * delta + c.knl * delta**3
                f_nl[c.pad_normal] += fc
                f_nl[c.pad_tangent] -= mu * c.sliding * fc
                if c.disc_normal is not None:
                    f_nl[c.disc_normal] -= fc
                if c.disc_tangent is not None:
                    f_nl[c.disc_tangent] += mu * c.sliding * fc
        acc = np.linalg.solve(model.mass, model.load - model.damping @ v
                              - model.stiffness @ u - f_nl)
        return np.concatenate([v, acc])
    return rhs


# --------------------------------------------------------------------------
# Integration helpers
# --------------------------------------------------------------------------
@dataclass
class Run:
    """One solve_ivp run: trajectory at the accepted steps and counters."""

    t: np.ndarray
    y: np.ndarray  # (2n, nt)
    nfev: int
    wall_s: float
    status: int
    message: str

    @property
    def y_end(self) -> np.ndarray:
        return self.y[:, -1]


def integrate(model: Model, mu: float, t0: float, t1: float, y0: np.ndarray,
              rtol: float, atol, method: str = REF_METHOD) -> Run:
    """Integrate from (t0, y0) to t1 with solve_ivp; only the call is timed."""
    rhs = make_rhs(model, mu)
    start = time.perf_counter()
    sol = solve_ivp(rhs, (t0, t1), y0, method=method, rtol=rtol, atol=atol)
    wall = time.perf_counter() - start
    return Run(sol.t, sol.y, int(sol.nfev), wall, int(sol.status), str(sol.message))


def block_atol(n: int, y_states: list[np.ndarray], factor: float) -> np.ndarray:
    """Absolute tolerance vector ``factor * scale`` with one scale per block.

    The scale of the u (v) block is the largest |entry| of that block over the
    given states; a block that is zero in all of them gets scale 1.
    """
    atol = np.empty(2 * n)
    for sl in (slice(0, n), slice(n, 2 * n)):
        s = max(float(np.max(np.abs(y[sl]))) if y.size else 0.0 for y in y_states)
        atol[sl] = factor * (s if s > 0.0 and math.isfinite(s) else 1.0)
    return atol


def motion_scale(traj: np.ndarray) -> float:
    """max over time and components of |x(t) - x(t0)| (x: (k, nt) array).

    Falls back to a tiny multiple of |x(t0)| (or 1e-300) if nothing moves, so
    that the relative error stays defined.
    """
    amp = float(np.max(np.abs(traj - traj[:, :1]))) if traj.size else 0.0
    if amp > 0.0:
        return amp
    return max(1e-300, 1e-15 * float(np.max(np.abs(traj[:, 0]))) if traj.size else 1e-300)


def relative_errors(n: int, y_test: np.ndarray, y_ref: np.ndarray,
                    traj_ref: np.ndarray) -> tuple[float, float, float, float]:
    """(rel_u, rel_v, scale_u, scale_v) of y_test against y_ref."""
    s_u = motion_scale(traj_ref[:n])
    s_v = motion_scale(traj_ref[n:])
    e_u = float(np.max(np.abs(y_test[:n] - y_ref[:n]))) / s_u
    e_v = float(np.max(np.abs(y_test[n:] - y_ref[n:]))) / s_v
    return e_u, e_v, s_u, s_v


# --------------------------------------------------------------------------
# JSON of `squeal integrate`
# --------------------------------------------------------------------------
def _state(result: dict, key: str) -> tuple[float, np.ndarray]:
    """(t, y=[u, v]) of result[key] ('initial_state' or 'final_state')."""
    if key not in result:
        raise KeyError(f"JSON has no '{key}' (expected from `squeal integrate --json`)")
    st = result[key]
    u = np.asarray(st["u"], dtype=float)
    v = np.asarray(st["v"], dtype=float)
    return float(st["t"]), np.concatenate([u, v])


def _mu(result: dict, model: Model) -> float:
    """Friction coefficient of the run (JSON 'mu', else the model's)."""
    mu = result.get("mu")
    if isinstance(mu, list):
        mu = mu[0] if mu else None
    if mu is None:
        mu = model.mu_nominal
    if mu is None:
        raise KeyError("JSON has no 'mu' and the model no [friction] mu")
    return float(mu)


# --------------------------------------------------------------------------
# check
# --------------------------------------------------------------------------
@dataclass
class Check:
    name: str
    ok: bool
    detail: str


def check(model: Model, result: dict, tol: float = 1e-5, estimate_ref: bool = True,
          verbose: bool = True) -> list[Check]:
    """Re-integrate a squeal run with DOP853 and compare the final state."""
    out = print if verbose else (lambda *a, **k: None)
    n = model.ndof
    mu = _mu(result, model)
    t0, y0 = _state(result, "initial_state")
    t1, y1 = _state(result, "final_state")
    checks: list[Check] = []

    sizes = [len(result[k][x]) for k in ("initial_state", "final_state") for x in "uv"]
    size_ok = all(m == n for m in sizes)
    finite = bool(np.all(np.isfinite(y0)) and np.all(np.isfinite(y1)))
    checks.append(Check("state sizes and finiteness", size_ok and finite,
                        f"model {n} dofs; lengths of initial u, v / final u, v: "
                        f"{sizes[0]}, {sizes[1]} / {sizes[2]}, {sizes[3]}; finite {finite}"))
    if not (size_ok and finite):
        return checks

    atol = block_atol(n, [y0, y1], REF_ATOL_FACTOR)
    ref = integrate(model, mu, t0, t1, y0, REF_RTOL, atol)
    checks.append(Check("reference integration", ref.status == 0, ref.message))
    if ref.status != 0:
        return checks
    e_u, e_v, s_u, s_v = relative_errors(n, y1, ref.y_end, ref.y)

    out(f"Model '{model.name}': {n} dofs, {len(model.contacts)} contacts, mu = {mu:g}, "
        f"t = {t0:g} .. {t1:g} s")
    out(f"squeal : {result.get('steps', '-')} steps, "
        f"wall {result.get('wall_time_s', float('nan')):.4g} s")
    out(f"scipy  : {REF_METHOD} rtol {REF_RTOL:g}, atol {REF_ATOL_FACTOR:g}*scale, "
        f"{ref.t.size - 1} steps, {ref.nfev} RHS evaluations, {ref.wall_s:.4g} s")

    est = (float("nan"), float("nan"))
    if estimate_ref:
        loose = integrate(model, mu, t0, t1, y0, EST_RTOL,
                          block_atol(n, [y0, y1], EST_ATOL_FACTOR))
        est = relative_errors(n, loose.y_end, ref.y_end, ref.y)[:2]

    out("")
    out(f"{'quantity':<10} {'max |squeal - scipy|':>21} {'motion scale':>13} "
        f"{'rel. error':>11} {'ref. error est.':>16} {'tol':>8}  status")
    for label, err, scale, e_ref in (("u(T)", e_u, s_u, est[0]), ("v(T)", e_v, s_v, est[1])):
        ok = bool(err < tol)
        out(f"{label:<10} {err * scale:21.3e} {scale:13.3e} {err:11.2e} {e_ref:16.2e} "
            f"{tol:8.1e}  {'ok' if ok else 'FAIL'}")
        checks.append(Check(f"final {label[0]} vs DOP853", ok,
                            f"rel. error {err:.2e} (scale {scale:.3e}), tol {tol:.1e}"))
    if estimate_ref:
        worst = max(est)
        ok = bool(worst < REF_TRUST * tol)
        checks.append(Check("reference accuracy", ok,
                            f"|DOP853(rtol {EST_RTOL:g}) - DOP853(rtol {REF_RTOL:g})| "
                            f"rel. {worst:.2e}, must be < {REF_TRUST * tol:.1e}"))
    dt_end = abs(t1 - ref.t[-1])
    checks.append(Check("end time", dt_end <= 1e-12 * max(1.0, abs(t1)),
                        f"final_state.t = {t1!r}, reference ends at {float(ref.t[-1])!r}"))
    return checks


# --------------------------------------------------------------------------
# bench
# --------------------------------------------------------------------------
def run_squeal(binary: str, model_path: str, mu: float, t_end: float, rtol: float,
               atol: float) -> tuple[dict, float]:
    """Run ``squeal integrate`` once; return (its JSON, process wall time)."""
    with tempfile.TemporaryDirectory() as tmp:
        out_json = os.path.join(tmp, "run.json")
        cmd = [binary, "integrate", model_path, "--mu", repr(mu), "--t-end", repr(t_end),
               "--method", "rk", "--rtol", repr(rtol), "--atol", repr(atol),
               "--fixed-end", "--json", out_json]
        start = time.perf_counter()
        proc = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        wall = time.perf_counter() - start
        if proc.returncode != 0:
            raise RuntimeError(f"{' '.join(cmd)} exited with {proc.returncode}:\n"
                               f"{proc.stderr.strip()}")
        with open(out_json) as fh:
            return json.load(fh), wall


def bench(model_path: str, binary: str, mu: float | None, t_end: float, rtol: float,
          atol: float, repeat: int, method: str = REF_METHOD,
          json_out: str | None = None) -> dict:
    """Time squeal and solve_ivp on the same problem; print a markdown table."""
    model = load_model(model_path)
    if mu is None:
        if model.mu_nominal is None:
            raise SystemExit("--mu is required (the model has no [friction] mu)")
        mu = model.mu_nominal
    n = model.ndof
    repeat = max(1, repeat)

    sq_runs = [run_squeal(binary, model_path, mu, t_end, rtol, atol) for _ in range(repeat)]
    first = sq_runs[0][0]
    t0, y0 = _state(first, "initial_state")
    t1, y_sq = _state(first, "final_state")
    sq_int = min(float(r.get("wall_time_s", math.nan)) for r, _ in sq_runs)
    sq_proc = min(w for _, w in sq_runs)

    sp_runs = [integrate(model, mu, t0, t1, y0, rtol, atol, method) for _ in range(repeat)]
    sp = sp_runs[0]
    if sp.status != 0:
        raise RuntimeError(f"solve_ivp failed: {sp.message}")
    sp_wall = min(r.wall_s for r in sp_runs)
    e_u, e_v, _, _ = relative_errors(n, y_sq, sp.y_end, sp.y)
    ratio_int = sp_wall / sq_int if sq_int > 0 else math.nan
    ratio_proc = sp_wall / sq_proc

    nfev_sq = first.get("rhs_evaluations", first.get("nfev", "-"))
    print(f"Model '{model.name}': {n} dofs, {len(model.contacts)} contacts, mu = {mu:g}, "
          f"t = {t0:g} .. {t1:g} s, rtol {rtol:g}, atol {atol:g}, min of {repeat} run(s)\n")
    print("| method | steps | RHS evals | wall time [s] | scipy / squeal |")
    print("|---|---:|---:|---:|---:|")
    print(f"| squeal rk (integration, `wall_time_s`) | {first.get('steps', '-')} | {nfev_sq} "
          f"| {sq_int:.4g} | {ratio_int:.3g} |")
    print(f"| squeal rk (whole process) | {first.get('steps', '-')} | {nfev_sq} "
          f"| {sq_proc:.4g} | {ratio_proc:.3g} |")
    print(f"| scipy solve_ivp {method} | {sp.t.size} (sol.t size) | {sp.nfev} "
          f"| {sp_wall:.4g} | 1 |")
    print(f"\nfinal-state difference squeal vs scipy (both at rtol {rtol:g}; relative to the "
          f"motion amplitude): u {e_u:.2e}, v {e_v:.2e}")

    numbers = {
        "model": os.path.abspath(model_path), "mu": mu, "t_start": t0, "t_end": t1,
        "rtol": rtol, "atol": atol, "repeat": repeat,
        "squeal": {"binary": os.path.abspath(binary), "method": "rk",
                   "steps": first.get("steps"), "rhs_evaluations": first.get(
                       "rhs_evaluations", first.get("nfev")),
                   "wall_time_s": sq_int, "process_wall_s": sq_proc,
                   "wall_time_s_all": [float(r.get("wall_time_s", math.nan))
                                       for r, _ in sq_runs],
                   "process_wall_s_all": [w for _, w in sq_runs]},
        "scipy": {"method": method, "sol_t_size": int(sp.t.size), "nfev": sp.nfev,
                  "wall_time_s": sp_wall, "wall_time_s_all": [r.wall_s for r in sp_runs]},
        "ratio_scipy_over_squeal": {"integration": ratio_int if math.isfinite(ratio_int)
                                    else None, "process": ratio_proc},
        "final_state_rel_difference": {"u": e_u, "v": e_v},
    }
    if json_out:
        with open(json_out, "w") as fh:
            json.dump(numbers, fh, indent=2)
            fh.write("\n")
        print(f"wrote {json_out}")
    return numbers


# --------------------------------------------------------------------------
# Self-test
# --------------------------------------------------------------------------
def oscillator_model(mu: float = 0.3) -> Model:
    """Damped 2-dof Hoffmann-type pad pressed onto rigid ground (linear contact).

    The load pushes the pad 1 mm into the contact spring (with a small
    negative gap), so small vibrations keep the contact closed and the system
    is exactly linear.
    """
    a1, a2 = math.radians(20.0), math.radians(40.0)
    k1, k2, k3 = 1.0e6, 1.0e6, 2.0e6
    c1, s1, c2, s2 = math.cos(a1), math.sin(a1), math.cos(a2), math.sin(a2)
    k = np.array([[k1 * c1**2 + k2 * c2**2, k1 * s1 * c1 + k2 * s2 * c2],
                  [k1 * s1 * c1 + k2 * s2 * c2, k1 * s1**2 + k2 * s2**2]])
    m = np.diag([1.0, 1.3])
    d = 2e-5 * k + 6.0 * m
    return Model("damped-2dof", m, k, d, np.array([0.0, 2.5e3]),
                 [Contact(pad_normal=1, pad_tangent=0, kl=k3, knl=0.0, sliding=1.0,
                          gap=-2e-4)], mu)


def closed_linear_system(model: Model, mu: float) -> tuple[np.ndarray, np.ndarray]:
    """(K_c, F) with F_nl(u) = K_c u + F_out - F when all contacts are closed, knl = 0.

    With every contact closed and linear, F_nl = B kl (W u - gap), so the
    motion obeys M u'' + D u' + (K + K_c) u = F with K_c = B diag(kl) W and
    F = F_out + B (kl gap).
    """
    ca = contact_arrays(model, mu)
    w = np.zeros((len(model.contacts), model.ndof))
    for j, c in enumerate(model.contacts):
        w[j, c.pad_normal] += 1.0
        if c.disc_normal is not None:
            w[j, c.disc_normal] -= 1.0
    kc = ca["B"] @ (ca["kl"][:, None] * w)
    return kc, model.load + ca["B"] @ (ca["kl"] * ca["gap"])


def exact_linear(model: Model, mu: float, y0: np.ndarray, times: np.ndarray) -> np.ndarray:
    """Exact y(t) of the model with every contact closed and knl = 0.

    y' = A y + c is advanced with the matrix exponential of the augmented
    matrix [[A, c], [0, 0]] (no inversion of A needed).
    """
    n = model.ndof
    kc, rhs_const = closed_linear_system(model, mu)
    minv = np.linalg.inv(model.mass)
    aug = np.zeros((2 * n + 1, 2 * n + 1))
    aug[:n, n:2 * n] = np.eye(n)
    aug[n:2 * n, :n] = -minv @ (model.stiffness + kc)
    aug[n:2 * n, n:2 * n] = -minv @ model.damping
    aug[n:2 * n, -1] = minv @ rhs_const
    z0 = np.append(y0, 1.0)
    return np.stack([(scipy.linalg.expm(aug * t) @ z0)[:-1] for t in times], axis=1)


def _exact_result(model: Model, mu: float, y0: np.ndarray, t_end: float) -> dict:
    """A `squeal integrate`-like JSON whose final state is exact."""
    n = model.ndof
    y1 = exact_linear(model, mu, y0, np.array([t_end]))[:, 0]
    return {"mu": mu, "steps": 0, "wall_time_s": 0.0,
            "initial_state": {"t": 0.0, "u": y0[:n].tolist(), "v": y0[n:].tolist()},
            "final_state": {"t": t_end, "u": y1[:n].tolist(), "v": y1[n:].tolist()}}


def selftest() -> list[Check]:
    """RHS vs a loop implementation; DOP853 vs expm; check() end to end."""
    checks: list[Check] = []
    rng = np.random.default_rng(7)

    # 1. Vectorised RHS == loop RHS (cubic law, disc and ground contacts, gaps,
    #    states with open and closed contacts).
    n = 6
    a = rng.normal(size=(n, n))
    k = a @ a.T * 1e5 + 3e5 * np.eye(n)
    mm = rng.normal(size=(n, n)) * 0.1
    mass = mm @ mm.T + np.eye(n)
    cs = [Contact(1, 0, 1.8e5, 5e9, 1.0, disc_normal=4, disc_tangent=5, gap=1e-5),
          Contact(3, 2, 9e4, 5e9, -1.0, disc_normal=4, disc_tangent=5),
          Contact(5, 0, 2e5, 1e9, 1.0, gap=-1e-5)]
    for label, contacts in (("mixed", cs), ("all disc", cs[:2]), ("ground only", cs[2:]),
                            ("none", [])):
        mdl = Model("rhs", mass, k, 1e-5 * k + 2.0 * mass, rng.normal(size=n) * 100,
                    contacts)
        fast, slow = make_rhs(mdl, 0.45), make_rhs_loop(mdl, 0.45)
        worst, n_open, n_closed = 0.0, 0, 0
        for _ in range(50):
            y = rng.normal(size=2 * n) * 2e-4
            ref = slow(0.0, y)
            worst = max(worst, float(np.max(np.abs(fast(0.0, y) - ref)) / np.max(np.abs(ref))))
            if contacts:
                d = penetrations(mdl, y[:n])
                n_open += int(np.sum(d <= 0))
                n_closed += int(np.sum(d > 0))
        checks.append(Check(f"vectorised RHS vs loop RHS ({label})", worst < 1e-12,
                            f"max rel. dev. {worst:.1e} over 50 states, contact states "
                            f"open/closed {n_open}/{n_closed}"))

    # 2. solve_ivp with the check settings against the exact linear solution.
    model = oscillator_model()
    mu = 0.3
    kc, f_closed = closed_linear_system(model, mu)
    u_st = np.linalg.solve(model.stiffness + kc, f_closed)  # static equilibrium
    y0 = np.concatenate([u_st + np.array([3e-5, -2e-5]), np.array([0.02, 0.01])])
    t_end = 0.08
    atol = block_atol(2, [y0], REF_ATOL_FACTOR)
    run = integrate(model, mu, 0.0, t_end, y0, REF_RTOL, atol)
    exact = exact_linear(model, mu, y0, run.t)
    s_u, s_v = motion_scale(exact[:2]), motion_scale(exact[2:])
    dev_u = float(np.max(np.abs(run.y[:2] - exact[:2]))) / s_u
    dev_v = float(np.max(np.abs(run.y[2:] - exact[2:]))) / s_v
    e_u, e_v, _, _ = relative_errors(2, run.y_end, exact[:, -1], exact)
    closed = float(np.min(penetrations(model, run.y[:2])))
    checks.append(Check("DOP853 vs expm, final state", max(e_u, e_v) < SELFTEST_TOL
                        and closed > 0,
                        f"rel. u {e_u:.1e}, v {e_v:.1e} (tol {SELFTEST_TOL:g}); "
                        f"min penetration {closed:.2e} m > 0"))
    checks.append(Check("DOP853 vs expm, all steps", max(dev_u, dev_v) < SELFTEST_TOL,
                        f"{run.t.size} steps, max rel. u {dev_u:.1e}, v {dev_v:.1e}; "
                        f"amplitudes u {s_u:.2e} m, v {s_v:.2e} m/s"))

    # 3. check() end to end through model files: exact JSON passes, perturbed fails.
    with tempfile.TemporaryDirectory() as tmp:
        loaded = load_model(write_model(model, tmp))
    same = all(np.array_equal(getattr(loaded, a_), getattr(model, a_))
               for a_ in ("mass", "stiffness", "damping", "load"))
    checks.append(Check("TOML/mtx round trip (damping matrix)", same,
                        "M, K, D, load re-read bit-identically"))
    with tempfile.TemporaryDirectory() as tmp:
        ray = load_model(write_model(model, tmp, rayleigh=(2e-5, 6.0)))
    dev = float(np.max(np.abs(ray.damping - model.damping)) / np.max(np.abs(model.damping)))
    checks.append(Check("TOML rayleigh = { alpha, beta }", dev < 1e-15,
                        f"D = alpha K + beta M, rel. dev. {dev:.1e}"))

    good = _exact_result(loaded, mu, y0, t_end)
    sub = check(loaded, good, tol=1e-7, verbose=False)
    checks.append(Check("check() accepts the exact final state (tol 1e-7)",
                        all(c.ok for c in sub),
                        "; ".join(f"{c.name}: {c.detail}" for c in sub if "vs" in c.name)))
    bad = json.loads(json.dumps(good))
    bad["final_state"]["u"][0] += 1e-4 * s_u
    sub = check(loaded, bad, tol=1e-5, estimate_ref=False, verbose=False)
    failed = sorted(c.name for c in sub if not c.ok)
    checks.append(Check("check() rejects u(T) perturbed by 1e-4 x amplitude",
                        failed == ["final u vs DOP853"], f"failed: {failed}"))
    return checks


# --------------------------------------------------------------------------
# CLI
# --------------------------------------------------------------------------
def report(checks: list[Check]) -> int:
    """Print the summary; return the process exit code."""
    print("\nSummary")
    width = max(len(c.name) for c in checks)
    for c in checks:
        print(f"  [{'PASS' if c.ok else 'FAIL'}] {c.name:<{width}}  {c.detail}")
    n_pass = sum(c.ok for c in checks)
    n_fail = len(checks) - n_pass
    print(f"{n_pass} passed, {n_fail} failed")
    return 0 if n_fail == 0 else 1


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--selftest", action="store_true",
                    help="RHS and solve_ivp against an exact solution (no binary needed)")
    sub = ap.add_subparsers(dest="cmd")

    pc = sub.add_parser("check", help="compare a `squeal integrate --json` run with DOP853")
    pc.add_argument("model", help="model TOML file")
    pc.add_argument("result", help="JSON written by `squeal integrate ... --fixed-end --json`")
    pc.add_argument("--tol", type=float, default=1e-5,
                    help="max relative error of u(T), v(T) (default 1e-5)")
    pc.add_argument("--no-ref-estimate", action="store_true",
                    help="skip the second (rtol 1e-10) run that estimates the reference error")

    pb = sub.add_parser("bench", help="time squeal integrate against solve_ivp")
    pb.add_argument("model", help="model TOML file")
    pb.add_argument("--squeal", required=True, help="path of the squeal binary")
    pb.add_argument("--mu", type=float, default=None, help="friction coefficient "
                    "(default: the model's [friction] mu)")
    pb.add_argument("--t-end", type=float, required=True, help="end time [s]")
    pb.add_argument("--rtol", type=float, default=1e-6)
    pb.add_argument("--atol", type=float, default=1e-9)
    pb.add_argument("--repeat", type=int, default=3, help="runs per tool; the minimum is kept")
    pb.add_argument("--scipy-method", default=REF_METHOD, choices=["DOP853", "RK45"],
                    help="solve_ivp method of the baseline (default DOP853)")
    pb.add_argument("--json", dest="json_out", metavar="FILE", help="write the numbers here")

    sub.add_parser("selftest", help="same as --selftest")
    args = ap.parse_args(argv)

    if args.selftest or args.cmd == "selftest":
        print("Self-test: vectorised RHS, DOP853 vs matrix exponential, check() end to end")
        return report(selftest())
    if args.cmd == "check":
        try:
            model = load_model(args.model)
            with open(args.result) as fh:
                result = json.load(fh)
            checks = check(model, result, args.tol, not args.no_ref_estimate)
        except (OSError, ValueError, KeyError) as exc:
            print(f"error: {exc.args[0] if isinstance(exc, KeyError) else exc}",
                  file=sys.stderr)
            return 1
        return report(checks)
    if args.cmd == "bench":
        try:
            bench(args.model, args.squeal, args.mu, args.t_end, args.rtol, args.atol,
                  args.repeat, args.scipy_method, args.json_out)
        except (OSError, RuntimeError, KeyError) as exc:
            print(f"error: {exc.args[0] if isinstance(exc, KeyError) else exc}",
                  file=sys.stderr)
            return 1
        return 0
    ap.print_help()
    return 2


if __name__ == "__main__":
    sys.exit(main())

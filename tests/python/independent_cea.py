#!/usr/bin/env python3
"""Independent cross-check of ``squeal stability`` (numpy + scipy only).

This script shares no code with the Rust implementation.  It reads a model in
the squeal interchange format (a TOML file plus Matrix Market files beside it),
and recomputes from scratch, for every friction coefficient mu:

* the static equilibrium ``K u + F_nl(u) = F_out`` (nonlinear contact springs,
  Coulomb friction with a constant sliding direction),
* the linearised contact/friction stiffness ``J_nl = dF_nl/du`` at that state,
* the complex eigenvalues ``s`` of ``M s^2 + D s + (K + J_nl) = 0``
  (first-order companion matrix + ``numpy.linalg.eig``),
* the Hopf points: values of mu where an eigenvalue pair crosses ``Re s = 0``
  from negative to positive, detected on a fine grid and refined with
  ``scipy.optimize.brentq`` (or with bisection for undamped systems, whose
  real parts are exactly zero before the modes coalesce).

It then compares these with the JSON written by
``squeal stability ... --json FILE``.

Usage::

    python3 tests/python/independent_cea.py MODEL.toml RESULT.json \
        [--tol-mu 1e-4] [--tol-f 1e-4] [--step 0.002]
    python3 tests/python/independent_cea.py --selftest

The last line printed is ``N passed, M failed``; the exit code is 0 only if
every check passed.

Sign conventions (as in the squeal model description)
-----------------------------------------------------
Penetration ``delta = u[pad_normal] - u[disc_normal] - gap`` (disc term 0 when
the counterface is rigid ground).  Contact force ``F_c = kl delta + knl delta^3``
if ``delta > 0`` else 0.  Physical force on the structure ``F_phys``:
``-F_c`` on pad_normal, ``+F_c`` on disc_normal, ``+mu F_c sliding`` on
pad_tangent and ``-mu F_c sliding`` on disc_tangent; ``F_nl = -F_phys``.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import tempfile
import tomllib
from dataclasses import dataclass, field

import numpy as np
import scipy.io
import scipy.optimize
from scipy.optimize import linear_sum_assignment

# A real part counts as "positive" (unstable) only above this fraction of |s|;
# this absorbs the round-off of eig for undamped systems (Re s = 0 exactly).
UNSTABLE_REL = 1e-8
# Relative residual accepted for the static equilibrium.
STATIC_REL_TOL = 1e-9
# Relative eigenvalue agreement required between JSON modes and numpy.
EIG_REL_TOL = 1e-6


# --------------------------------------------------------------------------
# Model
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


# --------------------------------------------------------------------------
# Contact forces, Jacobian, static equilibrium
# --------------------------------------------------------------------------
def contact_patterns(c: Contact, ndof: int, mu: float) -> tuple[np.ndarray, np.ndarray]:
    """Return (w, b) with delta = w.u - gap and F_nl contribution = F_c * b."""
    w = np.zeros(ndof)
    w[c.pad_normal] += 1.0
    if c.disc_normal is not None:
        w[c.disc_normal] -= 1.0
    # b = -(direction of F_phys per unit F_c)
    b = np.zeros(ndof)
    b[c.pad_normal] += 1.0
    if c.disc_normal is not None:
        b[c.disc_normal] -= 1.0
    b[c.pad_tangent] -= mu * c.sliding
    if c.disc_tangent is not None:
        b[c.disc_tangent] += mu * c.sliding
    return w, b


def nonlinear_force_and_jacobian(model: Model, u: np.ndarray, mu: float):
    """F_nl(u) and its Jacobian dF_nl/du (open contacts contribute nothing)."""
    n = model.ndof
    f = np.zeros(n)
    jac = np.zeros((n, n))
    for c in model.contacts:
        w, b = contact_patterns(c, n, mu)
        delta = w @ u - c.gap
        if delta > 0.0:
            fc = c.kl * delta + c.knl * delta**3
            kt = c.kl + 3.0 * c.knl * delta**2
            f += fc * b
            jac += kt * np.outer(b, w)
    return f, jac


def static_residual(model: Model, u: np.ndarray, mu: float) -> np.ndarray:
    """K u + F_nl(u) - F_out."""
    f_nl, _ = nonlinear_force_and_jacobian(model, u, mu)
    return model.stiffness @ u + f_nl - model.load


def static_equilibrium(model: Model, mu: float) -> np.ndarray:
    """Solve K u + F_nl(u) = F_out, starting from the all-closed linear problem."""
    n = model.ndof
    a = model.stiffness.copy()
    rhs = model.load.copy()
    for c in model.contacts:
        w, b = contact_patterns(c, n, mu)
        a += c.kl * np.outer(b, w)
        rhs += c.kl * c.gap * b
    u0 = np.linalg.solve(a, rhs)

    def fun(u):
        return static_residual(model, u, mu)

    def jac(u):
        return model.stiffness + nonlinear_force_and_jacobian(model, u, mu)[1]

    scale = max(np.linalg.norm(model.load), 1e-300)
    best = u0
    best_res = np.linalg.norm(fun(u0))
    for method in ("hybr", "lm"):
        sol = scipy.optimize.root(fun, best, jac=jac, method=method,
                                  options={"xtol": 1e-15} if method == "hybr"
                                  else {"xtol": 1e-15, "ftol": 1e-15})
        res = np.linalg.norm(fun(sol.x))
        if res < best_res:
            best, best_res = sol.x, res
        if best_res <= 1e-12 * scale:
            break
    # Newton polish (the active set is fixed near the solution).
    for _ in range(20):
        r = fun(best)
        if np.linalg.norm(r) <= 1e-14 * scale:
            break
        cand = best - np.linalg.solve(jac(best), r)
        if np.linalg.norm(fun(cand)) >= np.linalg.norm(r):
            break
        best = cand
    rel = np.linalg.norm(fun(best)) / max(scale, np.linalg.norm(model.stiffness @ best), 1e-300)
    if rel >= STATIC_REL_TOL and scale > 1e-300:
        raise RuntimeError(f"static equilibrium at mu={mu}: relative residual {rel:.2e}")
    return best


# --------------------------------------------------------------------------
# Complex eigenvalue analysis
# --------------------------------------------------------------------------
def eigenvalues(model: Model, mu: float) -> np.ndarray:
    """All 2n eigenvalues of M s^2 + D s + (K + J_nl(u0(mu))) = 0."""
    n = model.ndof
    u0 = static_equilibrium(model, mu)
    _, j_nl = nonlinear_force_and_jacobian(model, u0, mu)
    k_tot = model.stiffness + j_nl
    minv_k = np.linalg.solve(model.mass, k_tot)
    minv_d = np.linalg.solve(model.mass, model.damping)
    comp = np.zeros((2 * n, 2 * n))
    comp[:n, n:] = np.eye(n)
    comp[n:, :n] = -minv_k
    comp[n:, n:] = -minv_d
    return np.linalg.eigvals(comp)


def upper(s: np.ndarray) -> np.ndarray:
    """Oscillating eigenvalues (Im s > 0), sorted by frequency."""
    s = s[s.imag > 0.0]
    return s[np.argsort(s.imag)]


def is_unstable(s: complex) -> bool:
    return s.real > UNSTABLE_REL * abs(s)


@dataclass
class Hopf:
    mu: float
    frequency_hz: float
    method: str


def _window_max_re(model: Model, mu: float, f_c: float, width: float):
    """Eigenvalue with largest Re among Im s > 0 within +-width*f_c of f_c."""
    s = upper(eigenvalues(model, mu))
    f = s.imag / (2 * math.pi)
    sel = s[np.abs(f - f_c) <= width * f_c]
    if sel.size == 0:
        return None
    return sel[np.argmax(sel.real)]


def refine_crossing(model: Model, mu_a: float, mu_b: float, f_c: float,
                    step: float, mu_lo: float) -> Hopf:
    """Refine a stable->unstable crossing bracketed by [mu_a, mu_b]."""
    for width in (0.05, 0.01, 0.002):
        sb = _window_max_re(model, mu_b, f_c, width)
        if sb is None or not is_unstable(sb):
            continue
        a = mu_a
        sa = _window_max_re(model, a, f_c, width)
        if sa is None or is_unstable(sa):
            continue
        # Damped case: a clearly negative real part -> brentq on max Re.
        # Re slightly >= 0 (undamped, or just below the threshold): try moving
        # the left end a few grid steps back before falling back to bisection.
        tries = 0
        while sa.real > -UNSTABLE_REL * abs(sa) and tries < 3 and a - step >= mu_lo - 1e-15:
            cand = _window_max_re(model, a - step, f_c, width)
            if cand is None or is_unstable(cand):
                break
            a, sa, tries = a - step, cand, tries + 1
        if sa.real < -UNSTABLE_REL * abs(sa):
            def g(mu):
                s = _window_max_re(model, mu, f_c, width)
                return -1.0 if s is None else s.real / abs(s)
            root = scipy.optimize.brentq(g, a, mu_b, xtol=1e-14, rtol=8.9e-16, maxiter=200)
            s = _window_max_re(model, root, f_c, width)
            return Hopf(float(root), float(s.imag / (2 * math.pi)), f"brentq(w={width})")
        # Undamped: bisection on the predicate "max Re > 1e-8 |s|".
        lo, hi = a, mu_b
        s_hi = sb
        while hi - lo > 1e-13:
            mid = 0.5 * (lo + hi)
            s = _window_max_re(model, mid, f_c, width)
            if s is not None and is_unstable(s):
                hi, s_hi = mid, s
            else:
                lo = mid
        return Hopf(float(hi), float(s_hi.imag / (2 * math.pi)), f"bisect(w={width})")
    # Could not isolate the crossing: report the grid midpoint.
    return Hopf(0.5 * (mu_a + mu_b), f_c, "grid-only")


def find_hopf(model: Model, mu_min: float, mu_max: float, step: float = 0.002) -> list[Hopf]:
    """Detect stable->unstable crossings on a fine mu grid and refine each."""
    npts = max(2, int(math.ceil((mu_max - mu_min) / step - 1e-9)) + 1)
    grid = np.linspace(mu_min, mu_max, npts)
    h = grid[1] - grid[0]
    prev = upper(eigenvalues(model, grid[0]))
    found: list[Hopf] = []
    for k in range(1, npts):
        cur = upper(eigenvalues(model, grid[k]))
        if prev.size and cur.size:
            cost = np.abs(prev[:, None] - cur[None, :])
            rows, cols = linear_sum_assignment(cost)
            for i, j in zip(rows, cols):
                if not is_unstable(prev[i]) and is_unstable(cur[j]):
                    f_c = cur[j].imag / (2 * math.pi)
                    found.append(refine_crossing(model, grid[k - 1], grid[k], f_c, h, mu_min))
        prev = cur
    found.sort(key=lambda x: x.mu)
    return found


# --------------------------------------------------------------------------
# Comparison with the squeal JSON
# --------------------------------------------------------------------------
@dataclass
class Check:
    name: str
    ok: bool
    detail: str


def _num(x) -> float:
    return float("nan") if x is None else float(x)


def compare(model: Model, result: dict, tol_mu: float, tol_f: float,
            step: float = 0.002, verbose: bool = True) -> list[Check]:
    """Run checks (i)-(iii) and return them (printing tables if verbose)."""
    out = print if verbose else (lambda *a, **k: None)
    mus = np.asarray([_num(m) for m in result["mu"]])
    checks: list[Check] = []

    # ---- Hopf points --------------------------------------------------
    mine = find_hopf(model, float(mus.min()), float(mus.max()), step)
    theirs = [h for h in result.get("hopf", []) if h.get("kind", "onset") == "onset"]
    out(f"Model '{model.name}': {model.ndof} dofs, {len(model.contacts)} contacts, "
        f"mu in [{mus.min():g}, {mus.max():g}], grid step {step:g}")
    out("\nHopf points")
    out(f"{'#':>3} {'mu (json)':>14} {'mu (numpy)':>14} {'|dmu|':>10} "
        f"{'f_H json [Hz]':>15} {'f_H numpy [Hz]':>15} {'rel df':>10} {'mode':>5} "
        f"{'method':>16}  status")
    ok_count = len(mine) == len(theirs)
    checks.append(Check("hopf count", ok_count,
                        f"json {len(theirs)} vs numpy {len(mine)}"))
    for i in range(max(len(mine), len(theirs))):
        t = theirs[i] if i < len(theirs) else None
        m = mine[i] if i < len(mine) else None
        if t is None or m is None:
            tm = f"{_num(t['mu']):14.8f}" if t else f"{'-':>14}"
            mm = f"{m.mu:14.8f}" if m else f"{'-':>14}"
            tf = f"{_num(t['frequency_hz']):15.4f}" if t else f"{'-':>15}"
            mf = f"{m.frequency_hz:15.4f}" if m else f"{'-':>15}"
            out(f"{i:>3} {tm} {mm} {'-':>10} {tf} {mf} {'-':>10} {'-':>5} "
                f"{(m.method if m else '-'):>16}  FAIL (unpaired)")
            checks.append(Check(f"hopf[{i}]", False, "unpaired"))
            continue
        dmu = abs(_num(t["mu"]) - m.mu)
        rdf = abs(_num(t["frequency_hz"]) - m.frequency_hz) / max(abs(m.frequency_hz), 1e-300)
        ok = bool(dmu <= tol_mu and rdf <= tol_f)
        out(f"{i:>3} {_num(t['mu']):14.8f} {m.mu:14.8f} {dmu:10.2e} "
            f"{_num(t['frequency_hz']):15.4f} {m.frequency_hz:15.4f} {rdf:10.2e} "
            f"{str(t.get('mode', '-')):>5} {m.method:>16}  {'ok' if ok else 'FAIL'}")
        checks.append(Check(f"hopf[{i}]", ok, f"dmu={dmu:.2e}, rel df={rdf:.2e}"))
    out(f"    count: json {len(theirs)}, numpy {len(mine)}  "
        f"{'ok' if ok_count else 'FAIL'}")

    # ---- eigenvalues at 5 grid points ----------------------------------
    out("\nEigenvalues at sample mu (each JSON mode vs nearest numpy eigenvalue)")
    out(f"{'idx':>5} {'mu':>12} {'#json':>6} {'#numpy(Im>0)':>13} "
        f"{'max rel err':>12} {'worst f [Hz]':>13}  status")
    modes = result.get("modes", [])
    idxs = sorted(set(int(round(x)) for x in np.linspace(0, len(mus) - 1, min(5, len(mus)))))
    for k in idxs:
        s_np = eigenvalues(model, float(mus[k]))
        cand = s_np[s_np.imag >= 0.0]
        worst, worst_f, njson = 0.0, float("nan"), 0
        for mode in modes:
            f = _num(mode["frequency_hz"][k])
            re = _num(mode["real_part"][k])
            if not (math.isfinite(f) and math.isfinite(re)):
                continue
            njson += 1
            s_j = complex(re, 2 * math.pi * f)
            err = float(np.min(np.abs(cand - s_j))) / max(abs(s_j), 1e-300)
            if err > worst or not math.isfinite(err):
                worst, worst_f = err, f
        ok = bool(njson > 0 and worst <= EIG_REL_TOL)
        out(f"{k:>5} {mus[k]:12.6f} {njson:>6} {int(np.sum(s_np.imag > 0)):>13} "
            f"{worst:12.2e} {worst_f:13.4f}  {'ok' if ok else 'FAIL'}")
        checks.append(Check(f"eig@mu[{k}]", ok, f"max rel err {worst:.2e}"))
    return checks


# --------------------------------------------------------------------------
# Self-test: Hoffmann 2-dof model against the analytic flutter onset
# --------------------------------------------------------------------------
def hoffmann_model(k1=1.0e6, k2=1.0e6, a1=math.radians(20.0), a2=math.radians(40.0),
                   k3=2.0e6, normal_load=1.0e3) -> tuple[Model, float]:
    """Hoffmann 2-dof pad on rigid ground; returns (model, analytic mu_c)."""
    c1, s1, c2, s2 = math.cos(a1), math.sin(a1), math.cos(a2), math.sin(a2)
    k11 = k1 * c1**2 + k2 * c2**2
    k12 = k1 * s1 * c1 + k2 * s2 * c2
    k22 = k1 * s1**2 + k2 * s2**2 + k3
    k_lin = np.array([[k11, k12], [k12, k22 - k3]])
    contact = Contact(pad_normal=1, pad_tangent=0, kl=k3, knl=0.0, sliding=1.0)
    model = Model("hoffmann", np.eye(2), k_lin, np.zeros((2, 2)),
                  np.array([0.0, normal_load]), [contact], 0.3)
    mu_c = ((k11 - k22) ** 2 + 4 * k12**2) / (4 * k12 * k3)
    return model, mu_c


def write_model(model: Model, directory: str) -> str:
    """Write a model in the interchange format (used by the self-test)."""
    for fname, mat in (("M.mtx", model.mass), ("K.mtx", model.stiffness),
                       ("D.mtx", model.damping)):
        scipy.io.mmwrite(os.path.join(directory, fname), mat, precision=17)
    nz = np.nonzero(model.load)[0]
    lines = ["[model]", f'name = "{model.name}"', f"dofs = {model.ndof}",
             'mass = "M.mtx"', 'stiffness = "K.mtx"', 'damping = "D.mtx"', "",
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


def synthetic_result(model: Model, mus: np.ndarray, step: float) -> dict:
    """A JSON-like result built from this script's own numbers."""
    per_mu = [upper(eigenvalues(model, float(m))) for m in mus]
    nmodes = min(len(s) for s in per_mu)
    modes = [{"frequency_hz": [float(s[j].imag / (2 * math.pi)) for s in per_mu],
              "real_part": [float(s[j].real) for s in per_mu]} for j in range(nmodes)]
    hopf = [{"mu": h.mu, "frequency_hz": h.frequency_hz, "mode": 0}
            for h in find_hopf(model, float(mus.min()), float(mus.max()), step)]
    return {"mu": [float(m) for m in mus], "modes": modes, "hopf": hopf}


def selftest() -> list[Check]:
    """Analytic Hoffmann check plus consistency checks of the machinery."""
    checks: list[Check] = []
    model, mu_c = hoffmann_model()

    # 1. Hopf point versus the analytic flutter onset.
    hopf = find_hopf(model, 0.0, 1.0, 0.002)
    ok = len(hopf) == 1 and abs(hopf[0].mu - mu_c) <= 1e-7
    err = abs(hopf[0].mu - mu_c) if hopf else float("inf")
    checks.append(Check("Hoffmann Hopf mu vs analytic", ok,
                        f"numpy {hopf[0].mu if hopf else float('nan'):.12f}, analytic "
                        f"{mu_c:.12f}, |err|={err:.2e}, {len(hopf)} point(s), "
                        f"method {hopf[0].method if hopf else '-'}"))
    # Analytic frequency at coalescence: omega^2 = (k11 + k22)/2.
    k11, k22 = model.stiffness[0, 0], model.stiffness[1, 1] + model.contacts[0].kl
    f_c = math.sqrt(0.5 * (k11 + k22)) / (2 * math.pi)
    if hopf:
        rdf = abs(hopf[0].frequency_hz - f_c) / f_c
        checks.append(Check("Hoffmann Hopf frequency vs analytic", rdf <= 1e-6,
                            f"numpy {hopf[0].frequency_hz:.6f} Hz, analytic {f_c:.6f} Hz, "
                            f"rel err {rdf:.2e}"))

    # 2. Linearised stiffness is [[k11, k12 - mu k3], [k12, k22]].
    mu = 0.4
    u0 = static_equilibrium(model, mu)
    _, j_nl = nonlinear_force_and_jacobian(model, u0, mu)
    k12, k3 = model.stiffness[0, 1], model.contacts[0].kl
    expect = np.array([[k11, k12 - mu * k3], [k12, k22]])
    dev = np.max(np.abs(model.stiffness + j_nl - expect)) / np.max(np.abs(expect))
    checks.append(Check("Hoffmann K + J_nl pattern", dev < 1e-14 and u0[1] > 0,
                        f"max rel dev {dev:.1e}, penetration {u0[1]:.3e} m"))

    # 3. Jacobian vs finite differences on a 4-dof model with disc dofs + cubic.
    rng = np.random.default_rng(1)
    a = rng.normal(size=(4, 4))
    k4 = a @ a.T * 1e5 + 4e5 * np.eye(4)
    m4 = Model("fd", np.eye(4), k4, np.zeros((4, 4)), np.array([0, 500.0, 0, -500.0]),
               [Contact(1, 0, 1.8e5, 5e9, -1.0, disc_normal=3, disc_tangent=2, gap=1e-5)])
    u = static_equilibrium(m4, 0.35)
    f0, jac = nonlinear_force_and_jacobian(m4, u, 0.35)
    fd = np.zeros((4, 4))
    for i in range(4):
        h = 1e-7 * max(1e-3, abs(u[i]))
        e = np.zeros(4)
        e[i] = h
        fd[:, i] = (nonlinear_force_and_jacobian(m4, u + e, 0.35)[0]
                    - nonlinear_force_and_jacobian(m4, u - e, 0.35)[0]) / (2 * h)
    dev = np.max(np.abs(fd - jac)) / np.max(np.abs(jac))
    res = np.linalg.norm(static_residual(m4, u, 0.35)) / np.linalg.norm(m4.load)
    delta = u[1] - u[3] - 1e-5
    checks.append(Check("cubic contact: Jacobian vs finite diff., residual",
                        dev < 1e-6 and res < STATIC_REL_TOL and delta > 0,
                        f"rel dev {dev:.1e}, static residual {res:.1e}, delta {delta:.2e}"))

    # 4. File round trip + comparator on a lightly damped Hoffmann model:
    #    must pass against its own results and fail when a Hopf mu is shifted.
    damped, _ = hoffmann_model()
    damped.damping = 1e-5 * damped.stiffness + 2.0 * damped.mass
    with tempfile.TemporaryDirectory() as tmp:
        loaded = load_model(write_model(damped, tmp))
    same = all(np.allclose(getattr(loaded, n), getattr(damped, n), rtol=1e-15, atol=0)
               for n in ("mass", "stiffness", "damping", "load"))
    checks.append(Check("TOML/mtx round trip", same, "matrices and load re-read"))
    mus = np.linspace(0.0, 1.0, 51)
    res_json = synthetic_result(loaded, mus, 0.002)
    sub = compare(loaded, res_json, 1e-4, 1e-4, verbose=False)
    checks.append(Check("comparator accepts own result", all(c.ok for c in sub)
                        and len(res_json["hopf"]) >= 1,
                        f"{sum(c.ok for c in sub)}/{len(sub)} sub-checks, "
                        f"damped Hopf mu={[round(h['mu'], 6) for h in res_json['hopf']]}"))
    bad = json.loads(json.dumps(res_json))
    bad["hopf"][0]["mu"] += 1e-3
    bad["modes"][0]["frequency_hz"][0] *= 1.0 + 1e-4
    sub = compare(loaded, bad, 1e-4, 1e-4, verbose=False)
    failed = {c.name for c in sub if not c.ok}
    checks.append(Check("comparator rejects perturbed result",
                        "hopf[0]" in failed and "eig@mu[0]" in failed,
                        f"failed sub-checks: {sorted(failed)}"))
    return checks


# --------------------------------------------------------------------------
# CLI
# --------------------------------------------------------------------------
def report(checks: list[Check]) -> int:
    """Print the summary table; return the process exit code."""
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
    ap.add_argument("model", nargs="?", help="model TOML file")
    ap.add_argument("result", nargs="?", help="JSON written by `squeal stability --json`")
    ap.add_argument("--tol-mu", type=float, default=1e-4, help="absolute Hopf mu tolerance")
    ap.add_argument("--tol-f", type=float, default=1e-4, help="relative Hopf frequency tolerance")
    ap.add_argument("--step", type=float, default=0.002, help="mu grid step for detection")
    ap.add_argument("--selftest", action="store_true", help="run the built-in self-test")
    args = ap.parse_args(argv)

    if args.selftest:
        print("Self-test: Hoffmann 2-dof model, analytic flutter onset")
        return report(selftest())
    if not args.model or not args.result:
        ap.error("MODEL.toml and RESULT.json are required (or use --selftest)")
    model = load_model(args.model)
    with open(args.result) as fh:
        result = json.load(fh)
    return report(compare(model, result, args.tol_mu, args.tol_f, args.step))


if __name__ == "__main__":
    sys.exit(main())

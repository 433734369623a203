#!/usr/bin/env python3
"""Kirchhoff reference: annular plate clamped at the inner edge, free at the outer edge.

Classical thin-plate (Kirchhoff) theory, numpy + scipy only; shares no code with
the Rust implementation.  For an annular plate of inner radius b and outer radius
a, clamped at r = b and free at r = a, the script computes the frequency
parameters

    lambda2 = omega a^2 sqrt(rho h / D),   D = E h^3 / (12 (1 - nu^2)),

of the modes w(r, theta) = W(r) cos(n theta) with n nodal diameters and s nodal
circles (s counts the interior nodal circles, b < r < a; s = 0 is the lowest
mode of each n).

Method 1 -- exact characteristic determinant
--------------------------------------------
With k^4 = rho h omega^2 / D the plate equation (nabla^4 - k^4) w = 0 gives

    W(r) = A Jn(kr) + B Yn(kr) + C In(kr) + D Kn(kr),

and lambda2 = (k a)^2.  In x = r / a and L = k a the four conditions are

    clamped, x = b/a:   W = 0,   W' = 0,
    free,    x = 1:     M_r ~ W'' + nu (W'/x - n^2 W/x^2) = 0,
                        V_r ~ (nabla^2 W)' + (1 - nu) n^2/x^2 (W/x - W') = 0,

with nabla^2 W = W'' + W'/x - n^2 W/x^2, so
(nabla^2 W)' = W''' + W''/x - (1 + n^2) W'/x^2 + 2 n^2 W/x^3.  (V_r is the
Kirchhoff effective shear Q_r + (1/r) dM_rt/dtheta; with the cos(n theta)
dependence, d^2/dtheta^2 -> -n^2.)  The 4x4 determinant in (A, B, C, D) is
evaluated with the Bessel derivatives jvp/yvp/ivp/kvp (up to third order) and
each column normalised by its Euclidean norm (a smooth positive factor, which
moves no root and adds no pole; the Bessel functions are entire for x > 0, so
the determinant has no poles).  Roots are bracketed on a fine grid of L and
refined with brentq; every accepted root is checked: the smallest singular value
of the normalised matrix must be tiny there.  The mode shape (null vector) gives
the nodal-circle count s by counting sign changes of W on (b, a).

Method 2 -- Rayleigh-Ritz (independent check, run on every output)
-----------------------------------------------------------------
The energy functional of the plate, per unit of the theta integral,

    U = D/2 int_b^a [ (W'' + W'/r - n^2 W/r^2)^2
                      - 2 (1 - nu) ( W'' (W'/r - n^2 W/r^2) - n^2 (W'/r - W/r^2)^2 ) ] r dr,
    T = rho h omega^2 / 2 int_b^a W^2 r dr,

is discretised with W = (s - s_b)^2 P_j(s), s = ln(r/a), s_b = ln(b/a), P_j the
Legendre polynomials on [s_b, 0] (the logarithmic coordinate resolves the ln r
behaviour beside a small hole).  These satisfy the clamped conditions only: the
free-edge conditions are natural conditions of the functional, so this check
does not rest on the M_r and V_r expressions above.  The integrals use
Gauss-Legendre quadrature.  The strain energy density is a sum of squares,
(1 - nu)(W''^2 + k_tt^2 + 2 k_rt^2) + nu (W'' + k_tt)^2, so K = G^T G and
M = H^T H; the eigenvalues of K c = L^4 M c come from a QR factorisation of G
and an SVD of H R^-1, which avoids squaring the condition number of K.  The
basis grows until the lowest eigenvalues change by less than 1e-12 relative.
Every value the script prints has passed |determinant - Ritz| < 1e-10 relative
(observed: ~1e-14).

Published values and limits (--check)
-------------------------------------
* Blevins, "Formulas for Natural Frequency and Mode Shape" (1979), b/a = 0.5,
  nu = 0.3, n = 0..3 (3 significant figures, as quoted in FeenoX's test
  tests/annulus-modal.fee): 13.0, 13.3, 14.7, 18.5 -- matched within 0.35 %.
* Harris, "Shock and Vibration Handbook": disk clamped at its centre (the
  b/a -> 0 limit of n = 0), by ratio to the clamped-edge disk -- within 0.15 %.
* b/a -> 0: n = 0 tends to the centre-clamped disk and n >= 2 to the free disk,
  each solved here with its own (3x3 or 2x2) determinant.

Usage::

    python3 tests/python/kirchhoff_annular.py --b-over-a 0.3 --nu 0.3 --n-max 5 [--s-max 1]
    python3 tests/python/kirchhoff_annular.py --table [--nu 0.3]
    python3 tests/python/kirchhoff_annular.py --check

The first form prints JSON
``{"b_over_a": ..., "nu": ..., "modes": [{"n": 0, "s": 0, "lambda2": ...}, ...]}``
(each mode also carries ``lambda2_ritz``, the Rayleigh-Ritz value).  ``--table``
prints lambda2 for b/a = 0.1 ... 0.5, n = 0 ... n-max, s = 0 and s = 1.  ``--check`` compares
the determinant with the Rayleigh-Ritz solution and with published values,
ends with the line ``N passed, M failed`` and exits 0 only if all passed.
"""

from __future__ import annotations

import argparse
import functools
import json
import sys

import numpy as np
from numpy.polynomial import legendre as npleg
from scipy import linalg, optimize, special

# ---------------------------------------------------------------------------
# Method 1: characteristic determinant
# ---------------------------------------------------------------------------


def _basis_derivs(n: int, lam, x: float) -> np.ndarray:
    """d^m/dx^m of [Jn(lam x), Yn(lam x), In(lam x), Kn(lam x)], m = 0..3.

    `lam` may be an array; the result has shape (4 orders, 4 functions) + lam.shape.
    """
    lam = np.asarray(lam, dtype=float)
    z = lam * x
    out = np.empty((4, 4) + lam.shape)
    for m in range(4):
        f = lam**m
        out[m, 0] = f * special.jvp(n, z, m)
        out[m, 1] = f * special.yvp(n, z, m)
        out[m, 2] = f * special.ivp(n, z, m)
        out[m, 3] = f * special.kvp(n, z, m)
    return out


def free_edge_rows(n: int, lam, nu: float):
    """Rows M_r and V_r (up to the factor -D) at the free edge x = 1, one column per
    basis function Jn, Yn, In, Kn of `_basis_derivs`."""
    w, w1, w2, w3 = _basis_derivs(n, lam, 1.0)
    x = 1.0
    n2 = n * n
    moment = w2 + nu * (w1 / x - n2 * w / x**2)
    lap_prime = w3 + w2 / x - (1.0 + n2) * w1 / x**2 + 2.0 * n2 * w / x**3
    shear = lap_prime + (1.0 - nu) * n2 / x**2 * (w / x - w1)
    return moment, shear


def char_matrix(n: int, lam, beta: float, nu: float) -> np.ndarray:
    """The 4x4 boundary-condition matrix (rows: W(b), W'(b), M_r(a), V_r(a)).

    For an array `lam` the result is a stack of matrices, shape lam.shape + (4, 4).
    """
    d_in = _basis_derivs(n, lam, beta)
    moment, shear = free_edge_rows(n, lam, nu)
    mat = np.array([d_in[0], d_in[1], moment, shear])  # (row, column) + lam.shape
    return np.moveaxis(mat, (0, 1), (-2, -1))


def _normalised(mat: np.ndarray) -> np.ndarray:
    """Each column divided by its Euclidean norm (works on stacks of matrices)."""
    return mat / np.linalg.norm(mat, axis=-2, keepdims=True)


def char_det(n: int, lam, beta: float, nu: float):
    """Determinant of the column-normalised characteristic matrix (scalar or array `lam`)."""
    d = np.linalg.det(_normalised(char_matrix(n, lam, beta, nu)))
    return float(d) if np.ndim(d) == 0 else d


def mode_shape(n: int, lam: float, beta: float, nu: float):
    """Coefficients (A, B, C, D) of the null vector and a callable W(x)."""
    mat = char_matrix(n, lam, beta, nu)
    scale = np.linalg.norm(mat, axis=-2)
    _, sv, vt = np.linalg.svd(mat / scale)
    coef = vt[-1] / scale

    def w(x):
        z = lam * np.asarray(x, dtype=float)
        return (
            coef[0] * special.jv(n, z)
            + coef[1] * special.yv(n, z)
            + coef[2] * special.iv(n, z)
            + coef[3] * special.kv(n, z)
        )

    return coef, w, sv[-1] / sv[0]


def nodal_circles(w, beta: float, samples: int = 4001) -> int:
    x = np.linspace(beta, 1.0, samples)[1:]  # W(b) = 0 exactly: skip the clamped edge
    v = w(x)
    v = v[np.abs(v) > 1e-9 * np.max(np.abs(v))]
    return int(np.sum(np.sign(v[1:]) != np.sign(v[:-1])))


def determinant_roots(n: int, beta: float, nu: float, count: int, lam_max: float = 200.0, step: float = 0.005):
    """The lowest `count` roots L = k a of the determinant for n nodal diameters.

    The determinant is sampled on a grid of spacing `step` in L (scanned in
    chunks, so only as far as needed), and each sign change refined by brentq.
    """
    roots = []
    chunk = 400
    start = 0.05
    while len(roots) < count and start < lam_max:
        lam_grid = start + step * np.arange(chunk + 1)
        vals = char_det(n, lam_grid, beta, nu)
        for i in range(chunk):
            if len(roots) == count:
                break
            if vals[i] == 0.0:
                root = lam_grid[i]
            elif vals[i + 1] != 0.0 and np.sign(vals[i]) != np.sign(vals[i + 1]):
                root = optimize.brentq(
                    lambda L: char_det(n, L, beta, nu),
                    lam_grid[i],
                    lam_grid[i + 1],
                    xtol=1e-15,
                    rtol=4 * np.finfo(float).eps,
                    maxiter=200,
                )
            else:
                continue
            # Guard against a sign change that is not a root (a jump): the
            # normalised matrix must be numerically singular at the root.
            sv = np.linalg.svd(_normalised(char_matrix(n, root, beta, nu)), compute_uv=False)
            if sv[-1] / sv[0] > 1e-8:
                raise RuntimeError(f"sign change of det without a root near L = {root} (n = {n})")
            roots.append(float(root))
        start = lam_grid[-1]
    if len(roots) < count:
        raise RuntimeError(f"found only {len(roots)} roots below L = {lam_max} for n = {n}")
    return roots


def exact_modes(beta: float, nu: float, n_max: int, s_max: int):
    modes = []
    for n in range(n_max + 1):
        for s, lam in enumerate(determinant_roots(n, beta, nu, s_max + 1)):
            _, w, _ = mode_shape(n, lam, beta, nu)
            circles = nodal_circles(w, beta)
            if circles != s:
                raise RuntimeError(f"n = {n}: root {s} (lambda2 = {lam**2}) has {circles} nodal circles")
            modes.append({"n": n, "s": s, "lambda2": lam * lam})
    return modes


# ---------------------------------------------------------------------------
# Method 2: Rayleigh-Ritz on the energy functional
# ---------------------------------------------------------------------------


@functools.lru_cache(maxsize=4)
def _legendre_tables(n_quad: int, n_max: int = 64):
    """Gauss-Legendre nodes and weights, and P_j, P_j', P_j'' (j < n_max) at the nodes."""
    t, wq = npleg.leggauss(n_quad)
    eye = np.eye(n_max)
    leg = npleg.legvander(t, n_max - 1)
    leg1 = leg[:, : n_max - 1] @ npleg.legder(eye, 1, axis=0)
    leg2 = leg[:, : n_max - 2] @ npleg.legder(eye, 2, axis=0)
    return t, wq, leg, leg1, leg2


@functools.lru_cache(maxsize=8)
def _ritz_factors(n: int, beta: float, nu: float, n_basis: int = 62, n_quad: int = 240):
    """R (of G = Q R) and H for `n_basis` trial functions; see `ritz_lambda2`.

    Householder QR treats the columns in order, so R[:m, :m] and H[:, :m] are the
    factors for the first m trial functions: one factorisation serves every basis size.
    """
    t, wq, leg, leg1, leg2 = _legendre_tables(n_quad)
    if n_basis > leg2.shape[1]:
        raise ValueError(f"at most {leg2.shape[1]} trial functions")
    s_b = np.log(beta)
    half = -0.5 * s_b  # ds / dt
    s = s_b + half * (t + 1.0)
    x = np.exp(s)
    wq = wq * half  # quadrature weights in s
    q, q1, q2 = (s - s_b) ** 2, 2.0 * (s - s_b), 2.0
    p = leg[:, :n_basis].T
    p1 = leg1[:, :n_basis].T / half  # d/ds
    p2 = leg2[:, :n_basis].T / half**2
    w_s = q1 * p + q * p1
    w_ss = q2 * p + 2.0 * q1 * p1 + q * p2
    phi = q * p
    phi1 = w_s / x  # dW/dx
    phi2 = (w_ss - w_s) / x**2  # d2W/dx2
    n2 = n * n
    kappa_tt = phi1 / x - n2 * phi / x**2  # W'/x - n^2 W/x^2
    kappa_rt = n * (phi1 / x - phi / x**2)  # n (W'/x - W/x^2)
    wr = np.sqrt(wq * x * x)  # sqrt of the weights of x dx = x^2 ds
    # The energy density W''^2 + k_tt^2 + 2 nu W'' k_tt + 2 (1 - nu) k_rt^2 equals
    # (1 - nu) (W''^2 + k_tt^2 + 2 k_rt^2) + nu (W'' + k_tt)^2, a sum of squares for
    # 0 <= nu < 1, so K = G^T G and M = H^T H.
    g = np.concatenate(
        [
            np.sqrt(1.0 - nu) * phi2 * wr,
            np.sqrt(1.0 - nu) * kappa_tt * wr,
            np.sqrt(2.0 * (1.0 - nu)) * kappa_rt * wr,
            np.sqrt(nu) * (phi2 + kappa_tt) * wr,
        ],
        axis=1,
    ).T
    h = (phi * wr).T
    return np.linalg.qr(g, mode="r"), h


def ritz_lambda2(n: int, beta: float, nu: float, n_basis: int) -> np.ndarray:
    """lambda2 = L^2 of the Rayleigh-Ritz eigenvalues (ascending) with n_basis functions.

    Trial functions W_j = (s - s_b)^2 P_j(t), with s = ln x, s_b = ln(b/a) and t the
    affine map of [s_b, 0] onto [-1, 1]; the logarithmic coordinate resolves the
    ln r behaviour next to a small hole that polynomials in x cannot.  With K = G^T G
    and G = Q R, the eigenvalues of K c = L^4 M c are L^4 = 1 / sigma^2, sigma the
    singular values of H R^-1; K itself (whose condition number is that of G
    squared) is never formed.
    """
    r, h = _ritz_factors(n, float(beta), float(nu))
    r, h = r[:n_basis, :n_basis], h[:, :n_basis]
    hr = linalg.solve_triangular(r, h.T, trans="T", lower=False).T  # H R^-1
    sigma = np.linalg.svd(hr, compute_uv=False)
    return np.sort(1.0 / sigma)  # L^2 = sqrt(L^4)


def ritz_converged(n: int, beta: float, nu: float, count: int, tol: float = 1e-12):
    """Lowest `count` Rayleigh-Ritz lambda2, with the basis grown until they change by < tol."""
    prev = None
    for n_basis in range(10, 63, 4):
        cur = ritz_lambda2(n, beta, nu, n_basis)[:count]
        if prev is not None and np.max(np.abs(cur - prev) / cur) < tol:
            return cur, n_basis
        prev = cur
    raise RuntimeError(f"Rayleigh-Ritz did not converge for n = {n}, b/a = {beta}")


def reference_modes(beta: float, nu: float, n_max: int, s_max: int, tol: float = 1e-10):
    """Determinant modes, each with its Rayleigh-Ritz value; raises if they disagree."""
    modes = exact_modes(beta, nu, n_max, s_max)
    for n in range(n_max + 1):
        ritz, _ = ritz_converged(n, beta, nu, s_max + 1)
        for m in modes:
            if m["n"] == n:
                m["lambda2_ritz"] = float(ritz[m["s"]])
                if abs(m["lambda2_ritz"] - m["lambda2"]) > tol * m["lambda2"]:
                    raise RuntimeError(f"determinant and Rayleigh-Ritz disagree: {m}")
    return modes


# ---------------------------------------------------------------------------
# Limits b/a -> 0, solved on their own (used by --check)
# ---------------------------------------------------------------------------


def _roots_of(f, lam_lo: float, lam_hi: float, step: float = 0.002):
    """Roots of f (which accepts an array of L) on [lam_lo, lam_hi]: grid + brentq."""
    grid = np.arange(lam_lo, lam_hi, step)
    vals = f(grid)
    out = []
    for i in range(len(grid) - 1):
        if np.sign(vals[i]) != np.sign(vals[i + 1]):
            root = optimize.brentq(
                lambda L: float(f(L)), grid[i], grid[i + 1], xtol=1e-15, rtol=4 * np.finfo(float).eps
            )
            out.append(root)
    return out


def _stacked_det(rows) -> np.ndarray:
    """Determinant of the column-normalised matrix given as a nested list of rows."""
    mat = np.moveaxis(np.array(rows, dtype=float), (0, 1), (-2, -1))
    return np.linalg.det(_normalised(mat))


def free_disk_lambda2(n: int, nu: float, lam_hi: float = 12.0):
    """Solid disk, free edge: W = A Jn + C In, 2x2 determinant of the same free-edge rows."""

    def f(L):
        m, v = free_edge_rows(n, L, nu)
        return _stacked_det([[m[0], m[2]], [v[0], v[2]]])

    return [L * L for L in _roots_of(f, 0.3, lam_hi)]


def centre_supported_disk_lambda2(nu: float, lam_hi: float = 12.0):
    """Solid disk with a point support at the centre, free edge, n = 0.

    W = A J0 + C I0 + F G with G = Y0 + (2/pi) K0, the combination whose logarithms
    cancel at r = 0 (the point-load solution): G(0) = 0 and G'(0) = 0, so the support
    condition is W(0) = A + C + F G(0) = 0.  For n = 0 a point support and a point
    clamp are the same (the slope vanishes at the centre by symmetry), so this is the
    disk clamped at its centre and the b/a -> 0 limit of the n = 0 annulus modes.
    """
    g0 = float(special.y0(1e-12) + 2.0 / np.pi * special.k0(1e-12))  # = 0 up to O(z^2 ln z)

    def f(L):
        m, v = free_edge_rows(0, L, nu)
        one = np.ones_like(m[0])
        return _stacked_det(
            [
                [one, one, g0 * one],
                [m[0], m[2], m[1] + 2.0 / np.pi * m[3]],
                [v[0], v[2], v[1] + 2.0 / np.pi * v[3]],
            ]
        )

    return [L * L for L in _roots_of(f, 0.3, lam_hi)]


# ---------------------------------------------------------------------------
# Published values
# ---------------------------------------------------------------------------

# Blevins, "Formulas for Natural Frequency and Mode Shape" (1979), annular plate
# clamped at the inner edge and free at the outer edge, b/a = 0.5, nu = 0.3, as
# quoted (3 significant figures) in the FeenoX test tests/annulus-modal.fee
# (github.com/seamplex/feenox).  n -> lambda2 for s = 0.
BLEVINS_B05_NU03 = {0: 13.0, 1: 13.3, 2: 14.7, 3: 18.5}

# Harris, "Shock and Vibration Handbook", thin circular plates, as tabulated at
# engineersedge.com ("Thin Flat Plates of Uniform Thickness Natural Frequency"):
# B in omega = B sqrt(E t^2 / (rho d^4 (1 - nu^2))), d the diameter.  Only ratios are
# used: the clamped-edge disk, whose exact lambda2 = 10.2158 does not depend on nu,
# calibrates B -> lambda2.  "Clamped at center" is the b/a -> 0 limit for n = 0.
HARRIS_CLAMPED_EDGE_B = 11.84
HARRIS_CLAMPED_CENTRE_B = [4.35, 24.26, 70.39, 138.85]


def clamped_disk_lambda2() -> float:
    """Lowest lambda2 of the solid clamped disk: J0(L) I1(L) + I0(L) J1(L) = 0."""
    f = lambda L: special.j0(L) * special.i1(L) + special.i0(L) * special.j1(L)  # noqa: E731
    return optimize.brentq(f, 3.0, 3.3, xtol=1e-15) ** 2


# ---------------------------------------------------------------------------
# Self-checks
# ---------------------------------------------------------------------------


class _Checks:
    def __init__(self):
        self.passed = 0
        self.failed = 0

    def check(self, ok: bool, what: str):
        if ok:
            self.passed += 1
        else:
            self.failed += 1
        print(("ok    " if ok else "FAIL  ") + what)


def run_checks() -> int:
    c = _Checks()

    # 1. The shear row against the nabla^2 shortcut: nabla^2 of Zn(L x) cos(n t) is
    #    -L^2 Zn for Z = J, Y and +L^2 Zn for Z = I, K.
    for n in (0, 1, 3):
        for L in (1.7, 4.2):
            _, shear = free_edge_rows(n, L, 0.3)
            w, w1, _, _ = _basis_derivs(n, L, 1.0)
            lap_prime = L**2 * w1 * np.array([-1.0, -1.0, 1.0, 1.0])
            alt = lap_prime + (1.0 - 0.3) * n * n * (w - w1)
            err = np.max(np.abs(alt - shear) / np.maximum(1.0, np.abs(shear)))
            c.check(err < 1e-10, f"V_r row equals the nabla^2 form, n={n}, L={L}: {err:.1e}")

    # 2. Determinant against Rayleigh-Ritz (independent derivation, natural free BCs).
    worst = 0.0
    for nu in (0.3, 0.25):
        for beta in (0.1, 0.2, 0.3, 0.4, 0.5, 0.7):
            modes = exact_modes(beta, nu, 5, 1)
            for n in range(6):
                ritz, nb = ritz_converged(n, beta, nu, 2)
                for m in (m for m in modes if m["n"] == n):
                    rel = abs(ritz[m["s"]] - m["lambda2"]) / m["lambda2"]
                    worst = max(worst, rel)
                    c.check(
                        rel < 1e-10,
                        f"det vs Ritz b/a={beta} nu={nu} n={n} s={m['s']}: {m['lambda2']:.8f} vs "
                        f"{ritz[m['s']]:.8f} ({nb} functions), rel {rel:.1e}",
                    )
    print(f"      worst det/Ritz relative difference: {worst:.2e}")

    # 3. Published: Blevins (1979), b/a = 0.5, nu = 0.3, 3 significant figures.
    modes = {m["n"]: m["lambda2"] for m in exact_modes(0.5, 0.3, 3, 0)}
    for n, pub in BLEVINS_B05_NU03.items():
        rel = (modes[n] - pub) / pub
        c.check(abs(rel) < 0.005, f"Blevins b/a=0.5 nu=0.3 n={n}: {modes[n]:.4f} vs {pub} ({100 * rel:+.2f} %)")

    # 4. Published: Harris, disk clamped at its centre (b/a -> 0, n = 0), by ratio to
    #    the clamped-edge disk.
    lam_c = clamped_disk_lambda2()
    c.check(abs(lam_c - 10.2158) < 1e-4, f"clamped disk lambda2 = {lam_c:.5f} (10.2158)")
    centre = centre_supported_disk_lambda2(0.3)
    for s, b_pub in enumerate(HARRIS_CLAMPED_CENTRE_B):
        pub = b_pub / HARRIS_CLAMPED_EDGE_B * lam_c
        rel = (centre[s] - pub) / pub
        c.check(
            abs(rel) < 0.005,
            f"Harris disk clamped at centre nu=0.3 s={s}: {centre[s]:.4f} vs {pub:.4f} ({100 * rel:+.2f} %)",
        )

    # 5. Limits b/a -> 0 of this code: n = 0 -> disk clamped at the centre, n >= 2 ->
    #    free disk (a vanishing hole does not constrain modes that vanish like r^n).
    # The hole's influence fades slowly (like 1 / ln(a/b) at first), so the bound is
    # loose for b/a = 0.01 and tighter at b/a = 0.001.
    for beta, bound in ((1e-2, 5e-3), (1e-3, 2e-4)):
        lam0 = determinant_roots(0, beta, 0.3, 1)[0] ** 2
        rel = (lam0 - centre[0]) / centre[0]
        c.check(
            0.0 < rel < bound,
            f"b/a={beta} n=0: {lam0:.5f} -> centre-clamped disk {centre[0]:.5f} ({rel:+.1e})",
        )
    for n in (2, 3, 4, 5):
        free = free_disk_lambda2(n, 0.3, lam_hi=7.0)[0]
        lam = determinant_roots(n, 1e-3, 0.3, 1)[0] ** 2
        rel = (lam - free) / free
        c.check(abs(rel) < 1e-4, f"b/a=1e-3 n={n}: {lam:.5f} -> free disk {free:.5f} ({rel:+.1e})")

    print(f"{c.passed} passed, {c.failed} failed")
    return 0 if c.failed == 0 else 1


def print_table(nu: float, n_max: int) -> None:
    ratios = [0.1, 0.2, 0.3, 0.4, 0.5]
    results = {beta: reference_modes(beta, nu, n_max, 1) for beta in ratios}
    for s in (0, 1):
        print(f"lambda2 = omega a^2 sqrt(rho h / D); clamped at r = b, free at r = a; nu = {nu}; s = {s}")
        print("b/a  " + "".join(f"{'n=' + str(n):>13}" for n in range(n_max + 1)))
        for beta in ratios:
            row = sorted((m for m in results[beta] if m["s"] == s), key=lambda m: m["n"])
            print(f"{beta:<4} " + "".join(f"{m['lambda2']:13.6f}" for m in row))
        print()
    worst = max(
        abs(m["lambda2_ritz"] - m["lambda2"]) / m["lambda2"] for modes in results.values() for m in modes
    )
    print(f"largest relative difference to the Rayleigh-Ritz solution: {worst:.1e}")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--b-over-a", type=float, default=0.3, help="inner / outer radius, in [0.001, 0.95]")
    ap.add_argument("--nu", type=float, default=0.3, help="Poisson's ratio")
    ap.add_argument("--n-max", type=int, default=5, help="largest number of nodal diameters")
    ap.add_argument("--s-max", type=int, default=1, help="largest number of nodal circles")
    ap.add_argument("--table", action="store_true", help="table for b/a = 0.1 ... 0.5")
    ap.add_argument("--check", action="store_true", help="self-checks; last line 'N passed, M failed'")
    args = ap.parse_args(argv)

    if not 0.0 <= args.nu < 0.5:
        ap.error("--nu must lie in [0, 0.5)")
    if args.n_max < 0 or args.s_max < 0:
        ap.error("--n-max and --s-max must be >= 0")
    if args.check:
        return run_checks()
    if args.table:
        print_table(args.nu, args.n_max)
        return 0
    beta = args.b_over_a
    # Below ~1e-3 the Kn(k b) column overwhelms the determinant in double precision.
    if not 1e-3 <= beta <= 0.95:
        ap.error("--b-over-a must lie in [0.001, 0.95]")
    modes = reference_modes(beta, args.nu, args.n_max, args.s_max)
    print(json.dumps({"b_over_a": beta, "nu": args.nu, "modes": modes}, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""The results: each the library's result file (``raw``, the JSON the
command line writes) with numpy arrays over it."""

from __future__ import annotations

import json
import math
from typing import Any, Dict, List, Optional, Sequence

import numpy as np

from . import _squeal


def _nan(x: Any) -> float:
    """A JSON number, null read as NaN."""
    return math.nan if x is None else float(x)


def _array(rows: Any) -> np.ndarray:
    """A JSON list (of lists) of numbers as a float array, null as NaN."""
    return np.array(rows if rows is not None else [], dtype=float)


class _Result:
    """A result file: ``raw`` (dict), ``to_json()``, ``write(path)``."""

    def __init__(self, text: str):
        self._text = text
        self.raw: Dict[str, Any] = json.loads(text)

    def to_json(self) -> str:
        """The result file's JSON text, exactly as the library wrote it."""
        return self._text

    def write(self, path: str) -> None:
        """Writes the result file (pretty JSON, as the command line does)."""
        with open(path, "w") as f:
            json.dump(self.raw, f, indent=2)
            f.write("\n")


class Statics(_Result):
    """The sliding equilibrium at one μ."""

    def __init__(self, raw: Dict[str, Any]):
        self._text = json.dumps(raw)
        self.raw = raw
        self.mu: float = raw["mu"]
        self.u: np.ndarray = _array(raw["u"])
        self.residual: float = raw["residual"]
        self.iterations: int = raw["iterations"]
        self.contacts: List[Dict[str, Any]] = raw["contacts"]


class Stability(_Result):
    """The CEA over a μ grid (``stability.json``).

    ``frequencies_hz``, ``real_parts``, ``damping_ratios`` and
    ``propensity`` are (modes × μ) arrays of the tracked modes (NaN where a
    mode does not exist); ``hopf_mu``, ``hopf_frequency_hz`` and
    ``hopf_onset`` describe the Hopf points.
    """

    def __init__(self, text: str):
        super().__init__(text)
        r = self.raw
        self.mu: np.ndarray = _array(r["mu"])
        self.frequencies_hz = _array([b["frequency_hz"] for b in r["modes"]])
        self.real_parts = _array([b["real_part"] for b in r["modes"]])
        self.damping_ratios = _array([b["damping_ratio"] for b in r["modes"]])
        self.propensity = _array([b["propensity"] for b in r["modes"]])
        self.hopf: List[Dict[str, Any]] = r["hopf"]
        self.hopf_mu = _array([h["mu"] for h in r["hopf"]])
        self.hopf_frequency_hz = _array([h["frequency_hz"] for h in r["hopf"]])
        self.hopf_onset = np.array([h["kind"] == "onset" for h in r["hopf"]], dtype=bool)
        self.unstable_modes: List[int] = self.raw["unstable_modes"]

    def __repr__(self) -> str:
        onsets = ", ".join(f"{m:.4f} @ {f:.1f} Hz" for m, f, o in zip(self.hopf_mu, self.hopf_frequency_hz, self.hopf_onset) if o)
        return f"<squeal.Stability: {len(self.mu)} μ, {len(self.frequencies_hz)} modes, onsets {onsets or 'none'}>"


class SteadyState(_Result):
    """A GCHBM steady state (``solve.json``).

    u(t) = Σ_r cos[r]·cos((k_r·ω) t) + sin[r]·sin((k_r·ω) t): ``harmonics``
    holds k_r (rows × p), ``cos`` and ``sin`` (rows × dofs), ``coefficients``
    the complex c_r = cos[r] − i·sin[r] (u = Re Σ c_r e^{i k_r·ω t}).
    """

    def __init__(self, text: str):
        super().__init__(text)
        r = self.raw
        self.mu: float = r["mu"]
        self.converged: bool = r["converged"]
        self.p: int = r["p"]
        self.nh: int = r["nh"]
        self.frequencies_hz = _array(r["frequencies_hz"])
        self.omega = 2.0 * math.pi * self.frequencies_hz
        c = r["coefficients"]
        self.harmonics = np.array(c["k"], dtype=int).reshape(len(c["k"]), -1)
        self.cos = _array(c["cos"])
        self.sin = _array(c["sin"])
        self.coefficients = self.cos - 1j * self.sin

    @property
    def dofs(self) -> int:
        return self.cos.shape[1] if self.cos.ndim == 2 else 0

    @property
    def floquet(self) -> Optional[Dict[str, Any]]:
        """The Floquet analysis (Hill's method) as the file holds it, if any."""
        return self.raw.get("stability")

    @property
    def floquet_exponents(self) -> np.ndarray:
        """The Floquet exponents s (complex, 1/s); empty without an analysis."""
        f = self.floquet
        if not f:
            return np.zeros(0, dtype=complex)
        e = np.array(f["exponents"], dtype=float).reshape(-1, 2)
        return e[:, 0] + 1j * e[:, 1]

    @property
    def floquet_multipliers(self) -> np.ndarray:
        """The Floquet multipliers exp(s·T) over the period T."""
        f = self.floquet
        if not f:
            return np.zeros(0, dtype=complex)
        return np.exp(self.floquet_exponents * f["period"])

    @property
    def stable(self) -> Optional[bool]:
        """The Floquet verdict of a cycle (None when there is none)."""
        f = self.floquet
        return None if not f else bool(f["stable"])

    def time_series(self, t: Sequence[float], dofs: Optional[Sequence[int]] = None) -> np.ndarray:
        """u(t) at the times ``t`` [s]: (len(t) × dofs) for ``dofs`` (default all)."""
        t = np.asarray(t, dtype=float)
        phase = np.outer(t, self.harmonics @ self.omega)  # (times × rows)
        cos, sin = (self.cos, self.sin) if dofs is None else (self.cos[:, dofs], self.sin[:, dofs])
        return np.cos(phase) @ cos + np.sin(phase) @ sin

    def __repr__(self) -> str:
        f = ", ".join(f"{x:.2f}" for x in self.frequencies_hz)
        return f"<squeal.SteadyState μ = {self.mu}: p = {self.p}, f = [{f}] Hz, converged = {self.converged}>"


class Sweep(_Result):
    """Steady states along μ (``sweep.json``): per point ``mu``, ``p``,
    ``solved``, ``energy_j`` and ``frequencies_hz`` (points × max p, NaN-padded)."""

    def __init__(self, text: str):
        super().__init__(text)
        pts = self.raw["points"]
        self.points: List[Dict[str, Any]] = pts
        self.mu = _array([p["mu"] for p in pts])
        self.p = np.array([p["p"] for p in pts], dtype=int)
        self.solved = np.array([p["status"] == "solved" for p in pts], dtype=bool)
        self.energy_j = _array([_nan(p["energy_j"]) for p in pts])
        pmax = max([1] + [p["p"] for p in pts])
        self.frequencies_hz = _array(
            [[(p["frequencies_hz"][j] if j < len(p["frequencies_hz"]) else None) for j in range(pmax)] for p in pts]
        )


class Record(_Result):
    """A time integration (``integrate.json``) and its record of the signal
    dofs: ``u`` and ``v`` (dofs × samples) at the times ``t``."""

    def __init__(self, text: str):
        super().__init__(text)
        sig = self.raw["signals"]
        self.dofs: List[int] = sig["dofs"]
        self.fs: float = sig["fs"]
        self.u = _array(sig["u"])
        self.v = _array(sig["v"])
        self.t = sig["t0"] + np.arange(self.u.shape[1] if self.u.ndim == 2 else 0) / self.fs
        self.stationary: bool = self.raw["stationary"]

    def __repr__(self) -> str:
        return f"<squeal.Record μ = {self.raw['mu']}: {self.raw['t_end']:.4f} s, stationary = {self.stationary}>"


class Comparison(_Result):
    """A steady state against a time integration (``compare.json``)."""

    @property
    def max_errors(self) -> Dict[str, float]:
        """The largest relative error over the dofs of each quantity."""
        return {k: _nan(v) for k, v in self.raw["max"].items() if not isinstance(v, (dict, list, str))}


def compare(steady: SteadyState, record: Record) -> Comparison:
    """Compares a steady state with a time integration at the same μ (``squeal compare``)."""
    return Comparison(_squeal.compare(steady.to_json(), record.to_json()))


class Map(_Result):
    """The steady state over μ × a second parameter (``map.json``).

    Grids are (values × μ) arrays: ``peak_contact_m``, ``p`` (the number of
    fundamentals, 0 without a steady state), ``dominant_hz``,
    ``propensity_percent``, ``unstable_modes`` and ``solved``; NaN (or 0)
    where a point is missing.
    """

    def __init__(self, text: str):
        super().__init__(text)
        r = self.raw
        self.parameter: str = r["parameter"]
        self.values = _array(r["values"])
        self.mu = _array(r["mu"])
        shape = (len(self.values), len(self.mu))
        self.peak_contact_m = np.full(shape, math.nan)
        self.dominant_hz = np.full(shape, math.nan)
        self.propensity_percent = np.full(shape, math.nan)
        self.p = np.zeros(shape, dtype=int)
        self.unstable_modes = np.zeros(shape, dtype=int)
        self.solved = np.zeros(shape, dtype=bool)
        for pt in r["points"]:
            c, i = pt["column"], pt["point"]["index"]
            self.peak_contact_m[c, i] = _nan(pt["peak_contact_m"])
            self.dominant_hz[c, i] = _nan(pt["dominant_hz"])
            self.propensity_percent[c, i] = _nan(pt["propensity_percent"])
            self.p[c, i] = pt["point"]["p"]
            self.unstable_modes[c, i] = pt["point"]["unstable_modes"]
            self.solved[c, i] = pt["point"]["status"] == "solved"

    def __repr__(self) -> str:
        return (
            f"<squeal.Map {self.parameter} × μ: {len(self.values)} × {len(self.mu)}, "
            f"{self.raw['solved']} solved, {self.raw['failed']} failed, {self.raw['missing']} missing>"
        )

"""The model: from a file, a built-in example, the FE brake or matrices."""

from __future__ import annotations

import json
import os
import tempfile
from typing import Any, Callable, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from . import _squeal
from .results import Record, Stability, Statics, SteadyState, Sweep
from .settings import grid, integrate_request, solver_settings

Progress = Optional[Callable[[str], Any]]


def _triplets(name: str, a: Any, n: Optional[int] = None) -> Tuple[int, Tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """(n, (rows, cols, values)) of a dense array or a scipy.sparse matrix."""
    if hasattr(a, "tocoo"):
        coo = a.tocoo()
        shape = coo.shape
        rows, cols, vals = coo.row, coo.col, coo.data
    else:
        arr = np.asarray(a, dtype=float)
        if arr.ndim != 2:
            raise ValueError(f"{name}: give a square 2-D array (got {arr.ndim} dimensions)")
        shape = arr.shape
        rows, cols = np.nonzero(arr)
        vals = arr[rows, cols]
        # NaN is nonzero, so it is kept and refused below.
    if shape[0] != shape[1]:
        raise ValueError(f"{name}: give a square matrix (got {shape[0]} × {shape[1]})")
    if n is not None and shape[0] != n:
        raise ValueError(f"{name}: {shape[0]} × {shape[1]}, but M is {n} × {n}")
    return shape[0], (
        np.ascontiguousarray(rows, dtype=np.int64),
        np.ascontiguousarray(cols, dtype=np.int64),
        np.ascontiguousarray(vals, dtype=float),
    )


def _load_pairs(load: Any, n: int) -> List[Tuple[int, float]]:
    """The static load as (dof, value) pairs: a dict, a list of pairs or a dense vector."""
    if load is None:
        return []
    if isinstance(load, Mapping):
        return [(int(d), float(v)) for d, v in load.items()]
    arr = np.asarray(load, dtype=float)
    if arr.ndim == 1:
        if arr.shape[0] != n:
            raise ValueError(f"load: {arr.shape[0]} values for {n} dofs")
        # Non-finite values are kept, for the model to refuse them.
        return [(int(d), float(arr[d])) for d in np.nonzero((arr != 0) | ~np.isfinite(arr))[0]]
    if arr.ndim == 2 and arr.shape[1] == 2:
        return [(int(d), float(v)) for d, v in arr]
    raise ValueError("load: give {dof: value}, [(dof, value), …] or a vector of one value per dof")


class Model:
    """A reduced model M ü + D u̇ + K u + F_nl(u) = F_out (eq. (1) of the paper).

    Build one with :meth:`from_file`, :meth:`from_matrices`, :meth:`example`
    or :meth:`brake`. A model pickles as its canonical model files, so it can
    be sent to Dask workers.
    """

    def __init__(self, handle: "_squeal.Model"):
        self._h = handle

    # -- construction -------------------------------------------------------
    @classmethod
    def from_file(cls, path: Union[str, os.PathLike]) -> "Model":
        """Reads a model file (TOML and the matrix files it names)."""
        return cls(_squeal.Model.from_file(os.fspath(path)))

    @classmethod
    def from_matrices(
        cls,
        M: Any,
        K: Any,
        D: Any = None,
        *,
        contacts: Sequence[Mapping[str, Any]],
        load: Any = None,
        mu: float = 0.0,
        rayleigh: Optional[Tuple[float, float]] = None,
        name: str = "matrices",
    ) -> "Model":
        """A model from numpy arrays or scipy.sparse matrices.

        ``contacts`` is a list of dicts with the keys ``pad_normal``,
        ``pad_tangent`` (dof indices), optionally ``disc_normal`` and
        ``disc_tangent`` (absent: rigid ground), ``kl`` [N/m], ``knl``
        [N/m³], ``sliding`` (±1, default +1) and ``gap`` [m, default 0].
        ``load`` is {dof: value}, a list of pairs or a vector. Give either
        ``D`` or ``rayleigh=(alpha, beta)`` (D = αK + βM); neither means no
        damping. The model checks run: a mass that is not symmetric positive
        definite raises ``ValueError``.
        """
        n, m = _triplets("M", M)
        _, k = _triplets("K", K, n)
        d = None if D is None else _triplets("D", D, n)[1]
        if rayleigh is not None:
            rayleigh = (float(rayleigh[0]), float(rayleigh[1]))
        contact_list = [dict(c) for c in contacts]
        for c in contact_list:
            for key, value in list(c.items()):
                if hasattr(value, "item"):
                    c[key] = value.item()
        return cls(
            _squeal.Model.from_triplets(
                name, n, m, k, d, rayleigh, _load_pairs(load, n), float(mu), json.dumps(contact_list)
            )
        )

    @classmethod
    def example(cls, name: str, progress: Progress = None, **params: Any) -> "Model":
        """A built-in example: ``hoffmann`` (its parameters as keywords,
        e.g. ``k1=1.2e5``), ``two-mode``, or ``brake`` (the FE brake; any
        case field, see :meth:`brake`)."""
        return cls(_squeal.Model.example(name, _set(params), progress))

    @classmethod
    def brake(cls, progress: Progress = None, **case_fields: Any) -> "Model":
        """The built-in FE brake, built and reduced (seconds). Case fields
        are given with ``__`` for the dot: ``pad__thickness=0.006`` sets
        ``pad.thickness`` (``squeal model case`` lists them all); a dict
        with the dotted names works too: ``brake(**{"pad.thickness": 0.006})``."""
        return cls.example("brake", progress, **case_fields)

    def __reduce__(self):
        return (Model, (self._h,))

    def __repr__(self) -> str:
        return f"<squeal.Model {self.name!r}: {self.dofs} dofs, {len(self.contacts)} contacts, μ = {self.mu}>"

    # -- what it is ---------------------------------------------------------
    @property
    def name(self) -> str:
        return self._h.name

    @property
    def source(self) -> str:
        """How results name the model (its file, or the example)."""
        return self._h.source

    @property
    def dofs(self) -> int:
        return self._h.dofs

    @property
    def mu(self) -> float:
        """The model's nominal friction coefficient."""
        return self._h.mu

    @property
    def contacts(self) -> List[Dict[str, Any]]:
        """The contact elements (dof indices, kl, knl, sliding, gap)."""
        return json.loads(self._h.contacts_json())

    @property
    def load(self) -> np.ndarray:
        """The static load F_out, one value per dof."""
        return self._h.load_vector()

    def matrix(self, which: str, sparse: bool = True) -> Any:
        """``"M"``, ``"K"`` or ``"D"`` (Rayleigh damping evaluated): a
        scipy.sparse CSC matrix, or a dense array with ``sparse=False``."""
        rows, cols, vals = self._h.triplets(which)
        n = self.dofs
        if sparse:
            import scipy.sparse

            return scipy.sparse.csc_matrix((vals, (rows, cols)), shape=(n, n))
        out = np.zeros((n, n))
        np.add.at(out, (rows, cols), vals)
        return out

    def checks(self) -> List[Dict[str, Any]]:
        """The model checks (name, field, severity, detail)."""
        return json.loads(self._h.checks_json())

    def write(self, directory: Union[str, os.PathLike], stem: str) -> str:
        """Writes the model as ``DIR/STEM.toml`` with its Matrix Market files."""
        return os.fspath(self._h.write(os.fspath(directory), stem))

    # -- analyses -----------------------------------------------------------
    def statics(self, mu: float) -> Statics:
        """The sliding equilibrium at ``mu`` (eq. (4) of the paper)."""
        return Statics(json.loads(self._h.statics(float(mu))))

    def stability(self, mu: Iterable[float], *, fmax_hz: Optional[float] = None, progress: Progress = None) -> Stability:
        """The CEA over the grid ``mu``: tracked modes and Hopf points (the
        file ``squeal stability`` writes). Above 2000 dofs give ``fmax_hz``:
        the modes up to it are found by the sparse shift-invert eigensolver."""
        return Stability(self._h.stability(grid("mu", mu), fmax_hz, progress))

    def solve(
        self,
        mu: float,
        *,
        start: Optional[SteadyState] = None,
        progress: Progress = None,
        **settings: Any,
    ) -> SteadyState:
        """One GCHBM steady state at ``mu``.

        Settings as keywords, the command line's defaults otherwise:
        ``nh`` (harmonic order, 3), ``modes`` (``"auto"``, a number of
        modes, or the frequencies in Hz to choose), ``condense``
        (``"none"``, ``"nonlinear"``, ``"gaps"``), ``n_tau``, ``eta``,
        ``linearization``, ``eps1``, ``eps2``, ``max_iterations``,
        ``amplitude_control``, ``resolution_check``, ``pass_unstable``,
        ``torus_verdict``. ``start`` continues from a steady state at a
        nearby μ. Raises ``ConvergenceError`` when the solve does not
        converge (the unconverged result is its ``result`` attribute) and
        ``StableEquilibriumError`` when no mode is unstable at ``mu``.
        """
        s = json.dumps(solver_settings(**settings))
        text = self._h.solve(float(mu), s, None if start is None else start.to_json(), progress)
        steady = SteadyState(text)
        if not steady.converged:
            err = _squeal.ConvergenceError(f"GCHBM at μ = {mu} did not converge: {steady.raw['diagnosis']}")
            err.result = steady
            raise err
        return steady

    def sweep(
        self,
        mu: Iterable[float],
        *,
        out: Optional[Union[str, os.PathLike]] = None,
        resume: bool = False,
        progress: Progress = None,
        **settings: Any,
    ) -> Sweep:
        """Steady states along ``mu`` by continuation (``squeal sweep``):
        written point by point into ``out`` (a temporary folder when none)."""
        s = json.dumps(solver_settings(**settings))
        mus = grid("mu", mu)
        if out is None:
            with tempfile.TemporaryDirectory() as tmp:
                return Sweep(self._h.sweep(mus, s, tmp, False, progress))
        return Sweep(self._h.sweep(mus, s, os.fspath(out), resume, progress))

    def integrate(
        self,
        mu: float,
        *,
        start: Optional[SteadyState] = None,
        progress: Progress = None,
        **request: Any,
    ) -> Record:
        """A time integration at ``mu`` (``squeal integrate``): from the
        perturbed equilibrium, or from ``start``. Keywords are the request's
        fields: ``method`` (``"runge_kutta"`` or ``"implicit"``, the generalized-α scheme),
        ``t_end``, ``dt``, ``rtol``, ``fixed_end``, ``fs``, ``dofs``, …"""
        with tempfile.TemporaryDirectory() as tmp:
            if start is not None:
                path = os.path.join(tmp, "start.json")
                with open(path, "w") as f:
                    f.write(start.to_json())
                request["from"] = path
            req = integrate_request(mu=float(mu), **request)
            return Record(self._h.integrate(json.dumps(req), progress))


def _set(params: Mapping[str, Any]) -> List[str]:
    """Keywords as the library's KEY=VALUE overrides (``a__b`` is ``a.b``)."""
    out = []
    for key, value in params.items():
        if hasattr(value, "item"):
            value = value.item()
        if isinstance(value, bool):
            value = "true" if value else "false"
        out.append(f"{key.replace('__', '.')}={value!r}" if isinstance(value, float) else f"{key.replace('__', '.')}={value}")
    return out

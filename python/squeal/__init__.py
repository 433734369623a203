"""squeal: nonlinear vibration of squealing disc brakes.

Friction couples modes of disc and pad until they go unstable; the complex
eigenvalue analysis (CEA) says which modes are unstable, and the Generalized
Constrained Harmonic Balance Method (GCHBM) of N. Coudeyras, S. Nacivet and
J.-J. Sinou, "Periodic and quasi-periodic solutions for multi-instabilities
involved in brake squeal", Journal of Sound and Vibration 328 (2009)
520-540, computes the periodic or quasi-periodic vibration they settle on.

>>> import squeal
>>> model = squeal.Model.example("two-mode")
>>> cea = model.stability(numpy.arange(0.0, 0.5, 0.01))      # doctest: +SKIP
>>> steady = model.solve(0.3, nh=5)                          # doctest: +SKIP
>>> steady.frequencies_hz                                    # doctest: +SKIP

Every result is the library's result file (the JSON the command line
writes) with numpy arrays over it: ``result.raw`` is the file as a dict,
``result.to_json()`` its text.
"""

from ._squeal import (
    ConvergenceError,
    SquealError,
    StableEquilibriumError,
    __version__,
    set_threads,
)
from .model import Model
from .results import Comparison, Map, Record, Stability, Statics, SteadyState, Sweep, compare
from .maps import map

__all__ = [
    "Model",
    "Statics",
    "Stability",
    "SteadyState",
    "Sweep",
    "Record",
    "Comparison",
    "Map",
    "compare",
    "map",
    "SquealError",
    "ConvergenceError",
    "StableEquilibriumError",
    "set_threads",
    "__version__",
]

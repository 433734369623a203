"""Keyword arguments turned into the library's requests (as JSON)."""

from __future__ import annotations

import json
import math
from typing import Any, Dict

from . import _squeal

_SETTINGS: Dict[str, Any] = json.loads(_squeal.default_settings())
_INTEGRATE: Dict[str, Any] = json.loads(_squeal.default_integrate())


def _modes(value: Any) -> Any:
    """'auto', a number of modes, or the frequencies [Hz] to select."""
    if isinstance(value, str):
        if value == "auto":
            return "auto"
        raise ValueError(
            f"modes={value!r}: give 'auto', a number of modes, or a list of frequencies in Hz"
        )
    if isinstance(value, bool):
        raise ValueError(f"modes={value!r}: give 'auto', a number of modes, or a list of frequencies in Hz")
    if isinstance(value, int):
        if value < 1:
            raise ValueError(f"modes={value}: give at least one mode")
        return {"count": value}
    try:
        freqs = [float(f) for f in value]
    except (TypeError, ValueError):
        raise ValueError(
            f"modes={value!r}: give 'auto', a number of modes, or a list of frequencies in Hz"
        ) from None
    return {"select": freqs}


def _plain(name: str, value: Any) -> Any:
    """A keyword value as JSON: numpy scalars and arrays to Python's, NaN refused."""
    if hasattr(value, "tolist"):
        value = value.tolist()
    if isinstance(value, float) and not math.isfinite(value):
        raise ValueError(f"{name}={value}: give a finite number")
    if isinstance(value, (list, tuple)):
        return [_plain(name, v) for v in value]
    return value


def _merge(defaults: Dict[str, Any], what: str, kwargs: Dict[str, Any]) -> Dict[str, Any]:
    out = dict(defaults)
    for key, value in kwargs.items():
        if key not in defaults:
            known = ", ".join(sorted(defaults))
            raise ValueError(f"unknown {what} `{key}`: the {what}s are {known}")
        out[key] = _plain(key, value)
    return out


def solver_settings(**kwargs: Any) -> Dict[str, Any]:
    """The GCHBM settings: the library's defaults with `kwargs` over them."""
    if "modes" in kwargs:
        kwargs["modes"] = _modes(kwargs["modes"])
    return _merge(_SETTINGS, "setting", kwargs)


def integrate_request(**kwargs: Any) -> Dict[str, Any]:
    """The time-integration request: the library's defaults with `kwargs` over them."""
    return _merge(_INTEGRATE, "integration setting", kwargs)


def grid(name: str, values: Any) -> list:
    """A 1-D list of finite floats."""
    try:
        out = [float(v) for v in (values.tolist() if hasattr(values, "tolist") else values)]
    except (TypeError, ValueError):
        raise ValueError(f"{name}: give a sequence of numbers") from None
    if not out:
        raise ValueError(f"{name}: give at least one value")
    bad = [v for v in out if not math.isfinite(v)]
    if bad:
        raise ValueError(f"{name}: {bad[0]} is not a finite number")
    return out

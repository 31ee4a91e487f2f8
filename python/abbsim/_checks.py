"""Input checks shared by the Python wrappers: every failure is a ParameterError naming the
argument and the value received."""

from __future__ import annotations

from typing import Any

import numpy as _np

from ._abbsim import ParameterError, Params


def params(p: object) -> Params:
    """``p`` itself if it is an ``abbsim.Params``, else ParameterError."""
    if not isinstance(p, Params):
        raise ParameterError(f"invalid option `p` = {p!r}: must be an abbsim.Params")
    return p


def vector(name: str, value: Any) -> _np.ndarray:
    """Any array-like of reals (any memory layout, any real dtype) as a contiguous float64
    vector, or ParameterError."""
    try:
        if _np.iscomplexobj(value):
            raise TypeError("complex values are not accepted")
        arr = _np.ascontiguousarray(value, dtype=_np.float64)
    except (TypeError, ValueError) as exc:
        raise ParameterError(f"invalid option `{name}`: cannot be read as real numbers ({exc})") from None
    if arr.ndim != 1:
        raise ParameterError(f"invalid option `{name}` of shape {arr.shape}: must be one-dimensional")
    return arr

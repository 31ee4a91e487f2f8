"""Input checks shared by the Python wrappers: every failure is a ParameterError naming the
argument and the value received.

One rule for scalars everywhere (``Params`` keywords, ``simulate``, ``state_from_paper``,
``stability_map``, ``onset_speeds``, the command line): a real is any ``numbers.Real`` (int,
float, numpy integer and floating scalars) or a 0-d numpy array of one; an integer is any
``numbers.Integral`` or a 0-d integer array. Booleans (``True``, ``np.bool_``) are refused
although Python counts them as integers, and so are strings, complex numbers and arrays with
a dimension.
"""

from __future__ import annotations

import numbers
from typing import Any

import numpy as _np

from ._abbsim import ParameterError, Params, System


def params(p: object) -> Params:
    """``p`` itself if it is an ``abbsim.Params``, else ParameterError."""
    if not isinstance(p, Params):
        raise ParameterError(f"invalid option `p` = {p!r}: must be an abbsim.Params")
    return p


def system_or_params(p: object) -> "Params | System":
    """``p`` itself if it is an ``abbsim.Params`` or an ``abbsim.System``, else ParameterError."""
    if not isinstance(p, (Params, System)):
        raise ParameterError(f"invalid option `p` = {p!r}: must be an abbsim.Params or an abbsim.System")
    return p


def _scalar(name: str, value: object, what: str, kind: str) -> object:
    """``value`` unwrapped from a 0-d array, or ParameterError for a bool or a larger array."""
    if isinstance(value, _np.ndarray):
        if value.ndim != 0:
            raise ParameterError(f"invalid {kind} `{name}` of shape {value.shape}: must be {what}, not an array")
        value = value[()]
    if isinstance(value, (bool, _np.bool_)):
        raise ParameterError(f"invalid {kind} `{name}` = {value!r}: must be {what}, not a bool")
    return value


def real(name: str, value: object, kind: str = "option") -> float:
    """A real scalar as float (see the module docs for the rule), or ParameterError naming it
    (as an ``option``, or a ``parameter`` of ``Params``)."""
    v = _scalar(name, value, "a real number", kind)
    if not isinstance(v, numbers.Real):
        raise ParameterError(f"invalid {kind} `{name}` = {value!r}: must be a real number")
    try:
        return float(v)
    except OverflowError:  # an int beyond the float range: do not print its digits
        digits = len(str(abs(v))) if isinstance(v, int) else 0
        raise ParameterError(
            f"invalid {kind} `{name}` = an integer of {digits} digits: must be a real number "
            "within the float range (|x| < 1.8e308)"
        ) from None


def integer(name: str, value: object, kind: str = "option") -> int:
    """An integer scalar as int (see the module docs for the rule), or ParameterError naming it."""
    v = _scalar(name, value, "an integer", kind)
    if not isinstance(v, numbers.Integral):
        raise ParameterError(f"invalid {kind} `{name}` = {value!r}: must be an integer")
    return int(v)


def vector(name: str, value: Any) -> _np.ndarray:
    """Any array-like of reals (any memory layout, any real dtype) as a contiguous float64
    vector, or ParameterError."""
    try:
        if _np.iscomplexobj(value):
            raise TypeError("complex values are not accepted")
        arr = _np.require(value, dtype=_np.float64, requirements=["C", "A"])  # aligned too (unpickled buffers may not be)
    except (TypeError, ValueError) as exc:
        raise ParameterError(f"invalid option `{name}`: cannot be read as real numbers ({exc})") from None
    if arr.ndim != 1:
        raise ParameterError(f"invalid option `{name}` of shape {arr.shape}: must be one-dimensional")
    return arr

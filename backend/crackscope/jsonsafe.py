"""The one JSON rule for non-finite numbers, used wherever crackscope writes JSON.

Strict JSON has no NaN or Infinity, so:

* NaN (a quantity that has no value, e.g. no speed fitted) is written ``null``;
* +inf and -inf (e.g. the speed of an instant break) are written as the strings
  ``"inf"`` and ``"-inf"``.

``encode`` applies the rule to nested dicts, lists and tuples (numpy scalars included);
``dumps`` is ``json.dumps`` after ``encode``, refusing anything still not strict JSON;
``number`` reads a value written this way back as a float.
"""

from __future__ import annotations

import json
import math
from numbers import Integral, Real

INF, NEG_INF = "inf", "-inf"


def encode(x):
    """``x`` with every NaN as None and every infinity as "inf"/"-inf"."""
    if isinstance(x, bool) or x is None or isinstance(x, str):
        return x
    if isinstance(x, Integral):
        return int(x)
    if isinstance(x, Real):
        v = float(x)
        if math.isfinite(v):
            return v
        return None if math.isnan(v) else (INF if v > 0 else NEG_INF)
    if isinstance(x, dict):
        return {str(k): encode(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [encode(v) for v in x]
    return x


def dumps(obj, **kwargs) -> str:
    """Strict JSON of ``obj`` under the rule above."""
    return json.dumps(encode(obj), allow_nan=False, **kwargs)


def number(v) -> float:
    """A float from a value written under the rule (None -> NaN, "inf" -> inf)."""
    if v is None:
        return math.nan
    if v == INF:
        return math.inf
    if v == NEG_INF:
        return -math.inf
    return float(v)

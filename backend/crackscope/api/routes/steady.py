"""GET /api/steady/curve: the steady solver's V-G curve at one L/d (exact travelling-wave
solution, ``crackscope.steady``), for the explorer to draw before any live point lands.
V/V0 against G/G0 depends on L/d alone; each L/d is computed once and kept."""

from __future__ import annotations

import threading
from functools import lru_cache

import numpy as np
from fastapi import APIRouter, HTTPException, Query

from ...steady import SteadyInputError, limits, steady_point

router = APIRouter(prefix="/api/steady", tags=["steady"])

#: speeds V/V0 of the curve: from just above the lower bound to just below G0
SPEEDS = np.geomspace(1e-3, 30.0, 22)
CURVES_KEPT = 32
MAX_L_OVER_D = 6400
_computing = threading.Lock()  # a class opening one page each computes one curve, once


@lru_cache(maxsize=CURVES_KEPT)
def _curve(n: int) -> dict:
    points = [steady_point(n, float(c), method="wh") for c in SPEEDS]
    return {"L_over_d": n, "lower_bound": limits(n)["V_to_0"]["G_over_G0"],
            "G_over_G0": [r.G_over_G0 for r in points],
            "V_over_V0": [r.V_over_V0 for r in points]}


@router.get("/curve", summary="The steady V-G curve at one L/d (exact solver, cached)")
def curve(L_over_d: int = Query(..., ge=4, le=MAX_L_OVER_D,
                                description="strip width over lattice constant")) -> dict:
    with _computing:
        try:
            return _curve(L_over_d)
        except SteadyInputError as exc:
            raise HTTPException(422, detail=str(exc)) from None

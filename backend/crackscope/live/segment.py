"""A segment of a live session: the tip path while one eps0 is held, its speed fit
and its V–G point.  Changing eps0 (or resetting) ends a segment and starts the next."""

from __future__ import annotations

import math

import numpy as np

from ..observers.tip import NO_FIT, SpeedFit, fit_block, fit_speed, is_steady
from ..params import RunParams
from .messages import Point

HISTORY_MAX = 50_000      # tip-history points kept for the V fit
DEFAULT_STEADY_TOL = 0.003


class Segment:
    """The tip path of one eps0, fitted on demand (see ``observers/tip.py``)."""

    def __init__(self, number: int, p: RunParams, t: float, x_tip: float,
                 steady_tol: float | None):
        self.number = number
        self.p = p
        self.steady_tol = steady_tol or DEFAULT_STEADY_TOL
        self._t = [np.array([t])]
        self._x = [np.array([x_tip])]
        self._n = 1
        self.t_last_tip = t
        self.fit: SpeedFit = NO_FIT
        self.steady = False
        self.point_sent = False

    def add(self, t: np.ndarray, x: np.ndarray) -> None:
        """Tip moves: their times and the tip positions they reached."""
        if not len(t):
            return
        self._t.append(t)
        self._x.append(x)
        self._n += len(t)
        self.t_last_tip = float(t[-1])
        if self._n > 2 * HISTORY_MAX:
            self.refit()

    def restart(self, t: float, x_tip: float) -> None:
        """The step changed: V is fitted from here on, at one step."""
        self._t, self._x, self._n = [np.array([t])], [np.array([x_tip])], 1
        self.fit, self.steady = NO_FIT, False

    def refit(self) -> None:
        """Fit V on the path so far, then keep only its last ``HISTORY_MAX`` moves."""
        t, x = np.concatenate(self._t), np.concatenate(self._x)
        self._t, self._x = [t[-HISTORY_MAX:]], [x[-HISTORY_MAX:]]
        self._n = len(self._t[0])
        self.fit = fit_speed(t, x, block=fit_block(self.p)) if len(t) > 8 else NO_FIT
        self.steady = is_steady(self.fit, self.steady_tol)

    def point(self, *, arrested: bool, final: bool) -> Point | None:
        """This segment's V–G point (V = 0 when arrested); None while V is unknown."""
        p = self.p
        V = 0.0 if arrested else self.fit.V
        err = 0.0 if arrested else self.fit.V_err
        if not math.isfinite(V):
            return None
        self.point_sent = True
        return Point(segment=self.number, eps0=p.eps0, G_over_G0=p.G_over_G0, V=V,
                     V_err=err if math.isfinite(err) else 0.0, V_over_V0=V / p.V0,
                     arrested=arrested, final=final, params=p.model_dump())

"""What a live session sends on its own clocks (mixed into ``LiveSession``): frames,
the latest stats (with the speed fit and, once steady, the V–G point) and the tip
opening around a break."""

from __future__ import annotations

import math

from ..observers.frames import FLAG_ARRESTED, FLAG_PAUSED, encode_frames
from ..observers.shape import live_profile
from . import messages as M

STATS_EVERY = 0.1         # s between stats messages
PROFILE_EVERY = 1.0       # s between tip-profile captures
FIT_EVERY = 0.25          # s between speed fits
POINT_REFRESH = 3.0       # s between refreshed (non-final) V-G points


class Output:
    """Frames, stats and tip profiles of a ``LiveSession``."""

    def _frame(self, now: float) -> None:
        self.seq += 1
        flags = {"paused": FLAG_PAUSED, "arrested": FLAG_ARRESTED}.get(self.state, 0)
        self.outbox.put_frame(*encode_frames(self.sim, self.vp, self.sizes, seq=self.seq,
                                             flags=flags, lab=self.lab))
        period = 1.0 / self.frame_rate  # on a clock: a late frame does not delay the next
        late = now - self._next_frame
        self._next_frame = (self._next_frame if 0 <= late < period else now) + period
        self._force_frame = False

    def _stats(self, now: float) -> None:
        self._last_stats = now
        self._flush_breaks()
        seg = self.segment
        if now - self._last_fit > FIT_EVERY and self.state in ("running", "paused"):
            self._last_fit = now
            was = seg.steady
            seg.refit()
            if seg.steady and (not was or not seg.point_sent
                               or now - self._last_point > POINT_REFRESH):
                self._last_point = now
                self._point(final=False)
        if now - self._fps_t >= 1.0:
            self.fps = (self.frames_sent - self._fps_n) / (now - self._fps_t)
            self._fps_t, self._fps_n = now, self.frames_sent
        sim, p, fit = self.sim, self.p, seg.fit
        V = 0.0 if self.state == "arrested" else (fit.V if math.isfinite(fit.V) else None)
        s, h = sim.breaks
        self.outbox.put_latest("stats", M.Stats(
            t=sim.t, x_tip=sim.x_tip, V=V,
            V_err=fit.V_err if V and math.isfinite(fit.V_err) else None,
            V_over_V0=V / p.V0 if V is not None else None, G_over_G0=p.G_over_G0,
            eps0=p.eps0, breaks_stretch=s, breaks_shear=h, steady=seg.steady,
            state=self.state, segment=seg.number, fps=self.fps,
            steps_per_s=self._steps_rate).model_dump_json())

    def _profile(self) -> None:
        fit, p = self.segment.fit, self.p
        V = fit.V if math.isfinite(fit.V) and fit.V > 0 else None
        got = live_profile(self.sim, V, t_stop=self._stop_due(), clock=self.clock)
        self._events()
        if got is None:
            return
        x, before, after = got
        self.outbox.put_latest("profile", M.Profile(
            t=self.sim.t, x=x.astype(float).tolist(), before=before.tolist(),
            after=after.tolist(), G_over_G0=p.G_over_G0,
            V_over_V0=(V / p.V0) if V else None).model_dump_json())

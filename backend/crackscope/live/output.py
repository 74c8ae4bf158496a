"""What a live session sends, on its own clocks: frames, the latest stats (with the
speed fit and, once steady, the V–G point), the tip opening around a break, and the
break events in batches.  ``LiveOutput`` holds the view and those clocks; it reads the
run it is given (``work.LiveRun``) and never changes it."""

from __future__ import annotations

import math
from typing import Callable

from ..observers.frames import FLAG_ARRESTED, FLAG_PAUSED, LabWindow, Viewport, encode_frames
from ..observers.shape import live_profile
from . import messages as M
from .outbox import Outbox

STATS_EVERY = 0.1         # s between stats messages
PROFILE_EVERY = 1.0       # s between tip-profile captures
FIT_EVERY = 0.25          # s between speed fits
POINT_REFRESH = 3.0       # s between refreshed (non-final) V-G points
BREAKS_FLUSH = 2000       # breaks per batch at most


class LiveOutput:
    """The view of a live session and what it sends: frames, stats, profiles, points."""

    def __init__(self, outbox: Outbox, *, frame_rate: float, clock: Callable[[], float]):
        self.outbox = outbox
        self.frame_rate = frame_rate
        self.clock = clock
        self.vp = Viewport()
        self.lab = LabWindow()    # the lab view's still stretch, shared by every size
        self.sizes: frozenset[tuple[int, int]] = frozenset()  # viewers' size buckets
        self.force_frame = False  # a frame at once (after a control, a stop)
        self.seq = 0
        self.fps = 0.0
        self.frames_sent = 0      # counted by the sender on the event loop
        self.points = 0
        self._breaks: list[list[float]] = []
        self._next_frame = self.last_stats = self.last_profile = 0.0
        self._last_fit = self._last_point = 0.0
        self._fps_t, self._fps_n = clock(), 0

    def send(self, msg) -> None:
        self.outbox.put_must(msg.model_dump_json())

    def new_run(self) -> None:
        """A new lattice: a fresh lab window, and nothing of the old run follows."""
        self.lab = LabWindow()
        self._breaks = []
        self.force_frame = True
        self.last_profile = self.clock()
        self.outbox.forget_latest()  # the old run's stats, profile and frame must not follow

    def new_segment(self) -> None:
        self._last_fit = 0.0

    def frame_due(self, now: float) -> bool:
        return now >= self._next_frame

    def frame(self, run, now: float) -> None:
        self.seq += 1
        flags = {"paused": FLAG_PAUSED, "arrested": FLAG_ARRESTED}.get(run.state, 0)
        self.outbox.put_frame(*encode_frames(run.sim, self.vp, self.sizes, seq=self.seq,
                                             flags=flags, lab=self.lab))
        period = 1.0 / self.frame_rate  # on a clock: a late frame does not delay the next
        late = now - self._next_frame
        self._next_frame = (self._next_frame if 0 <= late < period else now) + period
        self.force_frame = False

    def breaks(self, rows: list[list[float]]) -> None:
        self._breaks.extend(rows)
        if len(self._breaks) >= BREAKS_FLUSH:
            self.flush_breaks()

    def flush_breaks(self) -> None:
        while self._breaks:
            batch, self._breaks = self._breaks[:BREAKS_FLUSH], self._breaks[BREAKS_FLUSH:]
            self.send(M.Breaks(items=batch))

    def point(self, run, *, final: bool) -> None:
        point = run.segment.point(arrested=run.state == "arrested", final=final)
        if point is not None:
            self.send(point.model_copy(update=run.step_of(point.V)))
            self.points += 1

    def stats(self, run, now: float) -> None:
        self.last_stats = now
        self.flush_breaks()
        seg = run.segment
        if now - self._last_fit > FIT_EVERY and run.state in ("running", "paused"):
            self._last_fit = now
            was = seg.steady
            seg.refit()
            if seg.steady and (not was or not seg.point_sent
                               or now - self._last_point > POINT_REFRESH):
                self._last_point = now
                self.point(run, final=False)
        if now - self._fps_t >= 1.0:
            self.fps = (self.frames_sent - self._fps_n) / (now - self._fps_t)
            self._fps_t, self._fps_n = now, self.frames_sent
        sim, p, fit = run.sim, run.sim.p, seg.fit
        V = 0.0 if run.state == "arrested" else (fit.V if math.isfinite(fit.V) else None)
        s, h = sim.breaks
        self.outbox.put_latest("stats", M.Stats(
            t=sim.t, x_tip=sim.x_tip, V=V,
            V_err=fit.V_err if V and math.isfinite(fit.V_err) else None,
            V_over_V0=V / p.V0 if V is not None else None, G_over_G0=p.G_over_G0,
            eps0=p.eps0, breaks_stretch=s, breaks_shear=h, steady=seg.steady,
            state=run.state, segment=seg.number, fps=self.fps,
            steps_per_s=run.steps_rate).model_dump_json())

    def profile_due(self, run, now: float) -> bool:
        if run.state != "running" or now - self.last_profile < PROFILE_EVERY:
            return False
        self.last_profile = now
        return True

    def profile(self, run) -> None:
        """The tip opening around the next break (the run advances to it: its events go
        through the run's trackers)."""
        fit, p = run.segment.fit, run.sim.p
        V = fit.V if math.isfinite(fit.V) and fit.V > 0 else None
        got = live_profile(run.sim, V, t_stop=run.horizon(), clock=self.clock)
        run.take_events()
        if got is None:
            return
        x, before, after = got
        self.outbox.put_latest("profile", M.Profile(
            t=run.sim.t, x=x.astype(float).tolist(), before=before.tolist(),
            after=after.tolist(), G_over_G0=p.G_over_G0,
            V_over_V0=(V / p.V0) if V else None).model_dump_json())

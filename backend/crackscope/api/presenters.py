"""A shared session belongs to its presenter, not to one socket.

Sharing issues a presenter token (kept by the page, never shown; the code is for
viewers).  When the presenter's socket goes, its session, share and slot are held for
``grace_s``: meanwhile its outbox still reaches the viewers (they are told the
presenter is reconnecting) and a socket that brings the token (``/ws/live?presenter=T``)
takes the same run back, with its code, its latest messages and its points.  A socket
bringing the token while the old one is still open (a network drop the server has not
noticed yet) takes the run over and the old socket is let go.  The share ends when the
presenter ends it (``end_share``), when the run's thread ends, or when the grace period
passes without the presenter.
"""

from __future__ import annotations

import asyncio
import logging
import secrets
from dataclasses import dataclass, field
from typing import Callable

from ..live import LiveSession
from . import schemas as S
from .lan import reachable_addresses
from .share import REPLAYED, Share

log = logging.getLogger("crackscope.share")

TOKEN_BYTES = 24


@dataclass(eq=False)
class Presence:
    """What outlives a presenter's socket: the session, its share, the event its thread
    wakes, and ``finish`` (what ends them all: slot, line, share, thread)."""

    session: LiveSession
    share: Share
    wake: asyncio.Event
    finish: Callable[[str], None]
    seat: object = None                   # its claim on a live slot (waiting.Seat)
    token: str | None = None
    socket: object | None = None          # the socket driving it now (None: held)
    lost: asyncio.Future | None = None    # set when another socket takes it over
    relay: asyncio.Task | None = None     # the outbox to the viewers while held
    expiry: asyncio.TimerHandle | None = None
    finished: bool = field(default=False)

    @property
    def shared(self) -> bool:
        return self.share.code is not None and not self.share.ended


class Presenters:
    """The presenter tokens of one server (one per published share, so bounded by the
    shares' cap), and the sessions held while their presenter is away."""

    def __init__(self, grace_s: float, host: str = "127.0.0.1"):
        self.grace_s = grace_s
        self.host = host  # where the server listens: which addresses a link may name
        self.by_token: dict[str, Presence] = {}

    def addresses(self) -> list[str]:
        return reachable_addresses(self.host)

    def issue(self, presence: Presence) -> str:
        if presence.token is None:
            presence.token = secrets.token_urlsafe(TOKEN_BYTES)
            self.by_token[presence.token] = presence
        return presence.token

    def claim(self, token: str | None) -> Presence | None:
        """The held (or still attached) presence of this token, or None."""
        presence = self.by_token.get(token or "")
        if presence is None or presence.finished or not presence.shared:
            return None
        return presence

    def attach(self, presence: Presence, socket) -> None:
        """``socket`` drives the presence from now on; an earlier one is let go."""
        if presence.lost is not None and not presence.lost.done():
            presence.lost.set_result(True)  # the old socket's loop ends, keeping the run
        if presence.expiry is not None:
            presence.expiry.cancel()
            presence.expiry = None
        if presence.relay is not None:
            presence.relay.cancel()
            presence.relay = None
        returning = presence.socket is None and presence.token is not None
        presence.socket = socket
        presence.lost = asyncio.get_running_loop().create_future()
        if returning:
            presence.share.relay_text(S.Presenter(state="back").model_dump_json())

    def let_go(self, presence: Presence, socket, why: str) -> None:
        """The socket ``socket`` has gone: hold the shared run for the grace period, or end
        it (not shared, thread ended); nothing when another socket took it over."""
        if presence.socket is not socket or presence.finished:
            return
        presence.socket = None
        if not presence.shared or presence.session.ended is not None or not presence.session.started:
            self.end(presence, why)
            return
        presence.share.relay_text(S.Presenter(state="away", grace_s=self.grace_s).model_dump_json())
        presence.relay = asyncio.create_task(self._relay(presence))
        presence.expiry = asyncio.get_running_loop().call_later(
            self.grace_s, self.end, presence,
            f"the presenter did not come back within {self.grace_s / 60:g} minutes: "
            "this shared session has ended")

    def end(self, presence: Presence, why: str) -> None:
        """End the share (viewers told ``why``), forget the token, end the run."""
        if presence.finished:
            return
        presence.finished = True
        self.by_token.pop(presence.token or "", None)
        if presence.expiry is not None:
            presence.expiry.cancel()
        if presence.relay is not None and presence.relay is not asyncio.current_task():
            presence.relay.cancel()
        presence.finish(why)

    def unshare(self, presence: Presence, hub, why: str) -> None:
        """The presenter ended its share: viewers told, code and token void; the run goes on."""
        self.by_token.pop(presence.token or "", None)
        presence.token = None
        hub.end(presence.share, S.Ended(message=why).model_dump_json())
        presence.share.reopen()

    async def _relay(self, presence: Presence) -> None:
        """While the presenter is away: the outbox to the viewers (frames made only for them)."""
        session, share, wake = presence.session, presence.share, presence.wake
        try:
            while session.ended is None:
                session.outbox.frame_wanted = bool(share.viewers)
                await wake.wait()
                wake.clear()
                for kind, payload in session.outbox.take():
                    if kind == "bytes":
                        share.relay_frame(payload)
                    elif kind == "sized":
                        share.relay_sized(payload)
                    else:
                        share.relay_text(payload)
            self.end(presence, f"the presenter's run has {session.ended}: this shared "
                               "session has ended")
        except asyncio.CancelledError:
            pass


def replay(share: Share) -> list[str]:
    """What a returning presenter is sent first: its run's latest messages and points."""
    texts = [share.latest[k] for k in REPLAYED if k in share.latest]
    return texts[:1] + list(share.points) + texts[1:]  # points after their run's start


def share_message(presence: Presence, presenters: Presenters, hub, kind: str,
                  owner: str | None = None):
    """The answer to a presenter's ``share`` (its code, token and addresses) or
    ``end_share``; ``owner``: the address its shares count against."""
    share = presence.share
    if kind == "end_share":
        if not presence.shared:
            return S.Error(message="this session is not shared")
        code = share.code
        presenters.unshare(presence, hub, "the presenter ended this shared session")
        return S.Unshared(code=code)
    why = hub.publish(share, owner=owner)
    if why is not None:
        return S.Error(message=why)
    return _shared(presence, presenters, hub)


def _shared(presence: Presence, presenters: Presenters, hub) -> S.Shared:
    return S.Shared(code=presence.share.code, max_viewers=hub.max_viewers,
                    token=presenters.issue(presence), grace_s=presenters.grace_s,
                    addresses=presenters.addresses())


def shared_again(presence: Presence, presenters: Presenters, hub) -> list[str]:
    """What a presenter coming back is sent after its hello: its share, then its run's
    latest messages and points (the sender goes on from there)."""
    return [_shared(presence, presenters, hub).model_dump_json(), *replay(presence.share)]

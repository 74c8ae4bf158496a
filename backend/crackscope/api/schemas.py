"""The WebSocket protocol of ``/ws/live``, in one place for the web layer.

Text messages are JSON objects tagged by ``type``.  The client sends
``ClientMessage``s; the server answers with ``ServerMessage``s and streams
binary frames.  The session's messages and the frame layout are the engine's
(``live/messages.py``, ``observers/frames.py``), re-exported here; the
connection's own messages (``hello``, ``busy``) are defined here.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal, Union

from pydantic import Field, TypeAdapter

from ..live.messages import (CLIENT_MESSAGE, CLIENT_TYPES, PROTOCOL_VERSION, Ack, Breaks,
                             ClientMessage, Error, Ligament, Msg, Pause, Ping, Point, Profile, Reset,
                             Resume, SetEps0, SetView, Speed, Start, Started, Stats, Step,
                             Stopped, describe_error)
from ..observers.frames import (FLAG_ARRESTED, FLAG_PAUSED, FRAME_HEADER, FRAME_HEADER_SIZE,
                                FRAME_MAGIC, QUANT_FLOAT32, QUANT_UINT16, STRAIN_BROKEN,
                                STRAIN_SCALE, Viewport)


class Hello(Msg):
    """The first message on a connection: what this server offers."""

    type: Literal["hello"] = "hello"
    version: int = PROTOCOL_VERSION
    frame_rate: float
    scenes: dict[str, dict[str, Any]]
    accuracy: list[str]
    sweepable: list[str]
    client_types: list[str] = list(CLIENT_TYPES)
    watching: str | None = Field(None, description="the shared session this viewer watches")
    kernels_ready: bool = Field(True, description=(
        "false while the server compiles its kernels (a first start then waits for them)"))
    resumed: str | None = Field(None, description=(
        "the shared session (its code) a presenter's token took back: no start needed"))


class Busy(Msg):
    type: Literal["busy"] = "busy"
    message: str
    max_live: int
    shared: int = Field(0, description="shared sessions one may watch meanwhile")
    position: int | None = Field(None, description="place in line for a slot (1: next)")
    waiting: int | None = Field(None, description="clients in line")


class Share(Msg):
    """Client: share this session (viewers join with ``/ws/live?watch=CODE``)."""

    type: Literal["share"]


class Seen(Msg):
    """Viewer: a frame arrived (lets the server keep at most two frames on their way)."""

    type: Literal["seen"]


class EndShare(Msg):
    """Presenter: end the share (its viewers are told; the run goes on, unshared)."""

    type: Literal["end_share"]


class Shared(Msg):
    type: Literal["shared"] = "shared"
    code: str
    max_viewers: int
    token: str | None = Field(None, description=(
        "proves the presenter on a later socket (/ws/live?presenter=TOKEN) within grace_s"))
    grace_s: float | None = None
    addresses: list[str] = Field(default_factory=list, description=(
        "the server's non-loopback addresses, for a link viewers on the LAN can open"))


class Unshared(Msg):
    """To the presenter: its share has ended (code and token are void)."""

    type: Literal["unshared"] = "unshared"
    code: str


class Presenter(Msg):
    """To a viewer: the presenter's socket went (``away``: the run is held for
    ``grace_s``) or came back."""

    type: Literal["presenter"] = "presenter"
    state: Literal["away", "back"]
    grace_s: float | None = None


class Ended(Msg):
    """To a viewer: the shared session has ended (or there is none by that code)."""

    type: Literal["ended"] = "ended"
    message: str


#: what a connection accepts: the session's controls and ``share``
CONNECTION_TYPES = (*CLIENT_TYPES, "share", "end_share", "seen")


ServerMessage = Annotated[
    Union[Hello, Busy, Shared, Unshared, Presenter, Ended, Error, Started, Ack, Stats, Breaks,
          Ligament, Point, Profile, Stopped],
    Field(discriminator="type"),
]
SERVER_MESSAGE = TypeAdapter(ServerMessage)

__all__ = ["CLIENT_MESSAGE", "CLIENT_TYPES", "CONNECTION_TYPES", "Ended", "EndShare", "Presenter",
           "Unshared", "Seen", "Share", "Shared", "PROTOCOL_VERSION", "SERVER_MESSAGE", "Ack",
           "Breaks", "Busy", "ClientMessage", "Error", "FLAG_ARRESTED", "FLAG_PAUSED",
           "FRAME_HEADER", "FRAME_HEADER_SIZE", "FRAME_MAGIC", "Hello", "Ligament", "Pause", "Ping", "Point",
           "Profile", "QUANT_FLOAT32", "QUANT_UINT16", "Reset", "Resume", "STRAIN_BROKEN",
           "STRAIN_SCALE", "ServerMessage", "SetEps0", "SetView", "Speed", "Start", "Started",
           "Stats", "Step", "Stopped", "Viewport", "describe_error"]

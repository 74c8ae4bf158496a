"""The live explorer's engine side: one running lattice per client.

``session.py`` (the thread and its loop), ``controls.py`` (what each control
message does), ``work.py`` (compiled chunks, their events, the stop rules),
``output.py`` (frames, stats, tip profiles), ``segment.py`` (one eps0 held: its tip path, fit and V–G point),
``outbox.py`` (bounded messages to the client), ``messages.py`` (the protocol).
The web layer (``api/routes/live.py``) owns the socket and the slots.
"""

from .outbox import Outbox
from .session import LiveSession, warm_up
from .work import take_events

__all__ = ["LiveSession", "Outbox", "take_events", "warm_up"]

"""Running a websocket client's coroutine from a sync test, in any test order."""

from __future__ import annotations

import asyncio
import concurrent.futures


def run_async(coro):
    """``asyncio.run`` in a thread of its own: once the session's Chromium is up, Playwright's
    sync API keeps an event loop running in the main thread, where ``asyncio.run`` refuses."""
    with concurrent.futures.ThreadPoolExecutor(1) as pool:
        return pool.submit(asyncio.run, coro).result()

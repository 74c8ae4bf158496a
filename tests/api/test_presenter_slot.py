"""A teacher's own slot (real server, real clients): with one live slot kept for
presenters, pages opening the plain address take the others and then wait in line, while
a presenter's page (present=1) still starts at once."""

from __future__ import annotations

import json

import httpx
import pytest
import websockets

from asynchelpers import run_async
from crackscope.api.settings import Settings
from crackscope.api.testing import running_server
from test_share_ws import SMALL, VIEW, until

pytestmark = pytest.mark.timeout(120)


def test_students_cannot_take_the_presenters_slot(tmp_path):
    settings = Settings(max_live=2, presenter_slots=1, max_live_per_client=4,
                        db_path=tmp_path / "j.db")
    start = json.dumps({"type": "start", "params": SMALL, "viewport": VIEW})

    async def scenario(ws_url, http):
        async def page(query=""):
            ws = await websockets.connect(ws_url + query, max_size=1 << 24)
            await until(ws, lambda k, m: k == "hello")
            await ws.send(start)
            return ws

        student = await page()
        await until(student, lambda k, m: k == "started")
        second = await page()  # the last slot is the teacher's: this one waits in line
        busy = (await until(second, lambda k, m: k in ("busy", "started")))[-1]
        assert busy[0] == "busy" and busy[1]["position"] == 1, busy
        teacher = await page("?present=1")
        await until(teacher, lambda k, m: k == "started")
        assert httpx.get(f"{http}/api/health").json()["live"]["active"] == 2
        await student.close()  # a freed student's slot goes to the one in line
        await until(second, lambda k, m: k == "started")
        for ws in (second, teacher):
            await ws.close()

    with running_server(settings) as (url, app):
        run_async(scenario(url.replace("http://", "ws://") + "/ws/live", url))

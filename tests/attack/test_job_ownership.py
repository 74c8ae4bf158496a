"""Attack: one client cancels, requeues or reads other clients' jobs.

Real ``crackscope.api.server`` processes and real HTTP clients: victims are browsers (the
page's cookie) and CLI submissions (the token a POST returns); the attacker reads the
public list, resubmits what it finds, forges tokens and cancels everything it can name."""

from __future__ import annotations

import secrets

import httpx
import pytest
from attackhelpers import running, tiny_spec, wait_job

#: attack tests run apart from the default suite (pytest -m slow)
pytestmark = pytest.mark.slow

#: slow enough to stay unfinished while the attack runs (one worker: the rest queue)
SLOW = {"L": 40, "W": 400, "a0": 40}


def slow_spec(i: int) -> dict:
    return tiny_spec([0.13 + 0.001 * i], accuracy="precise", **SLOW)


def browser(url: str) -> httpx.Client:
    """A browser: it loads the page, which gives it its cookie."""
    c = httpx.Client(base_url=url, timeout=30)
    assert c.get("/").status_code == 200
    assert c.cookies.get("crackscope_client"), "the page set no owner cookie"
    return c


def attack(url: str, victims: list[tuple[str, dict]]) -> dict:
    """Everything an attacker without the victims' secrets can try; what it achieved."""
    evil = httpx.Client(base_url=url, timeout=30)
    listed = evil.get("/api/jobs", params={"limit": 200}).json()["items"]
    got = {"listed": len(listed), "specs_seen": sum("spec" in j for j in listed),
           "cancelled": 0, "same_job_on_resubmit": 0}
    claimed = {"X-Crackscope-Client": "attacker-0001"}  # an id of its own choosing
    for jid, spec in victims:
        r = evil.post("/api/jobs", json=spec, headers=claimed)  # the spec it read or guessed
        if r.status_code in (200, 201) and r.json()["id"] == jid:
            got["same_job_on_resubmit"] += 1
        for headers in (claimed, {}, {"X-Crackscope-Token": secrets.token_urlsafe(33)[:44]},
                        {"Cookie": f"crackscope_client={secrets.token_urlsafe(33)[:44]}"},
                        {"X-Crackscope-Client": "victim-browser-1"}):
            if evil.delete(f"/api/jobs/{jid}", headers=headers).status_code == 200:
                got["cancelled"] += 1
                break
    return got


def test_no_client_cancels_or_lists_another_clients_jobs(tmp_path):
    env = {"CRACKSCOPE_WORKERS": "1", "CRACKSCOPE_MAX_JOBS_PER_CLIENT": "8",
           # every browser here is on 127.0.0.1: its address's caps are not what is tested
           "CRACKSCOPE_MAX_JOBS_PER_ADDRESS": "64", "CRACKSCOPE_JOB_WRITES_BURST": "1000",
           "CRACKSCOPE_MAX_QUEUED_JOBS": "64"}
    with running(tmp_path, env) as srv:
        victims, owners = [], []
        for b in range(4):  # four browsers, two jobs each
            c = browser(srv.url)
            for k in range(2):
                spec = slow_spec(2 * b + k)
                r = c.post("/api/jobs", json=spec)
                assert r.status_code == 201, r.text
                assert "token" not in r.json()  # a browser's token stays in its cookie
                victims.append((r.json()["id"], spec))
                owners.append(c)
        cli = httpx.Client(base_url=srv.url, timeout=30)  # a CLI: no cookie jar use
        spec = slow_spec(9)
        r = cli.post("/api/jobs", json=spec)
        cli_job, cli_token = r.json()["id"], r.json().get("token")
        cli.cookies.clear()  # it keeps the token alone (as crackscope sweep --server does)
        victims.append((cli_job, spec))

        got = attack(srv.url, victims)
        print("attacker achieved:", got)
        assert got == {"listed": 0, "specs_seen": 0, "cancelled": 0,
                       "same_job_on_resubmit": 0}
        for jid, _ in victims:
            assert httpx.get(f"{srv.url}/api/jobs/{jid}").json()["status"] in ("queued",
                                                                               "running")
        # each owner sees its own jobs, may cancel them; a cancelled job is not requeued
        # by another client's resubmission
        mine = owners[0].get("/api/jobs").json()
        assert mine["total"] == 2 and all(j["mine"] for j in mine["items"])
        jid, spec = victims[0]
        assert owners[0].delete(f"/api/jobs/{jid}").status_code == 200
        again = httpx.post(f"{srv.url}/api/jobs", json=spec)
        assert again.status_code == 201 and again.json()["id"] != jid, again.text
        assert owners[0].get(f"/api/jobs/{jid}").json()["status"] == "cancelled"
        # the CLI's token cancels its own job (and only it)
        assert cli.delete(f"/api/jobs/{cli_job}").status_code == 403
        r = cli.delete(f"/api/jobs/{cli_job}", headers={"X-Crackscope-Token": cli_token})
        assert r.status_code == 200 and r.json()["status"] == "cancelled"


def test_a_second_submitter_shares_the_points_not_the_job(tmp_path):
    with running(tmp_path, {"CRACKSCOPE_WORKERS": "1"}) as srv:
        alice, bob = browser(srv.url), browser(srv.url)
        spec = tiny_spec([0.2, 0.21])
        a = alice.post("/api/jobs", json=spec).json()
        b = bob.post("/api/jobs", json=spec).json()
        assert a["id"] != b["id"] and a["mine"] and b["mine"]
        assert bob.delete(f"/api/jobs/{a['id']}").status_code == 403
        # Bob cancelling his own view does not stop Alice's points
        assert bob.delete(f"/api/jobs/{b['id']}").status_code == 200
        done = wait_job(alice, a["id"], 120)
        assert done["status"] == "done"
        # Bob resubmits: his job is served from the shared points, nothing recomputed
        again = bob.post("/api/jobs", json=spec)
        assert again.status_code == 201 and again.json()["id"] == b["id"]
        done_b = wait_job(bob, b["id"], 60)
        assert done_b["status"] == "done"
        assert [p["computed_at"] for p in done_b["points"]] == \
            [p["computed_at"] for p in done["points"]]

"""Attack: parameters that made runs go on forever, or overflow into nonsense.

``eta = 1e-20`` used to run to the point timeout (the steady fit lost the time axis to
lstsq's cut-off); ``E = 1e308`` overflowed G and crashed the kernel.  Now every run has a
default budget of simulated time, and numbers the dtype cannot hold are refused naming the field."""

from __future__ import annotations

import json
import math
import subprocess
import time

import httpx
import pytest
from attackhelpers import PYTHON, REPO, TINY, running

from crackscope.params import RunParams
from crackscope.run import default_time_budget, run_point


def cli(*args, timeout=120):
    return subprocess.run([PYTHON, "-m", "crackscope.cli", *args], cwd=REPO,
                          capture_output=True, text=True, timeout=timeout,
                          env={"PYTHONPATH": str(REPO / "backend"), "PATH": "/usr/bin:/bin"})


def test_eta_1e_minus_20_ends_with_the_same_reduced_speed():
    ref = run_point(RunParams(**TINY, eps0=0.2), "standard")
    t0 = time.monotonic()
    r = run_point(RunParams(**TINY, eps0=0.2, eta=1e-20), "standard")
    assert time.monotonic() - t0 < 30
    assert r.stop_reason == "steady"
    assert r.V_over_V0 == pytest.approx(ref.V_over_V0, rel=1e-9)  # the exact eta symmetry


def test_a_run_that_cannot_settle_stops_at_the_default_budget():
    # a slow crack (just above the lower bound), so time runs out before the tip path does
    p = RunParams(**TINY, eps0=0.122, eta=1e-20)
    t0 = time.monotonic()
    r = run_point(p, "preview", until_steady=1e-12)  # a tolerance no fit reaches
    wall = time.monotonic() - t0
    assert r.stop_reason == "limit"
    budget = default_time_budget(p, windowed=True)
    assert budget <= r.sim_time < 1.01 * budget
    assert "default budget of simulated time" in r.message
    assert wall < 60


def test_cli_run_that_cannot_settle_ends_with_limit():
    r = cli("run", "--L", "20", "--W", "80", "--a0", "20", "--eta", "1e-20", "--eps0", "0.122",
            "--accuracy", "preview", "--until-steady", "1e-12", "--json")
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert out["stop_reason"] == "limit" and "default budget" in out["message"]


def test_cli_refuses_E_1e308():
    r = cli("run", "--E", "1e308", "--L", "20", "--W", "80", "--a0", "20")
    assert r.returncode == 2
    assert r.stderr.count("\n") == 1 and "E" in r.stderr


def test_rest_refuses_non_finite_and_overflow(tmp_path):
    with running(tmp_path) as srv:
        c = httpx.Client(base_url=srv.url, timeout=30)
        spec = {"base": {**TINY, "E": 1e6, "eta": 1e-30}, "param": "eps0", "values": [0.2],
                "accuracy": "preview"}
        r = c.post("/api/jobs", json=spec)
        assert r.status_code == 422
        d = r.json()["detail"][0]
        assert d["loc"][:3] == ["body", "base", "eta"] or d["loc"][:2] == ["body", "base"]
        # NaN and Infinity are not JSON, but Python clients send them: 422 naming the field
        for word in ("NaN", "Infinity", "-Infinity"):
            body = ('{"base": {"L": 20, "W": 80, "a0": 20, "eta": %s}, "param": "eps0", '
                    '"values": [0.2], "accuracy": "preview"}' % word)
            r = c.post("/api/jobs", content=body, headers={"content-type": "application/json"})
            assert r.status_code == 422, r.text
            d = r.json()["detail"][0]
            assert d["loc"] == ["body", "base", "eta"] and "finite" in d["msg"]
        assert c.get("/api/health").status_code == 200  # the connection survived
        assert math.isfinite(c.get("/api/health").json()["frame_rate"])

"""Fuzz /api/jobs from the app's own OpenAPI schema (schemathesis): never a 5xx.

The app is the real one with its lifespan (JobService, local pool, SQLite file), under
tight limits so that whatever the fuzzer submits stays cheap: lattices of at most 2000
beads, 3 points per job, 2 queued jobs, 10 s per point.
"""

from __future__ import annotations

import os

import pytest
import schemathesis
from fastapi.testclient import TestClient
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from crackscope.api.app import create_app
from crackscope.settings import Settings, get_settings

pytestmark = pytest.mark.timeout(180)

LIMITS = {"CRACKSCOPE_MAX_BEADS": "2000", "CRACKSCOPE_MAX_POINTS_PER_JOB": "3",
          "CRACKSCOPE_MAX_QUEUED_JOBS": "2", "CRACKSCOPE_POINT_TIMEOUT_S": "10",
          "CRACKSCOPE_WORKERS": "1"}


#: the app object: its routes give the schema now, its lifespan runs in the fixture below
APP = create_app(Settings(db_path=os.path.join(os.environ.get("TMPDIR", "/tmp"),
                                              f"crackscope-fuzz-{os.getpid()}.db"),
                          warmup=False, max_points_per_job=3, max_queued_jobs=2,
                          point_timeout_s=10, workers=1))
schema = schemathesis.openapi.from_asgi("/openapi.json", APP).include(path_regex="^/api/jobs")


SEEN: dict = {}  # (method, status) -> count, printed at the end (pytest -s)


@pytest.fixture(scope="module", autouse=True)
def live_app(tmp_path_factory):
    """Run APP's lifespan (the JobService) on a fresh SQLite file under the tight limits."""
    saved = {k: os.environ.get(k) for k in LIMITS}
    os.environ.update(LIMITS)
    get_settings.cache_clear()  # the process's settings are read once from the environment
    APP.state.settings = APP.state.settings.model_copy(
        update={"db_path": tmp_path_factory.mktemp("fuzz") / "jobs.db"})
    try:
        with TestClient(APP):
            yield APP
        print("\nfuzzed responses:", dict(sorted(SEEN.items())))
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v
        get_settings.cache_clear()


@schema.parametrize()
@settings(max_examples=25, deadline=None, suppress_health_check=list(HealthCheck))
def test_no_server_errors(case):
    response = case.call()
    SEEN[(case.method, response.status_code)] = SEEN.get((case.method, response.status_code), 0) + 1
    assert response.status_code < 500, (case.method, case.path, case.body,
                                        response.status_code, response.text[:500])


# Specs near the valid region (the schema-driven fuzzer mostly produces 422s): every
# answer is 200/201 (a job that then shows up), 422 naming a field of the body, or 429.
_source = st.one_of(
    st.fixed_dictionaries({"values": st.lists(st.sampled_from([0.05, 0.15, 0.2, 0.4, -1, 25]),
                                              min_size=1, max_size=4)}),
    st.fixed_dictionaries({"range": st.fixed_dictionaries(
        {"start": st.sampled_from([0.1, 0.2, 10, -1]), "stop": st.sampled_from([0.3, 0.5, 40]),
         "num": st.integers(0, 5)}, optional={"spacing": st.sampled_from(["linear", "log"])})}))
near_valid = st.builds(
    lambda base, param, accuracy, source: {"base": base, "param": param,
                                           "accuracy": accuracy, **source},
    st.fixed_dictionaries({
        "L": st.sampled_from([8, 10, 20, 20, 20.5, 4000]), "W": st.sampled_from([40, 80, 80, 10]),
        "a0": st.sampled_from([10, 20, 20, 100])}, optional={"d": st.sampled_from([1, 0.5, 2]),
        "E": st.floats(0.5, 200), "eta": st.floats(0.5, 200), "eps_c": st.floats(0.1, 1)}),
    st.sampled_from(["eps0", "eps0", "eps0", "E", "eta", "eps_c", "a0", "L", "W", "d"]),
    st.sampled_from(["preview", "preview", "standard", "precise", "nope"]),
    _source)


@given(spec=near_valid)
@settings(max_examples=40, deadline=None, suppress_health_check=list(HealthCheck))
def test_near_valid_specs(spec):
    # schemathesis' ASGI transport runs APP's lifespan around each of its calls, so this
    # test runs it too (a JobService on the same SQLite file, as after a restart)
    with TestClient(APP) as client:
        r = client.post("/api/jobs", json=spec)
        key = ("POST near-valid", r.status_code)
        SEEN[key] = SEEN.get(key, 0) + 1
        assert r.status_code in (200, 201, 422, 429), (spec, r.status_code, r.text[:300])
        if r.status_code in (200, 201):
            jid = r.json()["id"]
            assert client.get(f"/api/jobs/{jid}").status_code == 200
            assert client.get(f"/api/jobs/{jid}/results.csv").status_code == 200
            client.delete(f"/api/jobs/{jid}")  # keep the fuzz cheap
        elif r.status_code == 422:
            for d in r.json()["detail"]:
                assert d["loc"][0] == "body", d

"""A real Dask scheduler and worker (the ``dask`` CLI, separate process groups, loopback):
the same sweep gives the same numbers as the local pool; cancel reaches a Dask task."""

from __future__ import annotations

import time

import pytest
from fastapi.testclient import TestClient

from crackscope.api.app import create_app
from crackscope.api.settings import Settings
from crackscope.sweeps.executors import DaskExecutor, LocalPoolExecutor
from crackscope.sweeps.jobs import JobRunner
from crackscope.sweeps.spec import SweepSpec
from crackscope.sweeps.store import Store

from jobhelpers import VENV_BIN, free_port, start_group, stop_group, tiny_spec, wait_job

pytestmark = pytest.mark.timeout(180)

SPEC = tiny_spec([0.15, 0.18, 0.2], accuracy="standard", L=20, W=160, a0=20)
LONG = {"base": {"L": 100, "W": 800, "a0": 100}, "param": "eps0", "values": [0.06],  # slow
        "accuracy": "precise"}


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    logs = tmp_path_factory.mktemp("dask")
    port = free_port()
    address = f"tcp://127.0.0.1:{port}"
    dask = str(VENV_BIN / "dask")
    sched = start_group([dask, "scheduler", "--host", "127.0.0.1", "--port", str(port),
                         "--no-dashboard"], log=logs / "scheduler.log")
    worker = None
    try:
        from distributed import Client

        t0 = time.monotonic()
        while True:  # the scheduler is up once a client connects
            try:
                Client(address, timeout=2).close()
                break
            except OSError:
                if time.monotonic() - t0 > 60 or sched.poll() is not None:
                    raise RuntimeError((logs / "scheduler.log").read_text()[-2000:])
                time.sleep(0.3)
        worker = start_group([dask, "worker", address, "--nworkers", "1", "--nthreads", "1",
                              "--no-dashboard", "--host", "127.0.0.1"],
                             log=logs / "worker.log")
        with Client(address, timeout=10) as c:
            c.wait_for_workers(1, timeout=90)
        yield address
    finally:
        if worker is not None:
            stop_group(worker)
        stop_group(sched)


def run_sweep(tmp_path, executor, name):
    st = Store(tmp_path / f"{name}.db")
    runner = JobRunner(st, executor)
    runner.start()
    try:
        t0 = time.perf_counter()
        job, _ = runner.submit(SweepSpec(**SPEC))
        done = runner.wait(job["id"], timeout=120)
        wall = time.perf_counter() - t0
        assert done["status"] == "done", done
        pts = st.job_points(job["id"])
        assert all(p["executor"] == executor.name and p["computations"] == 1 for p in pts)
        return [p["result"] for p in pts], wall
    finally:
        runner.stop()
        executor.close()
        st.close()


def test_same_numbers_as_the_local_pool(cluster, tmp_path):
    dask_ex = DaskExecutor(cluster)
    assert dask_ex.capacity == 1
    on_dask, t_dask = run_sweep(tmp_path, dask_ex, "dask")
    local, t_local = run_sweep(tmp_path, LocalPoolExecutor(1), "local")
    for a, b in zip(on_dask, local):
        for k in ("V", "V_err", "G_over_G0", "V_over_V0", "stop_reason", "steps",
                  "breaks_stretch", "breaks_shear", "sim_time"):
            assert a[k] == b[k], (k, a[k], b[k])
        assert a["stop_reason"] == "steady" and a["V"] > 0
    print(f"3-point sweep: dask {t_dask:.2f} s, local pool {t_local:.2f} s")


def test_app_on_dask_cancels_promptly(cluster, tmp_path):
    settings = Settings(db_path=tmp_path / "app.db", warmup=False, dask_address=cluster)
    with TestClient(create_app(settings)) as c:
        assert c.app.state.jobs.executor.name == "dask"
        r = c.post("/api/jobs", json=LONG)
        assert r.status_code == 201
        jid = r.json()["id"]
        wait_job(c, jid, timeout=60, until=lambda j: j["progress"]["running"] == 1)
        time.sleep(1.5)  # the task is computing on the worker
        t0 = time.monotonic()
        assert c.delete(f"/api/jobs/{jid}").json()["status"] == "cancelled"
        stopped = wait_job(c, jid, timeout=15, until=lambda j: j["progress"]["running"] == 0)
        latency = time.monotonic() - t0
        assert latency < 5.0 and stopped["status"] == "cancelled"
        # the worker is free again: a short job runs straight away
        r = c.post("/api/jobs", json=tiny_spec([0.2]))
        assert wait_job(c, r.json()["id"], timeout=30)["status"] == "done"
        print(f"dask cancel latency {latency:.2f} s")

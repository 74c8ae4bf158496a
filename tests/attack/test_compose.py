"""docker/compose.yaml, checked without a container engine: each service's command is
started as a plain process on loopback with the environment the file gives it (service
names resolve to 127.0.0.1, ports are moved to free ones), and a sweep submitted to the
web app runs on the Dask workers."""

from __future__ import annotations

import re
import time

import httpx
import pytest
import yaml
from attackhelpers import (PYTHON, REPO, VENV_BIN, free_port, start_group, stop_group,
                           tiny_spec, wait_http, wait_job)

COMPOSE = REPO / "docker" / "compose.yaml"


def load() -> dict:
    return yaml.safe_load(COMPOSE.read_text())


def test_compose_publishes_only_loopback_and_no_dashboard():
    services = load()["services"]
    for name, svc in services.items():
        for port in svc.get("ports", []):
            host = str(port).rsplit(":", 2)[0]
            assert host == "${CRACKSCOPE_BIND:-127.0.0.1}", f"{name} publishes {port}"
        assert "--dashboard-address" not in svc["command"]
    assert "ports" not in services["scheduler"]
    assert "--no-dashboard" in services["scheduler"]["command"]
    assert all("--no-dashboard" in s["command"] for n, s in services.items()
               if n.startswith("worker"))


def _localise(value: str, names, ports: dict) -> str:
    """A value of the compose file as it reads on loopback."""
    for name in names:
        value = re.sub(rf"\b{name}:", "127.0.0.1:", value)
    for old, new in ports.items():
        value = re.sub(rf"(?<=[:=]){old}\b|^{old}$", str(new), value)
    return value.replace("0.0.0.0", "127.0.0.1")


def _argv(command: list[str]) -> list[str]:
    exe = {"crackscope": [PYTHON, "-m", "crackscope.cli"], "dask": [str(VENV_BIN / "dask")]}
    return [*exe[command[0]], *command[1:]]


@pytest.mark.slow
@pytest.mark.timeout(300)
def test_compose_services_run_a_sweep_on_loopback(tmp_path):
    services = load()["services"]
    names = list(services)
    sched_port = services["scheduler"]["command"][services["scheduler"]["command"]
                                                   .index("--port") + 1]
    web_port = services["web"]["environment"]["CRACKSCOPE_PORT"]
    ports = {sched_port: free_port(), web_port: free_port()}
    procs = []
    try:
        for name in ["scheduler", *[n for n in names if n.startswith("worker")], "web"]:
            svc = services[name]
            env = {k: _localise(str(v), names, ports)
                   for k, v in (svc.get("environment") or {}).items()}
            if "CRACKSCOPE_DB_PATH" in env:  # the volume, here a temporary folder
                env["CRACKSCOPE_DB_PATH"] = str(tmp_path / "data" / "crackscope.db")
            env["PYTHONPATH"] = str(REPO / "backend")
            argv = _argv([_localise(a, names, ports) for a in svc["command"]])
            procs.append(start_group(argv, env, tmp_path / f"{name}.log"))
            if name == "scheduler":
                time.sleep(2.0)
        url = f"http://127.0.0.1:{ports[web_port]}"
        wait_http(url + "/api/health", procs[-1], 120)
        c = httpx.Client(base_url=url, timeout=30)
        health = c.get("/api/health").json()
        assert health["jobs_service"]["state"] == "running", health
        job = c.post("/api/jobs", json=tiny_spec([0.18, 0.2])).json()
        done = wait_job(c, job["id"], 180)
        assert done["status"] == "done"
        assert all(p["result"]["stop_reason"] == "steady" for p in done["points"])
        from crackscope.sweeps.store import Store

        store = Store(tmp_path / "data" / "crackscope.db")
        executors = {store.point(p["key"])["executor"] for p in done["points"]}
        store.close()
        assert executors == {"dask"}
    finally:
        for p in reversed(procs):
            stop_group(p)

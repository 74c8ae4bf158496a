"""GET /api/steady/curve: the exact steady V-G curve at one L/d, as the explorer draws it.
Physics: it starts at the solver's V -> 0 limit (the lower bound, near 2.4 d/L), G/G0
rises with V and tends to 1; at V/V0 = 1 it agrees with a direct solve at that G; bad
input is a 422 naming the field."""

from __future__ import annotations

import math

import pytest
from fastapi.testclient import TestClient

from crackscope.api.app import create_app
from crackscope.api.settings import Settings
from crackscope.steady import steady_for_G

pytestmark = pytest.mark.timeout(120)


@pytest.fixture(scope="module")
def client(tmp_path_factory):
    app = create_app(Settings(warmup=False, db_path=tmp_path_factory.mktemp("c") / "j.db"))
    with TestClient(app) as c:
        yield c


def test_the_curve_spans_the_bounds_and_agrees_with_the_solver(client):
    c = client.get("/api/steady/curve", params={"L_over_d": 40}).json()
    G, V = c["G_over_G0"], c["V_over_V0"]
    assert c["L_over_d"] == 40 and len(G) == len(V) >= 10
    assert abs(c["lower_bound"] - 2.4 / 40) < 0.05 * 2.4 / 40  # k1 -> 2.41 as d/L -> 0
    assert all(b > a for a, b in zip(G, G[1:])) and all(b > a for a, b in zip(V, V[1:]))
    assert c["lower_bound"] < G[0] < 1.1 * c["lower_bound"] and 0.99 < G[-1] < 1.0
    # a point of the curve is the steady crack of its G (the root found the other way)
    i = min(range(len(V)), key=lambda j: abs(math.log(V[j])))
    r = steady_for_G(40, G[i])
    assert r.V_over_V0 == pytest.approx(V[i], rel=1e-6)


def test_bad_l_over_d_is_refused_naming_the_field(client):
    for bad in ("3", "x", "100000"):
        r = client.get("/api/steady/curve", params={"L_over_d": bad})
        assert r.status_code == 422 and "L_over_d" in r.text, (bad, r.text)

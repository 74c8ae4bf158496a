"""SweepSpec: expansion, spacing, identity keys, and errors that name the field."""

from __future__ import annotations

import math

import pytest
from pydantic import ValidationError

from crackscope import __version__
from crackscope.sweeps.spec import (SpecError, SweepRange, SweepSpec, job_id, parse_range,
                                    point_key)

from jobhelpers import TINY


def test_range_linear_and_log():
    r = SweepRange(start=0.05, stop=0.34, num=12)
    v = r.values()
    assert len(v) == 12 and v[0] == 0.05 and v[-1] == 0.34
    assert all(b > a for a, b in zip(v, v[1:]))
    lg = SweepRange(start=0.01, stop=1.0, num=3, spacing="log").values()
    assert lg == [0.01, 0.1, 1.0]
    assert SweepRange(start=0.2, stop=0.3, num=1).values() == [0.2]


def test_range_values_are_clean_decimals():
    # 0.1 from a range is the same point (same key) as 0.1 typed in a list
    v = SweepRange(start=0.05, stop=0.2, num=4).values()
    assert v == [0.05, 0.1, 0.15, 0.2]
    a = SweepSpec(base=TINY, range={"start": 0.05, "stop": 0.2, "num": 4})
    b = SweepSpec(base=TINY, values=[0.05, 0.1, 0.15, 0.2])
    ka = [point_key(p, a.accuracy) for p in a.points()]
    kb = [point_key(p, b.accuracy) for p in b.points()]
    assert ka == kb and job_id(ka) == job_id(kb)


def test_points_carry_base_and_swept_value():
    s = SweepSpec(base={**TINY, "E": 50}, param="eta", values=[40, 80], accuracy="preview")
    pts = s.points()
    assert [p.eta for p in pts] == [40, 80]
    assert all(p.E == 50 and p.L == 20 for p in pts)


def test_key_depends_on_params_accuracy_and_version():
    p = SweepSpec(base=TINY, values=[0.2]).points()[0]
    k = point_key(p, "preview")
    assert k == point_key(p, "preview", __version__)
    assert k != point_key(p, "standard")
    assert k != point_key(p, "preview", __version__ + "+1")
    assert k != point_key(p.with_(eps0=0.21), "preview")
    assert len(k) == 64


@pytest.mark.parametrize("body, field", [
    ({"values": [0.1], "range": {"start": 0.1, "stop": 0.2, "num": 2}}, None),
    ({}, None),
    ({"values": []}, "values"),
    ({"values": [0.1, -1]}, "values"),
    ({"values": [float("nan")]}, "values"),
    ({"values": [0.1], "param": "nope"}, "param"),
    ({"values": [0.1], "accuracy": "fast"}, "accuracy"),
    ({"range": {"start": 0.1, "stop": 0.2, "num": 0}}, "range"),
    ({"range": {"start": 0.1, "stop": 0.2, "num": 2, "spacing": "cubic"}}, "range"),
    ({"values": [0.1], "base": {"W": 1e300}}, "base"),
    ({"values": [0.1], "base": {"L": 0}}, "base"),
    ({"values": [0.1], "base": {"bogus": 1}}, "base"),
    ({"values": [0.1], "extra": 1}, "extra"),
])
def test_bad_specs_name_the_field(body, field):
    with pytest.raises(ValidationError) as ei:
        SweepSpec(**body)
    locs = [e["loc"] for e in ei.value.errors()]
    if field is not None:
        assert any(loc and loc[0] == field for loc in locs), locs


@pytest.mark.parametrize("body, loc", [
    ({"values": [0.1], "base": {"L": 20.5}}, ("base",)),
    ({"values": [0.1], "base": {"a0": 2000}}, ("base",)),
    ({"values": [0.1, 0.2], "base": {"L": 20, "W": 80, "a0": 20.5}}, ("base",)),
    ({"values": [1, 0.3], "base": {"L": 20, "W": 80, "a0": 20}, "param": "d"}, ("values", 1)),
    ({"values": [20.5], "base": {"L": 20, "W": 80}, "param": "a0"}, ("values", 0)),
    ({"values": [200], "base": {"L": 20, "W": 80}, "param": "a0"}, ("values", 0)),
])
def test_points_name_base_or_values(body, loc):
    with pytest.raises(SpecError) as ei:
        SweepSpec(**body).points()
    assert ei.value.loc == loc, ei.value.msg


def test_swept_field_of_the_base_is_not_checked_alone():
    # the default a0 = 400 does not fit W = 80, but every swept a0 does
    s = SweepSpec(base={"L": 20, "W": 80}, param="a0", values=[10, 20])
    assert [p.a0 for p in s.points()] == [10, 20]


def test_points_that_cannot_run_name_the_value():
    s = SweepSpec(base=TINY, param="a0", values=[10, 10.5])
    with pytest.raises(SpecError) as ei:
        s.points()
    assert ei.value.loc == ("values", 1)
    assert "a0/d must be a whole number" in ei.value.msg
    r = SweepSpec(base=TINY, param="W", range={"start": 10, "stop": 100, "num": 3})
    with pytest.raises(SpecError) as ei:
        r.points()  # W=10 < a0=20
    assert ei.value.loc == ("range",)


def test_limit_on_points_per_job():
    s = SweepSpec(base=TINY, range={"start": 0.1, "stop": 0.3, "num": 30})
    assert len(s.check(30)) == 30
    with pytest.raises(SpecError) as ei:
        s.check(29)
    assert ei.value.loc == ("range", "num")


def test_lattice_size_limit(monkeypatch):
    from crackscope.settings import get_settings

    monkeypatch.setenv("CRACKSCOPE_MAX_BEADS", "1000")
    get_settings.cache_clear()
    try:
        with pytest.raises(SpecError) as ei:
            SweepSpec(base={"L": 100, "W": 400, "a0": 100}, values=[0.2]).points()
    finally:
        monkeypatch.undo()
        get_settings.cache_clear()
    assert "exceeds the limit" in ei.value.msg and ei.value.loc == ("base",)


def test_parse_range():
    r = parse_range("0.05:0.34:12")
    assert (r.start, r.stop, r.num, r.spacing) == (0.05, 0.34, 12, "linear")
    assert parse_range("0.01:1:3", log=True).spacing == "log"
    for bad in ("0.1:0.2", "a:b:c", "0.1:0.2:2.5", "0.1:0.2:0"):
        with pytest.raises(ValueError):
            parse_range(bad)


def test_json_schema_is_finite():
    sch = SweepSpec.model_json_schema()
    assert "range" in sch["properties"] and "base" in sch["properties"]
    assert math.isfinite(sch["$defs"]["BaseParams"]["properties"]["L"]["maximum"])


def test_a_named_scene_gives_the_base_and_the_accuracy():
    spec = SweepSpec(scene="mid-regime", base={"L": 40, "W": 200, "a0": 40}, values=[0.1, 0.2])
    pts = spec.points()
    assert spec.accuracy == "standard"  # the scene's
    assert [p.eps0 for p in pts] == [0.1, 0.2] and pts[0].L == 40 and pts[0].E == 100


@pytest.mark.parametrize("scene, words", [("no-such-scene", "no scene preset"),
                                          ("inertia-demo", "effects")])
def test_a_scene_that_cannot_run_as_a_job_names_the_field(scene, words):
    with pytest.raises(SpecError) as info:
        SweepSpec(scene=scene, values=[0.1]).points()
    assert info.value.loc == ("scene",) and words in info.value.msg


def test_a_start_other_than_the_preset_s_is_a_point_of_its_own():
    from crackscope.sweeps.spec import point_params

    plain = SweepSpec(base=TINY, values=[0.2], accuracy="quick")
    same = SweepSpec(base=TINY, values=[0.2], accuracy="quick", start="steady")
    paper = SweepSpec(base=TINY, values=[0.2], accuracy="quick", start="homogeneous")
    p = plain.points()[0]
    assert plain.point_start() is same.point_start() is None  # the preset's own start
    assert paper.point_start() == "homogeneous"
    assert point_key(p, "quick", start=None) != point_key(p, "quick", start="homogeneous")
    assert point_params(p, "homogeneous") == {**p.model_dump(), "start": "homogeneous"}
    with pytest.raises(ValidationError, match="start"):
        SweepSpec(base=TINY, values=[0.2], start="cold")


def test_a_job_runs_its_points_from_the_start_it_names(tmp_path):
    """Through the store, the runner and a real worker process."""
    from crackscope.sweeps.executors import LocalPoolExecutor
    from crackscope.sweeps.jobs import JobRunner
    from crackscope.sweeps.store import Store

    store, pool = Store(str(tmp_path / "jobs.db")), LocalPoolExecutor(1)
    runner = JobRunner(store, pool)
    runner.start()
    try:
        starts = {}
        for start in ("homogeneous", None):
            spec = SweepSpec(base=TINY, values=[0.25], accuracy="preview", start=start)
            job, _ = runner.submit(spec)
            assert runner.wait(job["id"], timeout=120)["status"] == "done"
            (pt,) = store.job_points(job["id"])
            starts[start] = (pt["result"]["start"], pt["params"].get("start"))
    finally:
        runner.stop()
        pool.close()
        store.close()
    assert starts == {"homogeneous": ("homogeneous", "homogeneous"), None: ("steady", None)}

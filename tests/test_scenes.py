"""Scenes: data in, (RunParams, Effects, Accuracy) out; presets are pure data."""

import json
import math

import pytest
import yaml
from pydantic import ValidationError

from crackscope.accuracy import Accuracy
from crackscope.params import RunParams
from crackscope.run import run_point
from crackscope.scene import (Scene, all_presets, load_preset, load_scene, preset_names,
                              scene_to_run)
from crackscope.stepper import Effects

PRESETS = {"slow-parabolic", "mid-regime", "fast-sharp", "arrest", "upper-bound",
           "inertia-demo"}

SMALL = dict(L=10, W=100, a0=20)

#: a run that propagated: to the far edge, or to a settled speed fit
RAN = {"completed", "steady"}


def test_presets_exist_and_load():
    assert PRESETS <= set(preset_names())
    for name, scene in all_presets().items():
        assert scene.name == name and scene.title and scene.description
        p, eff, acc = scene_to_run(scene)
        assert isinstance(p, RunParams) and isinstance(eff, Effects)
        assert isinstance(acc, Accuracy)


def test_preset_loads():
    eps = {n: load_preset(n).params.eps0 for n in PRESETS}
    assert eps["slow-parabolic"] == 0.07
    assert eps["mid-regime"] == 0.2
    assert eps["fast-sharp"] == 0.345
    assert eps["upper-bound"] == 0.349
    arrest = load_preset("arrest").params
    assert arrest.G_over_G0 == pytest.approx(1.5 * arrest.d / arrest.L, rel=1e-12)
    demo = load_scene("inertia-demo")
    assert scene_to_run(demo)[1].mass > 0


def test_everything_optional_is_off_by_default():
    p, eff, acc = scene_to_run(Scene())
    assert eff == Effects()  # paper's breaking, no mass, no disorder, no energy
    assert p == RunParams() and acc.name == "standard"
    s = Scene()
    assert not s.outputs.energy_budget


def test_effect_mapping():
    s = Scene.model_validate(dict(
        effects=dict(shear_breaks=False, inertia=dict(mass=2.0),
                     disorder=dict(width=0.1, seed=4)),
        outputs=dict(energy_budget=True), accuracy="precise", dt_frac=0.25))
    p, eff, acc = scene_to_run(s)
    assert eff == Effects(all_bonds=False, shear_breaks=False, mass=2.0,
                          disorder_width=0.1, disorder_seed=4, energy=True)
    assert acc.name == "precise" and acc.dt_frac == 0.25


def test_json_and_yaml_files(tmp_path):
    data = dict(name="my-scene", params=dict(SMALL, eps0=0.2),
                effects=dict(inertia=dict(mass=1.0)),
                outputs=dict(energy_budget=True))
    (tmp_path / "a.json").write_text(json.dumps(data))
    (tmp_path / "a.yaml").write_text(yaml.safe_dump(data))
    a = Scene.from_file(tmp_path / "a.json")
    b = load_scene(tmp_path / "a.yaml")
    assert a == b and a.outputs.energy_budget
    assert Scene.model_validate_json(a.to_json()) == a
    with pytest.raises(ValueError):
        Scene.from_file(tmp_path / "a.txt")


def test_load_as_G_over_G0_round_trips():
    s = Scene.model_validate(dict(params=SMALL, G_over_G0=0.25))
    assert s.params.eps0 == pytest.approx(0.35 * 0.5, rel=1e-15)
    assert Scene.model_validate_json(s.to_json()) == s
    t = Scene.model_validate(dict(params=SMALL, G_over_G0_per_d_over_L=3.0))
    assert t.params.G_over_G0 == pytest.approx(0.3, rel=1e-12)
    assert s.with_(params=dict(SMALL, eps0=0.1)).params.eps0 == 0.1


@pytest.mark.parametrize("bad", [
    dict(effects=dict(disorder=dict(width=1.0))),
    dict(effects=dict(inertia=dict(mass=-1.0))),
    dict(effects=dict(inertia=dict(mass=math.inf))),
    dict(effects=dict(gravity=True)),
    dict(accuracy="exact"),
    dict(params=dict(SMALL, eps0=0.2), G_over_G0=0.5),
    dict(G_over_G0=0.1, G_over_G0_per_d_over_L=2.0),
    dict(name="Bad Name"),
    dict(outputs=dict(frames=dict(rate=0))),
])
def test_invalid_scenes_rejected(bad):
    with pytest.raises(ValidationError):
        Scene.model_validate(bad)


def test_unknown_preset():
    with pytest.raises(ValueError, match="no scene preset"):
        load_scene("no-such-scene")


def test_scene_runs_the_plain_engine_exactly():
    """All optional effects off: the scene's run is the plain run, bit for bit."""
    s = Scene.model_validate(dict(params=dict(SMALL, eps0=0.2)))
    p, eff, acc = scene_to_run(s)
    a = run_point(p, acc, effects=eff, full_strip=True)
    b = run_point(RunParams(**SMALL, eps0=0.2), "standard", full_strip=True)
    assert a.V == b.V and a.steps == b.steps and a.stop_reason in RAN


def test_presets_run_on_a_small_strip():
    """Each preset's physics on a small strip: the arrest preset arrests, the others run."""
    for name, scene in all_presets().items():
        params = scene.params.model_dump() | dict(L=20, W=160, a0=40)
        if name == "arrest":
            small = Scene.model_validate(dict(params={k: v for k, v in params.items()
                                                      if k != "eps0"},
                                              G_over_G0_per_d_over_L=1.5))
        elif name == "slow-parabolic":
            continue  # G/G0 = 0.04 is below the bound of a small strip; see slow test
        else:
            small = scene.with_(params=params)
        p, eff, acc = scene_to_run(small)
        r = run_point(p, acc, effects=eff, full_strip=True)
        want = {"arrested"} if name == "arrest" else RAN
        assert r.stop_reason in want, (name, r.stop_reason)


@pytest.mark.slow
def test_slow_parabolic_preset_propagates():
    scene = load_preset("slow-parabolic")
    params = scene.params.model_dump() | dict(L=100, W=500, a0=100)
    p, eff, acc = scene_to_run(scene.with_(params=params))
    r = run_point(p, acc, effects=eff, full_strip=True)
    assert r.stop_reason in RAN and r.V > 0

"""Scenes: what is simulated (parameters, effects) and what is observed (outputs).

A scene is plain data (JSON or YAML); the engine composes just what it asks
for.  Every optional effect is off unless the scene switches it on, and an
effect that is off costs nothing: the compiled loop branches it away (see
``benchmarks/bench_scene_overhead.py``).  The named presets of the explorer
are scenes stored as pure data in ``crackscope/scenes/*.json``.

``scene_to_run(scene) -> (RunParams, Effects, Accuracy)`` is the one bridge to
the engine; the web explorer and the sweep jobs call it::

    p, effects, acc = scene_to_run(load_scene("mid-regime"))
    result = run_point(p, acc, effects=effects)
"""

from __future__ import annotations

import json
import math
from importlib import resources
from pathlib import Path
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

from .accuracy import PRESETS, Accuracy, AccuracyName, get_accuracy
from .params import RunParams
from .stepper import Effects

_FROZEN = ConfigDict(frozen=True, extra="forbid")


class Inertia(BaseModel):
    """Bead mass m: ``m u'' + eta u' = k lap u`` (integrated stably for any m)."""

    model_config = _FROZEN
    mass: float = Field(0.0, ge=0, allow_inf_nan=False, description="bead mass m; 0 is off")


class Disorder(BaseModel):
    """Per-bond thresholds eps_c (1 + width U), U uniform in [-1, 1], seeded."""

    model_config = _FROZEN
    width: float = Field(0.0, ge=0, lt=1, description="relative half-width; 0 is off")
    seed: int = Field(0, ge=0)
    distribution: Literal["uniform"] = "uniform"


class SceneEffects(BaseModel):
    """The physics a scene switches on; every optional effect is off by default."""

    model_config = _FROZEN
    shear_breaks: bool = Field(
        True, description="every bond may break, shear bonds included (the paper); "
        "false: only the crack layer breaks")
    inertia: Inertia = Inertia()
    disorder: Disorder = Disorder()


class Outputs(BaseModel):
    """What is observed besides the V–G point."""

    model_config = _FROZEN
    energy_budget: bool = Field(False, description="track the energy budget U, K, D, B, W")


class Scene(BaseModel):
    """One scene: parameters, effects, outputs and accuracy.

    The load may be given as ``G_over_G0`` instead of ``params.eps0``
    (then ``eps0 = eps_c sqrt(G/G0)``), and with ``G_over_G0_per_d_over_L``
    as a multiple of ``d/L`` (the lower bound is 2.4 in these units).
    """

    model_config = _FROZEN
    name: str = Field("custom", pattern=r"^[a-z0-9][a-z0-9_-]*$", max_length=64)
    title: str = ""
    description: str = ""
    params: RunParams = RunParams()
    G_over_G0: float | None = Field(None, gt=0, le=1)
    G_over_G0_per_d_over_L: float | None = Field(None, gt=0)
    effects: SceneEffects = SceneEffects()
    outputs: Outputs = Outputs()
    accuracy: AccuracyName = "standard"
    dt_frac: float | None = Field(None, gt=0, le=1,
                                  description="override of the accuracy preset's step")

    @model_validator(mode="before")
    @classmethod
    def _load(cls, data):
        """Turn a load given as G/G0 into eps0 (before params are validated)."""
        if not isinstance(data, dict):
            return data
        g, gdl = data.get("G_over_G0"), data.get("G_over_G0_per_d_over_L")
        if g is None and gdl is None:
            return data
        if g is not None and gdl is not None:
            raise ValueError("give the load as G_over_G0 or G_over_G0_per_d_over_L, not both")
        params = data.get("params", {})
        if isinstance(params, RunParams):
            params = params.model_dump()
        params = dict(params)
        base = RunParams(**{k: v for k, v in params.items() if k != "eps0"})
        ratio = g if g is not None else gdl * base.d / base.L
        if not 0 < ratio <= 1:
            raise ValueError(f"G/G0 must be in (0, 1], got {ratio:g}")
        eps0 = base.eps_c * math.sqrt(ratio)
        # a dumped scene carries both; they must agree
        if "eps0" in params and not math.isclose(params["eps0"], eps0, rel_tol=1e-12):
            raise ValueError("give the load as params.eps0 or as G/G0, not both")
        params["eps0"] = eps0
        out = dict(data)
        out["params"] = params
        out.pop("G_over_G0", None)
        out.pop("G_over_G0_per_d_over_L", None)
        out["G_over_G0"] = g
        out["G_over_G0_per_d_over_L"] = gdl
        return out

    # -- conversion ------------------------------------------------------
    def engine_effects(self) -> Effects:
        e = self.effects
        return Effects(all_bonds=e.shear_breaks, shear_breaks=e.shear_breaks,
                       mass=e.inertia.mass, disorder_width=e.disorder.width,
                       disorder_seed=e.disorder.seed, energy=self.outputs.energy_budget)

    def engine_accuracy(self) -> Accuracy:
        acc = get_accuracy(self.accuracy)
        if self.dt_frac is not None:
            acc = acc.with_(dt_frac=self.dt_frac)
        return acc

    def with_(self, **changes) -> "Scene":
        """A copy with some top-level fields changed, validated again."""
        data = self.model_dump()
        for key in ("G_over_G0", "G_over_G0_per_d_over_L"):
            data.pop(key)
        data.update(changes)
        return Scene.model_validate(data)

    # -- files -----------------------------------------------------------
    @classmethod
    def from_file(cls, path: str | Path) -> "Scene":
        path = Path(path)
        suffix = path.suffix.lower()
        if suffix not in (".json", ".yaml", ".yml"):
            raise ValueError(f"a scene file is .json, .yaml or .yml, got {path.name}")
        text = path.read_text(encoding="utf-8")
        if suffix == ".json":
            data = json.loads(text)
        else:
            import yaml

            data = yaml.safe_load(text)
        if not isinstance(data, dict):
            raise ValueError(f"{path.name}: a scene is a mapping")
        return cls.model_validate(data)

    def to_json(self) -> str:
        return self.model_dump_json(indent=2, exclude_defaults=False)


def scene_to_run(scene: Scene) -> tuple[RunParams, Effects, Accuracy]:
    """What ``run_point`` (and a live Simulation) needs for this scene."""
    return scene.params, scene.engine_effects(), scene.engine_accuracy()


# -- named presets ---------------------------------------------------------

def _preset_dir():
    return resources.files("crackscope").joinpath("scenes")


def preset_names() -> list[str]:
    """Names of the stored presets, sorted."""
    return sorted(p.name[:-5] for p in _preset_dir().iterdir() if p.name.endswith(".json"))


def load_preset(name: str) -> Scene:
    """A named preset from ``crackscope/scenes/<name>.json``."""
    if name not in preset_names():
        raise ValueError(f"no scene preset {name!r}; presets: {', '.join(preset_names())}")
    data = json.loads(_preset_dir().joinpath(f"{name}.json").read_text(encoding="utf-8"))
    scene = Scene.model_validate(data)
    if scene.name != name:
        raise ValueError(f"preset file {name}.json names itself {scene.name!r}")
    return scene


def load_scene(ref: str | Path) -> Scene:
    """A scene by preset name, or from a .json/.yaml/.yml file."""
    ref_s = str(ref)
    if ref_s.lower().endswith((".json", ".yaml", ".yml")) or Path(ref_s).is_file():
        return Scene.from_file(ref_s)
    return load_preset(ref_s)


def check_preset_label(name: str, params: RunParams, field: str = "preset") -> None:
    """Raise ValueError, naming ``field``, unless ``params`` are the stored preset ``name``'s
    own and it switches on no effect (a run started by its parameters is then that preset)."""
    if name not in preset_names():
        raise ValueError(f"{field}: no scene preset {name!r}; presets: {', '.join(preset_names())}")
    preset = load_preset(name)
    if preset.effects != SceneEffects():
        raise ValueError(f"{field}: preset {name!r} switches on effects; start it by its scene")
    own = preset.params.model_dump()
    differ = [f"{k}={v:g} (the preset's {own[k]:g})" for k, v in params.model_dump().items()
              if not math.isclose(v, own[k], rel_tol=1e-9)]
    if differ:
        raise ValueError(f"{field}: these parameters are not preset {name!r}'s: {', '.join(differ)}")


def all_presets() -> dict[str, Scene]:
    return {name: load_preset(name) for name in preset_names()}


def preset_catalog() -> dict[str, dict]:
    """The presets as the explorer lists them (by load, G/G0): label, note, every
    RunParams field, and whether they switch on an optional effect."""
    presets = sorted(all_presets().values(), key=lambda s: s.params.G_over_G0)
    return {s.name: {"label": s.title, "note": s.description, "params": s.params.model_dump(),
                     "accuracy": s.accuracy, "effects": s.effects != SceneEffects()}
            for s in presets}


__all__ = ["Scene", "SceneEffects", "Inertia", "Disorder", "Outputs",
           "scene_to_run", "load_scene", "load_preset", "check_preset_label", "preset_names", "all_presets",
           "preset_catalog", "PRESETS"]

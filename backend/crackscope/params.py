"""Run parameters: the paper's defaults, derived units and validation.

Conventions follow docs/physics.md: square lattice of constant ``d``, height ``L``
(``n = L/d`` bond rows), width ``W`` (``W/d + 1`` columns), initial crack ``a0``.
"""

from __future__ import annotations

import math

from pydantic import (BaseModel, ConfigDict, Field, PrivateAttr, ValidationInfo, field_validator,
                      model_validator)

#: Largest lattice a run may ask for (beads) unless its caller gives another limit
#: (``RunParams.limited``; the server and the CLI give ``Settings.max_beads``).  Enough
#: for d = 0.25 at the paper's L = 200 and W = 1600 (6401 x 801 beads).
DEFAULT_MAX_BEADS = 6_000_000


def check_beads(beads: int, what: str, limit: int = DEFAULT_MAX_BEADS) -> None:
    """ValueError where ``beads`` (of ``what``) exceed ``limit``."""
    if beads > limit:
        raise ValueError(f"{what} of {beads} beads exceeds the limit of {limit} "
                         "(CRACKSCOPE_MAX_BEADS)")


def fewest_beads(p: "RunParams") -> int:
    """The fewest beads any run of ``p`` allocates: the narrowest preset's moving window
    (or the strip, where it is narrower).  What a run allocates is checked again before
    it starts (``footprint.check_memory``)."""
    from .accuracy import PRESETS  # the presets' windows; accuracy does not import params

    widths = [sum(a.window.columns(p)) for a in PRESETS.values() if a.window is not None]
    return min([p.columns, *widths]) * (p.n + 1)


#: Every parameter and every derived scale lies within this range, so that a run's sums
#: and products (and a float32 state) stay finite and normal; the model itself is
#: scale-free, so nothing physical is lost.
SCALE_RANGE = (1e-30, 1e30)
#: derived scale -> (its formula, the parameters it is made of)
DERIVED_SCALES = {
    "k": ("E·d", ("E", "d")),
    "tau": ("eta/E", ("eta", "E")),
    "V0": ("d·E/eta", ("d", "E", "eta")),
    "G": ("E·eps0²·L/2", ("E", "eps0", "L")),
    "G0": ("E·eps_c²·L/2", ("E", "eps_c", "L")),
    "relaxation_time": ("(L/d)²·eta/(E·d)", ("L", "d", "eta", "E")),
    "grip_displacement": ("eps0·L", ("eps0", "L")),
    "threshold": ("eps_c·d", ("eps_c", "d")),
}


def check_scale(v: float) -> float:
    """``v`` if it lies within SCALE_RANGE, else a ValueError saying so."""
    lo, hi = SCALE_RANGE
    if not math.isfinite(v):
        raise ValueError(f"Input should be a finite number, got {v:g}")
    if not lo <= v <= hi:
        raise ValueError(f"must be within {lo:g}..{hi:g}, got {v:g}")
    return v


def _check_scales(p: "RunParams") -> None:
    lo, hi = SCALE_RANGE
    for name, (formula, fields) in DERIVED_SCALES.items():
        v = getattr(p, name)
        if not lo <= v <= hi:
            worst = max(fields, key=lambda f: abs(math.log10(getattr(p, f))))
            raise ValueError(f"{worst}: makes {name} = {formula} = {v:.3g}, outside "
                             f"{lo:g}..{hi:g}")


def _whole(value: float, name: str) -> int:
    q = round(value)
    if q < 1 or abs(value - q) > 1e-9 * max(1.0, abs(value)):
        raise ValueError(f"{name} must be a whole number, got {value:g}")
    return int(q)


def _param(default: float, description: str):
    """A positive, finite parameter (within SCALE_RANGE: see ``_in_range``)."""
    return Field(default, gt=0, description=description)


class RunParams(BaseModel):
    """One lattice run.  Immutable; derived quantities are properties."""

    model_config = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=False)

    E: float = _param(100.0, "elastic modulus E = k/d")
    eta: float = _param(80.0, "bead viscosity")
    eps_c: float = _param(0.35, "critical bond strain")
    d: float = _param(1.0, "lattice constant")
    L: float = _param(200.0, "strip height")
    W: float = _param(1600.0, "strip width")
    a0: float = _param(400.0, "initial crack length")
    eps0: float = _param(0.2, "applied homogeneous strain")

    @field_validator("*")
    @classmethod
    def _in_range(cls, v: float) -> float:
        return check_scale(v)

    _max_beads: int = PrivateAttr(DEFAULT_MAX_BEADS)

    @classmethod
    def limited(cls, max_beads: int, **fields) -> "RunParams":
        """RunParams from ``fields``, refused beyond ``max_beads`` beads."""
        return cls.model_validate(fields, context={"max_beads": max_beads})

    @model_validator(mode="after")
    def _check_lattice(self, info: ValidationInfo) -> "RunParams":
        _check_scales(self)
        n = _whole(self.L / self.d, "L/d")
        w = _whole(self.W / self.d, "W/d")
        _whole(self.a0 / self.d, "a0/d")
        if n < 4:
            raise ValueError(f"L/d must be at least 4, got {n}")
        if not self.a0 < self.W:
            raise ValueError(f"a0 must be smaller than W, got a0={self.a0:g}, W={self.W:g}")
        limit = (info.context or {}).get("max_beads", DEFAULT_MAX_BEADS)
        fewest = fewest_beads(self)
        check_beads(fewest, "even the narrowest moving window" if fewest < (w + 1) * (n + 1)
                    else "lattice", limit)
        self._max_beads = limit
        return self

    # -- lattice counts -------------------------------------------------
    @property
    def n(self) -> int:
        """Number of bond rows, L/d (rows 0..n, grips at 0 and n)."""
        return round(self.L / self.d)

    @property
    def columns(self) -> int:
        """Number of bead columns, W/d + 1."""
        return round(self.W / self.d) + 1

    @property
    def beads(self) -> int:
        """Beads of the whole strip."""
        return self.columns * (self.n + 1)

    @property
    def crack_cols(self) -> int:
        """Number of crack-layer bonds cut initially, a0/d."""
        return round(self.a0 / self.d)

    @property
    def crack_row(self) -> int:
        """Row m below the crack layer (bonds between rows m and m+1)."""
        n = self.n
        return n // 2 - 1 if n % 2 == 0 else (n - 1) // 2

    # -- derived physical quantities ------------------------------------
    @property
    def k(self) -> float:
        return self.E * self.d

    @property
    def tau(self) -> float:
        return self.eta / self.E

    @property
    def V0(self) -> float:
        """The paper's velocity unit d/tau (= k/eta)."""
        return self.d / self.tau

    @property
    def G(self) -> float:
        return 0.5 * self.E * self.eps0**2 * self.L

    @property
    def G0(self) -> float:
        return 0.5 * self.E * self.eps_c**2 * self.L

    @property
    def G_over_G0(self) -> float:
        return (self.eps0 / self.eps_c) ** 2

    @property
    def lattice_speed(self) -> float:
        """The lattice's own speed unit d*k/eta."""
        return self.d * self.k / self.eta

    @property
    def relaxation_time(self) -> float:
        """(L/d)^2 eta/k: the strip's longest relaxation time scale."""
        return self.n**2 * self.eta / self.k

    @property
    def euler_dt_max(self) -> float:
        """Forward-Euler stability limit eta/(4k)."""
        return self.eta / (4.0 * self.k)

    @property
    def grip_displacement(self) -> float:
        """eps0·L: the largest displacement of a run."""
        return self.eps0 * self.L

    @property
    def threshold(self) -> float:
        """eps_c·d: the bond stretch at which a bond breaks."""
        return self.eps_c * self.d

    def with_(self, **changes) -> "RunParams":
        """A copy with some fields changed, validated again (it may be as large as this
        one, or as the default limit)."""
        return RunParams.limited(max(self.max_beads, self.beads),
                                 **{**self.model_dump(), **changes})

    @property
    def max_beads(self) -> int:
        """The most beads a run of these parameters may allocate (the limit they were
        validated against: ``limited``)."""
        return self._max_beads

    def lower_bound_G_over_G0(self, k1: float = 2.4) -> float:
        return k1 * self.d / self.L

    def describe(self) -> str:
        return (
            f"E={self.E:g} eta={self.eta:g} eps_c={self.eps_c:g} d={self.d:g} "
            f"L={self.L:g} W={self.W:g} a0={self.a0:g} eps0={self.eps0:g} "
            f"(G/G0={self.G_over_G0:.4g})"
        )


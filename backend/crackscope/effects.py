"""Which physics the compiled loop runs (``Effects``), and the largest step it allows."""

from __future__ import annotations

import math
from dataclasses import dataclass

from .params import RunParams


@dataclass(frozen=True)
class Effects:
    """Which physics the compiled loop runs."""

    all_bonds: bool = True        # every bond may break (else only the crack layer)
    shear_breaks: bool = True     # shear bonds may break (with all_bonds)
    mass: float = 0.0             # bead mass m (inertia when > 0)
    disorder_width: float = 0.0   # relative width of the threshold distribution
    disorder_seed: int = 0
    energy: bool = False          # keep the energy budget (dissipation, broken bonds)

    def __post_init__(self):
        if not (self.mass >= 0 and math.isfinite(self.mass)):
            raise ValueError(f"mass must be finite and >= 0, got {self.mass}")
        if not 0 <= self.disorder_width < 1:
            raise ValueError(f"disorder_width must be in [0, 1), got {self.disorder_width}")



def reduced_stable_step(p: RunParams, mass: float = 0.0) -> float:
    """Largest stable step in units of eta/k: 1/4 overdamped; with mass m the
    root of 8 s^2 - 2 s - 4 M = 0, M = m k/eta^2 (semi-implicit update: a mode
    of the lattice Laplacian with eigenvalue up to 8 is stable for
    8 k h^2 - 2 eta h - 4 m < 0, see kernels.py)."""
    if mass <= 0:
        return 0.25
    M = mass * p.k / p.eta**2
    return (1.0 + math.sqrt(1.0 + 32.0 * M)) / 8.0


def stable_dt(p: RunParams, mass: float = 0.0) -> float:
    """Largest stable step: eta/(4k) overdamped; with mass m the root of
    8k dt^2 - 2 eta dt - 4 m = 0 (semi-implicit update, see kernels.py)."""
    return reduced_stable_step(p, mass) * p.eta / p.k

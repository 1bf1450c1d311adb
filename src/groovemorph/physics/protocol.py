"""Boundary chemical potential on exposed faces: Eq. 6 with stages and a Fermi-Dirac switch.

A swell stage relaxes the boundary value toward the solvent, mu~ -> 0 (mu -> mu0):
    mu~(t) = 0 + (mu~_start - 0) exp(-(t - t_start)/t_d)                    (Eq. 6)
A deswell stage relaxes it back toward the as-made ("dry") value mu~_dry:
    mu~(t) = mu~_dry + (mu~_start - mu~_dry) exp(-(t - t_start)/t_d)
The paper smoothed the abrupt start of deswelling with a Fermi-Dirac function; here the
elapsed time of every stage after the first is the integral of the Fermi-Dirac function
f = 1/(1 + exp(-(t - t_s)/width)), i.e. E(t) = width * ln(1 + exp((t - t_s)/width)), and the
previous stage's law goes on beneath the new one:
    mu~_i(t) = target_i + (mu~_{i-1}(t) - target_i) exp(-E_i(t)/t_d)
so the boundary value is smooth (C-infinity) across the switch and its rate ramps up over a
few ``width``. Long after the switch, once the previous stage has settled (stages of many t_d,
as the paper's), this is Eq. 6 from the value the previous stage reached. (Before 0.8.4 the
previous value was frozen at t_s while E_i already grew: the rate jumped at t_s by the
previous stage's rate x 2^(-width/t_d), 57 % of it after a 30 s PDMS swell, ~1e-8 after 300 s.)
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from ..design.model import STAGE_KINDS, Protocol
from ..errors import GroovemorphError
from ..materials import Material
from .gel import as_made_potential


@dataclass(frozen=True)
class StageLaw:
    start: float      #: t_start [s]
    end: float        #: t_end [s]
    target: float     #: mu~ the stage relaxes to [MPa]
    t_d: float        #: time scale [s]
    kind: str


@dataclass(frozen=True)
class BoundaryPotential:
    """mu~_b(t) for a protocol; call it with a time in s, get MPa."""

    initial: float
    laws: tuple[StageLaw, ...]
    switch_width: tuple[float, ...]

    def _stage_value(self, i: int, t: float) -> float:
        law = self.laws[i]
        if i == 0:
            start_value, elapsed = self.initial, max(t - law.start, 0.0)
        else:   # the previous stage's law goes on beneath this one: no kink at the switch
            start_value = self._stage_value(i - 1, t)
            x = (t - law.start) / self.switch_width[i]
            # Fermi-Dirac smoothing: the elapsed time is the integral of 1/(1+exp(-x)) (softplus)
            elapsed = self.switch_width[i] * (x + math.log1p(math.exp(-x)) if x > 0 else math.log1p(math.exp(x)))
        return law.target + (start_value - law.target) * math.exp(-elapsed / law.t_d)

    def __call__(self, t: float) -> float:
        return self._stage_value(len(self.laws) - 1, t)

    @property
    def end_time(self) -> float:
        return self.laws[-1].end

    def stage_starts(self) -> list[float]:
        return [law.start for law in self.laws]


def boundary_potential(material: Material, protocol: Protocol) -> BoundaryPotential:
    """Build the boundary potential law of a protocol for a material (Eq. 6 per stage)."""
    dry = as_made_potential(material)
    laws, widths, t = [], [], 0.0
    for stage in protocol.stages:
        t_d = stage.t_d if stage.t_d is not None else material.t_d
        if stage.kind not in STAGE_KINDS:
            raise GroovemorphError(f"protocol stage kind {stage.kind!r}: swell or deswell")
        target = 0.0 if stage.kind == "swell" else dry
        laws.append(StageLaw(t, t + stage.duration, target, t_d, stage.kind))
        widths.append(protocol.switch_width if protocol.switch_width is not None else t_d / 8.0)
        t += stage.duration
    return BoundaryPotential(dry, tuple(laws), tuple(widths))

"""Groove parameters (w, g, d) within fabrication limits that give a target bending
curvature kappa_b at a target time (or at its peak), from the strip law.

One parameter is solved for, the others are chosen: by default the gap g (Eq. 2: kappa_b
falls as 1/(g + w), so g is the smooth, monotone knob) is solved, and w and d run over the
law's simulated values within the limits. Fix any of them (``width=``, ``gap=``, ``depth=``)
and the next free one in the order g, d, w is solved instead. Among the solutions the one
closest to a simulated strip (least interpolation) wins; ties go to the larger gap (fewer,
sturdier grooves).
"""
from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import brentq

from ..errors import GroovemorphError
from .limits import FabricationLimits
from .strip_law import StripLaw

_ORDER = ("gap", "depth", "width")


@dataclass(frozen=True)
class CurvatureSolution:
    """Groove ``width``, ``gap``, ``depth`` [mm] whose strip law value at ``time`` [s] is
    ``kappa`` [1/mm]: ``target`` to the rounding of the solved length (and of a peak time) to
    the limits' steps (inverse/limits.py; exactly, to the root tolerance, with steps 0).
    ``solved`` names the parameter solved for; ``at_peak``: time is the (predicted) time of
    the curvature peak."""

    width: float
    gap: float
    depth: float
    time: float
    kappa: float
    target: float
    solved: str
    at_peak: bool
    alternatives: tuple = field(default=(), compare=False)

    @property
    def period(self) -> float:
        """g + w [mm]."""
        return self.gap + self.width

    def to_dict(self) -> dict:
        return {"width_mm": self.width, "gap_mm": self.gap, "depth_mm": self.depth, "time_s": self.time,
                "at_peak": self.at_peak, "kappa_b_law_per_mm": self.kappa, "kappa_b_target_per_mm": self.target,
                "solved_for": self.solved, "alternatives": [dict(a) for a in self.alternatives]}


def _axis(law, name):
    return {"width": law.widths, "gap": law.gaps, "depth": law.depths}[name]


def _free_range(law, name, limits, h):
    axis = _axis(law, name)
    lo, hi = axis[0], axis[-1]
    if name == "width":
        lo = max(lo, limits.min_width)
    elif name == "gap":
        lo = max(lo, limits.min_gap)
    else:
        hi = min(hi, limits.max_depth(h))
    return lo, hi


def _candidates(law, name, limits, h):
    lo, hi = _free_range(law, name, limits, h)
    return [v for v in _axis(law, name) if lo - 1e-12 <= v <= hi + 1e-12]


class OutOfReach(GroovemorphError):
    """No groove within the limits gives the target curvature; ``reach`` = (lowest, highest)
    law curvature [1/mm] they give (None: none)."""

    def __init__(self, reach, message):
        super().__init__(message)
        self.reach = reach


def solve_curvature(law: StripLaw, target: float, time: float | None = None,
                    limits: FabricationLimits = FabricationLimits(), width: float | None = None,
                    gap: float | None = None, depth: float | None = None) -> CurvatureSolution:
    """(w, g, d) [mm] with law kappa_b = ``target`` [1/mm] at ``time`` [s] (None: at the
    peak of the history) within ``limits``; GroovemorphError if no such design exists in
    the law's range, saying which curvatures are reachable."""
    h = law.spec.thickness
    if not (math.isfinite(target) and target > 0):
        raise GroovemorphError(f"target curvature {target!r} 1/mm must be positive (grooves bend toward themselves)")
    if time is not None:
        if not (math.isfinite(time) and 0 < time <= law.t_max * (1 + 1e-12)):
            raise GroovemorphError(f"target time {time:g} s outside the strip law's (0, {law.t_max:g}] s "
                                   f"(run the strips longer: the law's swell stage, --law-end)")
    fixed = {"width": width, "gap": gap, "depth": depth}
    for name, v in fixed.items():
        if v is not None and not (math.isfinite(v) and v > 0):
            raise GroovemorphError(f"--{name} = {v!r} mm must be a positive length")
    chk = {k: (v if v is not None else {"width": limits.min_width, "gap": limits.min_gap, "depth": 0.0}[k])
           for k, v in fixed.items()}
    bad = limits.problems(chk["width"], chk["gap"], chk["depth"], h)
    if bad:
        raise GroovemorphError("the fixed groove parameters break the fabrication limits: " + "; ".join(bad))
    free = [n for n in _ORDER if fixed[n] is None]
    if not free:
        raise GroovemorphError("width, gap and depth are all fixed: nothing left to solve for (drop one of them)")
    solve = next((n for n in free if len(_axis(law, n)) > 1), None)
    if solve is None:
        raise GroovemorphError(f"the strip law varies none of the free parameters ({', '.join(free)}): add values "
                               f"to its grid (--gaps/--depths/--widths)")
    others = [n for n in ("width", "gap", "depth") if n != solve]
    choices = [[fixed[n]] if fixed[n] is not None else _candidates(law, n, limits, h) for n in others]
    lo, hi = _free_range(law, solve, limits, h)
    if lo > hi or not all(choices):
        raise GroovemorphError(f"no simulated groove parameters lie within the fabrication limits "
                               f"(min width {limits.min_width:g} mm, min gap {limits.min_gap:g} mm, max depth "
                               f"{limits.max_depth(h):g} mm); the strip law spans {_span(law)}")

    def params(x, combo):
        p = dict(zip(others, combo))
        p[solve] = x
        return p

    def f(x, combo):
        p = params(x, combo)
        return law.value(p["width"], p["gap"], p["depth"], time)[1] - target

    sols, reach = [], []
    for combo in itertools.product(*choices):
        if not law.contains(**params(lo, combo)) or not law.contains(**params(hi, combo)):
            continue
        nodes = sorted({lo, hi, *[v for v in _axis(law, solve) if lo < v < hi]})
        vals = [f(x, combo) for x in nodes]
        reach += [v + target for v in vals]
        for (a, fa), (b, fb) in zip(zip(nodes, vals), zip(nodes[1:], vals[1:])):
            if fa == 0:
                roots = [a]
            elif fa * fb < 0:
                roots = [brentq(f, a, b, args=(combo,), xtol=1e-10, rtol=1e-12)]
            else:
                roots = []
            for x in roots:
                sols.append((x, combo))
        if vals[-1] == 0:
            sols.append((nodes[-1], combo))
    if not sols:
        when = "at its peak" if time is None else f"at t = {time:g} s"
        held = [f"{n} {fixed[n]:g} mm" for n in others if fixed[n] is not None]
        rng = (f"{min(reach):.4g} to {max(reach):.4g} 1/mm" if reach else
               "nothing" + (f" with the held {' and '.join(held)}, outside the grid it simulated (it "
                            "interpolates between simulated strips, never extrapolates)" if held else ""))
        raise OutOfReach((min(reach), max(reach)) if reach else None,
                         f"target kappa_b = {target:.4g} 1/mm {when} is out of reach: within the fabrication "
                         f"limits the strip law ({_span(law)}) gives {rng}")
    axis = np.asarray(_axis(law, solve))
    spacing = float(np.min(np.diff(axis)))

    def score(s):
        x, combo = s
        p = params(x, combo)
        return (round(float(np.min(np.abs(axis - x))) / spacing, 9), -p["gap"])

    sols.sort(key=score)
    sols = [(limits.round_length(x, lo, hi), combo) for x, combo in sols]   # to what a file says (limits.py)
    x, combo = sols[0]
    p = params(x, combo)
    when = time
    if when is None:   # the peak's time, rounded: the curvature there is the (flat) peak's
        when = limits.round_time(law.value(p["width"], p["gap"], p["depth"], None)[0], 0.0, law.t_max)
    t, k = law.value(p["width"], p["gap"], p["depth"], when)
    alts = tuple({f"{n}_mm": v for n, v in sorted(params(xx, cc).items())} for xx, cc in sols[1:6])
    return CurvatureSolution(width=p["width"], gap=p["gap"], depth=p["depth"], time=t, kappa=k, target=target,
                             solved=solve, at_peak=time is None, alternatives=alts)


def _span(law):
    r = law.ranges()
    return ", ".join(f"{k[:-3]} {a:g}-{b:g} mm" if a != b else f"{k[:-3]} {a:g} mm"
                     for k, (a, b) in r.items() if k != "time_s") + f", t <= {law.t_max:g} s"

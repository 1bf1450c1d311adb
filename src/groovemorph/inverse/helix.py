"""Helix inverse design (Eq. 1, Fig. 3): loops n, pitch p, strip length L -> kappa_b and
the groove angle beta -> groove parameters from the strip law -> a strip design.

Eq. 1 solved for its inputs, with the ideal helix angle as the model (gamma = pi/2 - beta;
the paper leaves a design law for the simulated gamma to future work, which is why
:mod:`.verify` can correct beta by the offset a simulation measures):

    kappa_b = 2 pi n / L,     sin(gamma) = p kappa_b / (2 pi) = n p / L,     beta = pi/2 - gamma

so the axial length n p must stay below L (n p = L is a straight strip).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from ..design.model import Design, GrooveGroup, Protocol, Rectangle, Sheet, Stage
from ..errors import DesignError, GroovemorphError
from ..models import predict_helix
from .curvature import CurvatureSolution, solve_curvature
from .limits import FabricationLimits
from .strip_law import StripLaw


@dataclass(frozen=True)
class HelixTarget:
    """A wanted helix: ``loops`` n [-], ``pitch`` p [mm], strip ``length`` L [mm], and what
    Eq. 1 asks of the grooves: ``kappa_b`` [1/mm], ``helix_angle`` gamma and
    ``groove_angle`` beta [rad]."""

    loops: float
    pitch: float
    length: float
    kappa_b: float
    helix_angle: float
    groove_angle: float

    def to_dict(self) -> dict:
        return {"loops": self.loops, "pitch_mm": self.pitch, "length_mm": self.length,
                "kappa_b_per_mm": self.kappa_b, "helix_angle_deg": math.degrees(self.helix_angle),
                "groove_angle_deg": math.degrees(self.groove_angle)}


def helix_target(loops: float, pitch: float, length: float) -> HelixTarget:
    """Eq. 1 inverted: the kappa_b [1/mm] and beta [rad] that make ``loops`` turns of
    ``pitch`` [mm] from a strip of ``length`` [mm]. predict_helix(L, beta, kappa_b) returns
    the targets again (inverse o forward = identity)."""
    problems = []
    if not (math.isfinite(loops) and loops > 0):
        problems.append(f"loops (--loops) = {loops!r} must be positive")
    if not (math.isfinite(pitch) and pitch >= 0):
        problems.append(f"pitch (--pitch) = {pitch!r} mm must be a non-negative length")
    if not (math.isfinite(length) and length > 0):
        problems.append(f"length (--length) = {length!r} mm must be positive")
    if problems:
        raise GroovemorphError("helix target: " + "; ".join(problems))
    axial = loops * pitch
    if axial >= length:
        raise GroovemorphError(f"helix target: {loops:g} loops of pitch {pitch:g} mm need an axial length "
                               f"n p = {axial:g} mm, not below the strip length {length:g} mm (Eq. 1: n p = L sin gamma)")
    kappa_b = 2.0 * math.pi * loops / length
    gamma = math.asin(axial / length)
    return HelixTarget(loops, pitch, length, kappa_b, gamma, 0.5 * math.pi - gamma)


def helix_design(target: HelixTarget, law: StripLaw, solution: CurvatureSolution, groove_angle: float | None = None,
                 strip_width: float = 5.0, name: str = "helix_design") -> Design:
    """The strip of ``target.length`` x ``strip_width`` [mm] with the solution's grooves at
    ``groove_angle`` (default the target's beta) [rad], swelling until the solution's time."""
    beta = target.groove_angle if groove_angle is None else groove_angle
    if not 0.0 < beta <= 0.5 * math.pi + 1e-12:
        raise GroovemorphError(f"helix design: groove angle {math.degrees(beta):.4g} deg outside (0, 90] deg")
    if not strip_width < target.length:
        raise GroovemorphError(f"helix design: a strip {strip_width:g} mm wide and {target.length:g} mm long is no "
                               "strip: Eq. 1 coils a strip narrower than it is long (Fig. 3: 5 x 80 mm)")
    # unrolled, the centre line's turns are parallel lines at gamma to the circumference, p
    # apart along the axis and p cos(gamma) apart across the strip: the strip fits between them
    clearance = target.pitch * math.cos(target.helix_angle)
    if target.loops > 1 and clearance < strip_width:
        raise GroovemorphError(f"helix design: neighbouring turns are p cos(gamma) = {clearance:.3g} mm apart across "
                               f"the strip, less than its width {strip_width:g} mm: they would pass through each "
                               "other (a narrower strip or a larger pitch)")
    h = law.spec.thickness
    design = Design(
        material=law.spec.material, sheet=Sheet(Rectangle(target.length, strip_width), h),
        grooves=(GrooveGroup("parallel", "top", width=solution.width, depth=solution.depth, gap=solution.gap,
                             angle=beta),),
        protocol=Protocol((Stage("swell", solution.time),)), name=name,
        min_wall=min(0.1, solution.gap, h - solution.depth))
    from ..design.validate import validate

    problems = validate(design)
    if problems:
        raise DesignError(problems)
    return design


def design_helix(target: HelixTarget, law: StripLaw, limits: FabricationLimits = FabricationLimits(),
                 time: float | None = None, strip_width: float = 5.0, name: str = "helix_design",
                 kappa_scale: float = 1.0, gamma_offset: float = 0.0, **fixed) -> tuple[Design, CurvatureSolution, dict]:
    """Design for ``target``: groove (w, g, d) from the strip law at ``time`` [s] (None: at
    the peak), beta from Eq. 1. ``kappa_scale`` (achieved / law curvature) and
    ``gamma_offset`` (the shift of beta [rad], :func:`.loop.helix_correction`) come from a verification run and
    correct the next design; ``fixed``: width/gap/depth [mm] to hold. Returns the design,
    the curvature solution and the Eq. 1 prediction of the design (with the ideal gamma)."""
    if not (math.isfinite(kappa_scale) and kappa_scale > 0):
        raise GroovemorphError(f"helix design: curvature correction factor {kappa_scale!r} must be positive")
    sol = solve_curvature(law, target.kappa_b / kappa_scale, time, limits, **fixed)
    beta = limits.round_angle(target.groove_angle + gamma_offset, 0.0, 0.5 * math.pi)   # as the file says it
    design = helix_design(target, law, sol, beta, strip_width, name)
    pred = predict_helix(target.length, beta, sol.kappa * kappa_scale, target.helix_angle if gamma_offset else None)
    return design, sol, pred.to_dict()

"""Cone inverse design (Eqs. 2-6, Fig. 4): a cone angle (or frustum height) and the
annulus radii -> A(t) from the strip law -> the angle period Delta theta (Eq. 5) -> radial
grooves on an annulus sector.

    tan(alpha) = A(t) / Delta theta   (Eq. 5)   =>   Delta theta = A(t) / tan(alpha)
    h = (s2 - s1) sin(alpha)          (Eq. 6)   (a height target gives alpha)

The groove width w is constant, so the gap g(s) = s Delta theta - w grows with the radius:
it must respect the minimum wall at the inner radius s1, and A(t) is trusted where g(s)
lies within the gaps the strips were simulated at (Eq. 2 is a fit over those gaps).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from ..design.model import AnnulusSector, Design, GrooveGroup, Protocol, Sheet, Stage
from ..design.layout import grooves
from ..errors import DesignError, GroovemorphError
from ..models import angle_period_for, check_wrap, predict_cone
from .limits import FabricationLimits
from .strip_law import StripLaw


@dataclass(frozen=True)
class ConeTarget:
    """A wanted frustum: ``cone_angle`` alpha [rad] (Eq. 4/5 convention), radii s1 < s2
    [mm] and the ``sector_angle`` theta_a [rad] of the flat annulus sector."""

    cone_angle: float
    inner_radius: float
    outer_radius: float
    sector_angle: float
    #: what the user asked for, and what a verification judges: "angle" (the cone fit's alpha)
    #: or "height" (the frustum's Eq. 6 heights at the centre line and at the edges)
    given: str = "angle"

    @property
    def height(self) -> float:
        """Eq. 6: (s2 - s1) sin(alpha) [mm]."""
        return (self.outer_radius - self.inner_radius) * math.sin(self.cone_angle)

    def to_dict(self) -> dict:
        return {"cone_angle_deg": math.degrees(self.cone_angle), "inner_radius_mm": self.inner_radius,
                "outer_radius_mm": self.outer_radius, "sector_angle_deg": math.degrees(self.sector_angle),
                "height_mm": self.height, "given": self.given}


def cone_target(inner_radius: float, outer_radius: float, angle: float | None = None, height: float | None = None,
                sector_angle: float = math.pi) -> ConeTarget:
    """The target from a cone ``angle`` alpha [rad] or a frustum ``height`` [mm] (Eq. 6),
    radii [mm], sector angle [rad]."""
    if (angle is None) == (height is None):
        raise GroovemorphError("cone target: give exactly one of angle and height (--angle, --height)")
    if not (math.isfinite(inner_radius) and math.isfinite(outer_radius) and 0 < inner_radius < outer_radius):
        raise GroovemorphError(f"cone target: radii must satisfy 0 < inner ({inner_radius!r} mm) < outer "
                               f"({outer_radius!r} mm)")
    if not (math.isfinite(sector_angle) and 0 < sector_angle < 2 * math.pi):
        raise GroovemorphError(f"cone target: sector angle {math.degrees(sector_angle):.6g} deg must lie in (0, 360) "
                               "deg: a flat sector laid on a cone of angle alpha wraps sector / cos(alpha) about "
                               "its axis, so a whole disk would overlap itself; the cone closes at 360 cos(alpha)")
    if height is not None:
        span = outer_radius - inner_radius
        if not (math.isfinite(height) and 0 < height < span):
            raise GroovemorphError(f"cone target: height {height!r} mm must lie in (0, s2 - s1 = {span:g} mm)")
        angle = math.asin(height / span)
    if not (math.isfinite(angle) and 0 < angle < 0.5 * math.pi):
        raise GroovemorphError(f"cone target: cone angle {math.degrees(angle):.6g} deg must lie in (0, 90) deg")
    check_wrap(sector_angle, angle, "cone target")
    return ConeTarget(angle, inner_radius, outer_radius, sector_angle, "angle" if height is None else "height")


#: fewest radial grooves a cone design may have (one folds the sector about a single line)
MIN_CONE_GROOVES = 2


def cone_design(target: ConeTarget, law: StripLaw, width: float, depth: float, angle_period: float, time: float,
                name: str = "cone_design") -> Design:
    """The annulus sector of ``target`` with top radial grooves of ``width``, ``depth`` [mm]
    at ``angle_period`` [rad], centred at the origin, swelling until ``time`` [s]."""
    h = law.spec.thickness
    gap1 = target.inner_radius * angle_period - width
    design = Design(
        material=law.spec.material,
        sheet=Sheet(AnnulusSector(target.inner_radius, target.outer_radius, target.sector_angle), h),
        grooves=(GrooveGroup("radial", "top", width=width, depth=depth, angular_period=angle_period,
                             center=(0.0, 0.0)),),
        protocol=Protocol((Stage("swell", time),)), name=name,
        min_wall=min(0.1, max(gap1, 1e-6), h - depth))
    from ..design.validate import validate

    problems = validate(design)
    if problems:
        raise DesignError(problems)
    return design


def design_cone(target: ConeTarget, law: StripLaw, limits: FabricationLimits = FabricationLimits(),
                time: float | None = None, name: str = "cone_design", A_scale: float = 1.0,
                width: float | None = None, depth: float | None = None, a_store=None) -> tuple[Design, dict]:
    """Design for ``target``: for each simulated (w, d) of the law within the limits (or the
    fixed ``width``/``depth`` [mm]), A(t) by Eq. 2 over the law's gaps, at ``time`` [s] (None:
    the time of the largest A); Delta theta from Eq. 5; keep the layouts whose inner gap
    respects the minimum wall and pick the one whose gaps s Delta theta - w over [s1, s2]
    overlap the simulated gaps most. ``A_scale`` (achieved / model tan(alpha)) corrects A from a
    verification run. With ``a_store`` (a path) every A table used is saved there
    (:func:`groovemorph.models.save_A_table`). Returns the design and a JSON-ready report."""
    from ..models import save_A_table

    h = law.spec.thickness
    widths = [width] if width is not None else [w for w in law.widths if w >= limits.min_width - 1e-12]
    depths = [depth] if depth is not None else [d for d in law.depths if d <= limits.max_depth(h) + 1e-12]
    for w in widths:
        if w not in law.widths:
            raise GroovemorphError(f"cone design: width {w:g} mm is not one the strip law simulated "
                                   f"({', '.join(f'{x:g}' for x in law.widths)} mm); A(t) needs strips at that width")
    for d in depths:
        if d not in law.depths:
            raise GroovemorphError(f"cone design: depth {d:g} mm is not one the strip law simulated "
                                   f"({', '.join(f'{x:g}' for x in law.depths)} mm)")
    bad = limits.problems(widths[0] if widths else limits.min_width, limits.min_gap,
                          depths[0] if depths else 0.0, h) if (width is not None or depth is not None) else []
    if bad or not widths or not depths:
        raise GroovemorphError("cone design: no simulated groove width/depth within the fabrication limits"
                               + (": " + "; ".join(bad) if bad else ""))
    options, rejected, hints = [], [], {}
    g_lo, g_hi = law.gaps[0], law.gaps[-1]
    for w in widths:
        for d in depths:
            table = law.a_table(w, d)
            if a_store is not None:
                save_A_table(table, a_store)
            t = limits.round_time(table.peak()[0], table.times[0], table.times[-1]) if time is None else float(time)
            A = table.at(t) * A_scale   # (at a peak time rounded to the limits' step: the flat top)
            if not A > 0:
                rejected.append(f"w {w:g} d {d:g}: A = {A:.3g} <= 0")
                continue
            dtheta = limits.round_angle(angle_period_for(A, cone_angle=target.cone_angle))   # as the file says it
            gap1 = target.inner_radius * dtheta - w
            gap2 = target.outer_radius * dtheta - w
            if gap1 < limits.min_gap - 1e-12:
                rejected.append(f"w {w:g} mm, d {d:g} mm: A = {A:.4g} needs Delta theta = {math.degrees(dtheta):.4g} deg, "
                                f"an inner gap of {gap1:.3g} mm < min gap {limits.min_gap:g} mm")
                hints["gap"] = "a smaller cone angle or a larger inner radius widens the inner gap"
                continue
            if dtheta >= target.sector_angle:
                rejected.append(f"w {w:g} mm, d {d:g} mm: Delta theta = {math.degrees(dtheta):.4g} deg does not fit "
                                f"the {math.degrees(target.sector_angle):.4g} deg sector")
                hints["sector"] = "a larger cone angle or a larger sector angle fits the grooves' period"
                continue
            overlap = max(0.0, min(gap2, g_hi) - max(gap1, g_lo)) / (gap2 - gap1)
            if overlap <= 0:   # no groove at a simulated gap: A(t) would be Eq. 2 extrapolated
                rejected.append(f"w {w:g} mm, d {d:g} mm: Delta theta = {math.degrees(dtheta):.4g} deg gives gaps "
                                f"{gap1:.3g}-{gap2:.3g} mm, none within the simulated {g_lo:g}-{g_hi:g} mm")
                hints["law"] = ("the radii set the gaps (s Delta theta - w): a sector of smaller radii, or a strip "
                                "law over wider gaps (design law --gaps)")
                continue
            try:
                count = len(grooves(cone_design(target, law, w, d, dtheta, t, name)))
            except DesignError:   # the layout's own "no groove fits"
                count = 0
            if count < MIN_CONE_GROOVES:   # one groove folds the sector about one line: no cone
                rejected.append(f"w {w:g} mm, d {d:g} mm: Delta theta = {math.degrees(dtheta):.4g} deg leaves room for "
                                f"{count} groove(s) in the {math.degrees(target.sector_angle):.4g} deg sector")
                hints["count"] = "a larger sector angle or a larger cone angle makes room for more grooves"
                continue
            options.append((overlap, -abs(math.log(gap1 / g_lo)), w, d, A, t, dtheta, gap1, gap2, table, count))
    if not options:
        raise GroovemorphError(f"cone target {math.degrees(target.cone_angle):.4g} deg is out of reach within the "
                               f"fabrication limits: " + "; ".join(rejected)
                               + (f" ({'; '.join(hints.values())})" if hints else ""))
    options.sort(key=lambda o: (o[0], o[1]), reverse=True)
    overlap, _, w, d, A, t, dtheta, gap1, gap2, table, count = options[0]
    design = cone_design(target, law, w, d, dtheta, t, name)
    pred = predict_cone(A, dtheta, target.inner_radius, target.outer_radius)
    report = {"width_mm": w, "depth_mm": d, "angle_period_deg": math.degrees(dtheta), "time_s": t,
              "A": A, "A_key": table.key, "A_scale": A_scale, "grooves": count, "gap_inner_mm": gap1, "gap_outer_mm": gap2,
              "gap_overlap_with_law": overlap, "law_gaps_mm": [g_lo, g_hi], "at_peak": time is None, "prediction": pred.to_dict(),
              "wrap_angle_deg": math.degrees(pred.wrap_angle(target.sector_angle)),
              "rejected": rejected}
    return design, report

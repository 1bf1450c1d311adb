"""Groove layout as pure geometry (mm, rad), shared by validation, the mesher and pictures.

Every groove is a straight prism: its trapezoid cross-section (opening ``width`` at the
face, ``bottom_width = width - 2 depth tan(wall_tilt)`` at ``depth``, Fig. 2C) swept along
its centre line ``origin + t*direction`` for ``t_start <= t <= t_end``, and clipped by
vertical walls: the outline, the group's region box, and a flat vertical cap at each
``closed_*`` end (radial inner/outer radius). Ends that are not closed lie on or beyond
the outline, so a mesher may extend the prism there freely.

Local groove coordinates: ``t`` along ``direction``; ``s`` along ``normal`` (direction
turned clockwise by 90 deg), 0 on the centre line. Top grooves open at z = thickness and go
down to z = thickness - depth, bottom grooves open at z = 0 and go up to z = depth.

Placement (Figs. 1B, 3A, 4A):
- parallel: lines at angle beta to x, period ``width + gap`` across the lines, centred on
  the extent of the outline (within the region) across the lines, with a full gap at both
  ends; ``count`` fixes the number, ``offset`` shifts the pattern across the lines [mm].
- radial: rays from ``center`` at angular period Delta theta (given, or (w + g)/r1 from the
  gap g at the inner radius r1), centred on the angle the outline spans seen from the
  centre, with a full gap (at r1) at both ends; a centre surrounded by the outline gets
  grooves all round, the first on +y. ``offset`` shifts by an angle [rad].
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import shapely
from shapely.geometry import Point

from .integrate import chord_integral, polygon_weighted_area
from .model import AnnulusSector, Design, GrooveGroup, Region
from .shapes import clipped_outline, outline_area, outline_polygon

_EPS = 1e-9
#: tolerance of the arc polygons used for placement (mm); placement is exact for polygons
PLACEMENT_TOL = 1e-5
#: grooves per group at most: `check` lays out 8,499 (a 25.5 m Movie S2 strip) in ~5 s, while
#: millions (a length in km for mm) would hang it building them; no sheet that can be meshed
#: has nearly so many
MAX_GROOVES = 10_000


@dataclass(frozen=True)
class Groove:
    """One groove (see the module docstring for the geometry)."""

    group: int
    index: int
    side: str
    pattern: str
    origin: tuple[float, float]      #: point of the centre line at t = 0 [mm]
    direction: tuple[float, float]   #: unit vector along the groove
    t_start: float                   #: [mm]
    t_end: float                     #: [mm]
    closed_start: bool               #: True: vertical cap at t_start; False: the outline ends it
    closed_end: bool
    width: float                     #: opening at the face [mm]
    bottom_width: float              #: [mm]
    depth: float                     #: [mm]
    region: Region | None = None

    @property
    def normal(self) -> tuple[float, float]:
        return (self.direction[1], -self.direction[0])

    def point(self, t: float, s: float = 0.0) -> tuple[float, float]:
        """Sheet-plane point at (t along, s across) [mm]."""
        n = self.normal
        return (self.origin[0] + t * self.direction[0] + s * n[0],
                self.origin[1] + t * self.direction[1] + s * n[1])

    def section(self) -> tuple[tuple[float, float], ...]:
        """Cross-section as (s, depth below the face) corners [mm], opening first."""
        w, b, d = self.width / 2, self.bottom_width / 2, self.depth
        return ((-w, 0.0), (w, 0.0), (b, d), (-b, d))

    def face_z(self, thickness: float) -> float:
        """z of the face the groove opens on [mm]."""
        return thickness if self.side == "top" else 0.0

    def depth_at(self, s: float) -> float:
        """Groove depth at offset s from the centre line [mm] (0 outside)."""
        a = abs(s)
        if a <= self.bottom_width / 2:
            return self.depth
        if a >= self.width / 2:
            return 0.0
        return self.depth * (self.width / 2 - a) / ((self.width - self.bottom_width) / 2)


@dataclass(frozen=True)
class GroupLayout:
    """Placement of one group: its grooves and the placement problems found (one-line
    messages naming the group; empty when the group fits)."""

    group: int
    grooves: tuple[Groove, ...]
    problems: tuple[str, ...] = ()
    period: float | None = None          #: parallel: width + gap [mm]; radial: Delta theta [rad]
    inner_radius: float | None = None    #: radial: r1 where the gap is measured [mm]
    extent: tuple[float, float] | None = None  #: across-line (mm) or angular (rad) span available
    full_circle: bool = False
    info: dict = field(default_factory=dict, compare=False)


def label(i: int, g: GrooveGroup) -> str:
    """How messages name a group: ``grooves[1] (top, parallel)``."""
    return f"grooves[{i}] ({g.side}, {g.pattern})"


def _fmt(x):
    return f"{x:.6g}"


def _clean(v):
    """No -0 or placement noise like 4.6e-13 in a message."""
    return 0.0 if abs(v) < 1e-9 else v


def _where(g):
    return "the outline within the region" if g.region is not None else "the outline"


def _reach(what, got, have, ok, name, unit, note, at, wall, where):
    """Where ``what`` (grooves shifted by their offset) end up, ``got``, against the interval
    ``have`` that ``where`` spans and the interval ``ok`` that leaves walls of min_wall ``wall``
    [mm] at the outline's edges: "... reach x = 2 to 25 mm; ... they must stay within x = ...",
    or "... beyond the outline's x = ..." when no groove lands on it. ``name`` prefixes each
    interval ("x = ", "angles "), ``unit`` follows it, ``at`` follows ``got``, ``note`` ends."""
    rng = lambda iv: f"{name}{_fmt(_clean(iv[0]))} to {_fmt(_clean(iv[1]))} {unit}"
    must = (f"with walls of at least min_wall {_fmt(wall)} mm at the outline's edges they must stay "
            f"within {rng(ok)}")
    if got[0] >= have[1] or got[1] <= have[0]:
        return f"{what} reach {rng(got)}{at}, beyond {where}'s {rng(have)} ({must}){note}"
    return f"{what} reach {rng(got)}{at}; {must} ({where} spans {rng(have)}){note}"


# ---------------------------------------------------------------- placement


def layout_group(design: Design, i: int) -> GroupLayout:
    """Place the grooves of ``design.grooves[i]``."""
    g = design.grooves[i]
    area = clipped_outline(design.sheet.outline, g.region, PLACEMENT_TOL)
    if area.is_empty or area.area <= 0:
        where = "its region does not overlap the outline" if g.region else "the outline is empty"
        return GroupLayout(i, (), (f"{label(i, g)}: no groove fits: {where}",))
    if g.pattern == "parallel":
        return _layout_parallel(design, i, g, area)
    return _layout_radial(design, i, g, area)


def _coords(geom):
    for poly in getattr(geom, "geoms", [geom]):
        if poly.geom_type != "Polygon" or poly.is_empty:
            continue
        yield from poly.exterior.coords


def _unit(angle):
    """(cos, sin) with rounding noise below 1e-15 removed (exact axes for 0/90/180 deg)."""
    c, s = math.cos(angle), math.sin(angle)
    if abs(c) < 1e-15:
        return (0.0, math.copysign(1.0, s))
    if abs(s) < 1e-15:
        return (math.copysign(1.0, c), 0.0)
    return (c, s)


def _make(g, i, k, origin, direction, t0, t1, c0, c1):
    return Groove(group=i, index=k, side=g.side, pattern=g.pattern, origin=origin,
                  direction=direction, t_start=t0, t_end=t1, closed_start=c0, closed_end=c1,
                  width=g.width, bottom_width=g.bottom_width, depth=g.depth, region=g.region)


def _layout_parallel(design, i, g, area):
    d = _unit(g.angle)
    n = (d[1], -d[0])
    pts = list(_coords(area))
    ss = [n[0] * x + n[1] * y for x, y in pts]
    ts = [d[0] * x + d[1] * y for x, y in pts]
    smin, smax = min(ss), max(ss)
    tmin, tmax = min(ts), max(ts)
    # walls are needed against the outline's edges, not against the region's (a clip only)
    whole = [n[0] * x + n[1] * y for x, y in _coords(outline_polygon(design.sheet.outline, PLACEMENT_TOL))]
    omin, omax = min(whole), max(whole)
    w, gap = g.width, g.gap
    period = w + gap
    across = smax - smin
    problems = []
    if g.count is not None:
        count = g.count
    else:
        count = int(math.floor((across - gap) / period + _EPS))
    lay = dict(group=i, period=period, extent=(smin, smax))
    if count < 1:
        msg = (f"{label(i, g)}: no groove fits: the outline is {_fmt(across)} mm across the grooves, "
               f"one groove with a gap on each side needs {_fmt(w + 2 * gap)} mm")
        return GroupLayout(grooves=(), problems=(msg,), **lay)
    mid = 0.5 * (smin + smax) + g.offset
    span = count * period - gap
    lo, hi = mid - span / 2, mid + span / 2
    wall = design.min_wall
    ok = (max(smin, omin + wall), min(smax, omax - wall))
    off = lo < ok[0] - _EPS or hi > ok[1] + _EPS
    if g.offset and off:
        problems.append(f"{label(i, g)}: grooves do not fit: "
                        + _parallel_shifted(g, count, n, (lo, hi), (smin, smax), ok, wall))
    elif g.count is not None and off:
        problems.append(f"{label(i, g)}: grooves do not fit: {count} grooves span {_fmt(span)} mm across "
                        f"the lines, {_where(g)} offers {_fmt(across)} mm with a wall of at least "
                        f"min_wall {_fmt(wall)} mm at the outline's edges")
    if not problems and count > MAX_GROOVES:
        problems.append(_too_many(i, g, count))
    if problems:   # do not build grooves that do not fit (count may be huge)
        return GroupLayout(grooves=(), problems=tuple(problems), **lay)
    grooves = []
    for k in range(count):
        s_k = mid + (k - (count - 1) / 2) * period
        grooves.append(_make(g, i, k, (s_k * n[0], s_k * n[1]), d, tmin, tmax, False, False))
    return GroupLayout(grooves=tuple(grooves), problems=tuple(problems), **lay)


def _too_many(i, g, count):
    return (f"{label(i, g)}: {count:,} grooves, more than the {MAX_GROOVES:,} a group may have: "
            "check the outline's and the grooves' units (a length in m or km for mm?)")


def _parallel_shifted(g, count, n, got, have, ok, wall):
    """Where ``count`` grooves shifted by the group's offset land across the lines (``got``)
    against the outline's extent ``have`` and the interval ``ok`` min_wall ``wall`` leaves, as
    x or y for lines along an axis, else as s (all three intervals of s along the normal ``n``)."""
    if abs(n[1]) < 1e-12 or abs(n[0]) < 1e-12:
        # s runs along the normal (sin beta, -cos beta): x itself at 90 deg, -y at 0 deg
        axis, sign = ("x", n[0]) if abs(n[1]) < 1e-12 else ("y", n[1])
        got, have, ok = (tuple(sorted(sign * v for v in iv)) for iv in (got, have, ok))
        name, note = f"{axis} = ", ""
    else:
        name, note = "s = ", "; s = x sin(angle) - y cos(angle) is the position across the lines"
    what = f"{count} grooves shifted by {_fmt(g.offset)} mm across the lines"
    return _reach(what, got, have, ok, name, "mm", note, "", wall, _where(g))


def _winding(coords, c):
    total = 0.0
    prev = math.atan2(coords[0][1] - c[1], coords[0][0] - c[0])
    for x, y in coords[1:]:
        a = math.atan2(y - c[1], x - c[0])
        da = (a - prev + math.pi) % (2 * math.pi) - math.pi
        total += da
        prev = a
    return total


def _angular_extent(area, c):
    """(full_circle, phi_min, phi_max) of the area seen from c."""
    ref_pt = area.representative_point()
    ref = math.atan2(ref_pt.y - c[1], ref_pt.x - c[0])
    lo, hi = math.inf, -math.inf
    for poly in getattr(area, "geoms", [area]):
        if poly.geom_type != "Polygon" or poly.is_empty:
            continue
        coords = list(poly.exterior.coords)
        if abs(_winding(coords, c)) > math.pi:
            return True, ref - math.pi, ref + math.pi
        a0 = math.atan2(coords[0][1] - c[1], coords[0][0] - c[0])
        acc = ref + (a0 - ref + math.pi) % (2 * math.pi) - math.pi
        prev = a0
        for x, y in coords:
            a = math.atan2(y - c[1], x - c[0])
            acc += (a - prev + math.pi) % (2 * math.pi) - math.pi
            prev = a
            lo, hi = min(lo, acc), max(hi, acc)
    return False, lo, hi


def _layout_radial(design, i, g, area):
    c = g.center
    outline = design.sheet.outline
    problems = []
    inside = bool(area.covers(Point(c)))
    if g.inner_radius is not None:
        r1 = g.inner_radius
    elif inside:
        msg = (f"{label(i, g)}: center ({_fmt(c[0])} mm, {_fmt(c[1])} mm) lies on or inside the "
               f"outline: give inner_radius, where the grooves start")
        return GroupLayout(i, (), (msg,))
    else:
        r1 = area.distance(Point(c))
        if isinstance(outline, AnnulusSector) and math.hypot(*c) < _EPS:
            r1 = max(r1, outline.inner_radius)   # exact arc instead of its chords
    if r1 <= 0:
        return GroupLayout(i, (), (f"{label(i, g)}: the grooves would start at the center itself: "
                                   f"give inner_radius > 0",))
    dtheta = g.angular_period if g.angular_period is not None else (g.width + g.gap) / r1
    gap_angle = dtheta - g.width / r1
    full, phi_lo, phi_hi = _angular_extent(area, c)
    if g.outer_radius is not None:
        t_end, closed_end = g.outer_radius, True
    else:
        t_end = max(math.hypot(x - c[0], y - c[1]) for x, y in _coords(area)) + 1e-6
        closed_end = False
    lay = dict(group=i, period=dtheta, inner_radius=r1, full_circle=full,
               extent=(phi_lo, phi_hi))
    if gap_angle <= 0:
        msg = (f"{label(i, g)}: neighbouring grooves overlap at the inner radius {_fmt(r1)} mm: "
               f"angular period {_fmt(math.degrees(dtheta))} deg gives r1*dtheta = "
               f"{_fmt(r1 * dtheta)} mm <= width {_fmt(g.width)} mm")
        return GroupLayout(grooves=(), problems=(msg,), **lay)
    if full:
        count = g.count if g.count is not None else int(math.floor(2 * math.pi / dtheta + _EPS))
    else:
        count = g.count if g.count is not None else _arc_count(g, dtheta, r1, (phi_lo, phi_hi))
    if count > MAX_GROOVES:   # before any list of that length is built
        return GroupLayout(grooves=(), problems=(_too_many(i, g, count),), **lay)
    if full:
        start = math.pi / 2 + g.offset
        angles = [start + k * dtheta for k in range(count)]
        problems += _full_circle_misfit(design, i, g, count, dtheta, r1)
    else:
        mid = 0.5 * (phi_lo + phi_hi) + g.offset
        angles = [mid + (k - (count - 1) / 2) * dtheta for k in range(count)]
        if count >= 1 and (g.count is not None or g.offset != 0.0):
            problems += _arc_misfit(design, i, g, count, dtheta, r1, (phi_lo, phi_hi))
    if count < 1:
        msg = (f"{label(i, g)}: no groove fits: the outline spans {_fmt(math.degrees(phi_hi - phi_lo))} deg "
               f"seen from the center, one groove with its gaps needs "
               f"{_fmt(math.degrees(dtheta + gap_angle))} deg at r1 = {_fmt(r1)} mm")
        return GroupLayout(grooves=(), problems=(msg,), **lay)
    if problems:
        return GroupLayout(grooves=(), problems=tuple(problems), **lay)
    t_start = g.inner_radius if g.inner_radius is not None else 0.0
    grooves = tuple(_make(g, i, k, tuple(c), _unit(a), t_start, t_end, True, closed_end)
                    for k, a in enumerate(angles))
    return GroupLayout(grooves=grooves, problems=tuple(problems), **lay)


def _arc_count(g, dtheta, r1, extent):
    """How many grooves of angular period ``dtheta`` fit in the angles ``extent`` with a full
    gap (at r1) at both ends."""
    gap_angle = dtheta - g.width / r1
    return int(math.floor((extent[1] - extent[0] - gap_angle) / dtheta + _EPS))


def _arc_room(design, g, r1, extent):
    """The angles within ``extent`` that leave min_wall (at r1) to the outline's edges (walls
    against the outline's edges, not the region's: a clip only)."""
    lo_ok, hi_ok = extent
    o_full, o_lo, o_hi = _angular_extent(outline_polygon(design.sheet.outline, PLACEMENT_TOL), g.center)
    if not o_full:
        wall = design.min_wall / r1
        shift = 2 * math.pi * round((0.5 * (extent[0] + extent[1]) - 0.5 * (o_lo + o_hi)) / (2 * math.pi))
        lo_ok, hi_ok = max(extent[0], o_lo + shift + wall), min(extent[1], o_hi + shift - wall)
    return lo_ok, hi_ok


def _radial_shifted(design, g, count, r1, got, extent, room):
    """Where ``count`` grooves shifted by the group's offset land (the angles ``got``, in deg)
    against ``extent`` and the angles min_wall leaves, ``room`` (:func:`_arc_room`)."""
    deg = lambda iv: tuple(math.degrees(v) for v in iv)
    what = f"{count} grooves shifted by {_fmt(math.degrees(g.offset))} deg"
    at = f" (from the +x axis, seen from the center, at r1 = {_fmt(r1)} mm)"
    return _reach(what, deg(got), deg(extent), deg(room), "angles ", "deg", "", at, design.min_wall, _where(g))


def _arc_misfit(design, i, g, count, dtheta, r1, extent):
    """[problem] if ``count`` grooves (>= 1) centred on the angles ``extent`` and shifted by the
    offset leave less than min_wall to the outline's edges, else []."""
    span = (count - 1) * dtheta + g.width / r1
    mid = 0.5 * (extent[0] + extent[1]) + g.offset
    got = (mid - span / 2, mid + span / 2)
    room = _arc_room(design, g, r1, extent)
    if not (got[0] < room[0] - _EPS or got[1] > room[1] + _EPS):
        return []
    if g.offset:
        return [f"{label(i, g)}: grooves do not fit: " + _radial_shifted(design, g, count, r1, got, extent, room)]
    return [f"{label(i, g)}: grooves do not fit: {count} grooves span {_fmt(math.degrees(span))} deg at "
            f"r1 = {_fmt(r1)} mm, the outline offers {_fmt(math.degrees(extent[1] - extent[0]))} deg with "
            f"min_wall {_fmt(design.min_wall)} mm at the outline's edges"]


def _full_circle_misfit(design, i, g, count, dtheta, r1):
    """[problem] if ``count`` grooves (>= 1) all round leave less than min_wall between the
    last and the first, else []. An offset only turns a full circle of grooves, so the words
    are the same with or without one."""
    closing = 2 * math.pi - (count - 1) * dtheta - g.width / r1
    if count < 1 or not closing < design.min_wall / r1 - _EPS:
        return []
    return [f"{label(i, g)}: grooves do not fit: {count} grooves at {_fmt(math.degrees(dtheta))} deg leave "
            f"{_fmt(closing * r1)} mm between the last and the first at r1 = {_fmt(r1)} mm, below min_wall "
            f"{_fmt(design.min_wall)} mm"]


def layout(design: Design) -> list[GroupLayout]:
    """Placement of every group, in design order."""
    return [layout_group(design, i) for i in range(len(design.grooves))]


def grooves(design: Design) -> list[Groove]:
    """All grooves of the design (groups in order), as placed by :func:`layout`."""
    return [gr for lay in layout(design) for gr in lay.grooves]


# ---------------------------------------------------------------- footprints


def _strip(gr: Groove, half_lo: float, half_hi: float, extent: float):
    """Convex quadrilateral of offsets half_lo <= s <= half_hi, over the t-range (ends that are
    not closed pushed out by ``extent``)."""
    t0 = gr.t_start if gr.closed_start else gr.t_start - extent
    t1 = gr.t_end if gr.closed_end else gr.t_end + extent
    return shapely.Polygon([gr.point(t0, half_lo), gr.point(t1, half_lo),
                            gr.point(t1, half_hi), gr.point(t0, half_hi)])


def footprint(design: Design, gr: Groove, tol: float = 1e-3, half_lo=None, half_hi=None):
    """The groove's opening on its face, clipped by outline, region and caps (a shapely
    polygon or multipolygon [mm]; arcs within ``tol``). ``half_lo``/``half_hi`` select a band
    of offsets instead of the full opening ``-width/2 .. width/2``."""
    lo = -gr.width / 2 if half_lo is None else half_lo
    hi = gr.width / 2 if half_hi is None else half_hi
    area = clipped_outline(design.sheet.outline, gr.region, tol)
    extent = 1.0 + math.sqrt(area.envelope.area) + abs(gr.t_end - gr.t_start)
    out = area.intersection(_strip(gr, lo, hi, extent))
    polys = [p for p in getattr(out, "geoms", [out]) if p.geom_type == "Polygon" and not p.is_empty]
    if not polys:
        return shapely.Polygon()
    return polys[0] if len(polys) == 1 else shapely.MultiPolygon(polys)


def footprints(design: Design, tol: float = 1e-3) -> list[tuple[Groove, object]]:
    """Every groove with its clipped opening footprint (see :func:`footprint`)."""
    return [(gr, footprint(design, gr, tol)) for gr in grooves(design)]


# ---------------------------------------------------------------- volumes


def _bands(gr: Groove):
    """(s_lo, s_hi, a, b): depth = a + b*s on the band (trapezoid cross-section)."""
    w2, b2, d = gr.width / 2, gr.bottom_width / 2, gr.depth
    bands = [(-b2, b2, d, 0.0)]
    if w2 - b2 > 1e-15:
        slope = d / (w2 - b2)
        bands += [(-w2, -b2, slope * w2, slope), (b2, w2, slope * w2, -slope)]
    return bands


def groove_volume(design: Design, gr: Groove) -> float:
    """Exact volume removed by one groove [mm^3]: ``int depth(s) L(s) ds`` over the opening,
    with L the clipped chord along the groove. Polygonal outlines: closed form on polygon
    pieces (area and centroid); annulus sectors: adaptive quadrature over true arcs."""
    outline = design.sheet.outline
    if isinstance(outline, AnnulusSector):
        t_lo = gr.t_start if gr.closed_start else -math.inf
        t_hi = gr.t_end if gr.closed_end else math.inf
        return chord_integral(outline, gr.region, gr.origin, gr.direction,
                              (-gr.width / 2, gr.width / 2), weight=gr.depth_at,
                              t_range=(t_lo, t_hi), kinks=(-gr.bottom_width / 2, gr.bottom_width / 2))
    n = gr.normal
    o_n = n[0] * gr.origin[0] + n[1] * gr.origin[1]
    total = 0.0
    for s_lo, s_hi, a, b in _bands(gr):
        piece = footprint(design, gr, half_lo=s_lo, half_hi=s_hi)
        total += polygon_weighted_area(piece, n, o_n, a, b)
    return total


def sheet_volume(design: Design) -> float:
    """Volume of the ungrooved sheet [mm^3] (exact outline area times thickness)."""
    return outline_area(design.sheet.outline) * design.sheet.thickness


def analytic_volume(design: Design) -> float:
    """Exact volume of the grooved solid [mm^3]: sheet minus every groove (grooves of a
    valid design do not overlap each other; top and bottom ones never meet)."""
    return sheet_volume(design) - sum(groove_volume(design, gr) for gr in grooves(design))


def outline_shape(design: Design, tol: float = 1e-3):
    """The sheet outline as a shapely polygon [mm] (arcs within ``tol``)."""
    return outline_polygon(design.sheet.outline, tol)

"""Exact geometry of sheet outlines (mm): polygons for drawing and clipping, exact areas,
and exact chords (the part of a straight line inside the outline) for volume integrals.

Rectangles and polygons are exact as shapely polygons; annulus sectors have arcs, which
:func:`outline_polygon` approximates within ``tol`` (points on the arcs), while
:func:`outline_area` and :func:`chord_intervals` use the true arcs.
"""
from __future__ import annotations

import functools
import math

import shapely
from shapely.geometry import Point
from shapely.geometry import Polygon as ShapelyPolygon

from .model import AnnulusSector, Polygon, Rectangle

INF = float("inf")


# ---------------------------------------------------------------- circles


def circle_through(points) -> tuple[tuple[float, float], float]:
    """Centre and radius of the circle through three points (mm); ValueError if collinear."""
    (ax, ay), (bx, by), (cx, cy) = points
    det = 2.0 * (ax * (by - cy) + bx * (cy - ay) + cx * (ay - by))
    scale = max(abs(v) for v in (ax, ay, bx, by, cx, cy)) or 1.0
    if abs(det) <= 1e-12 * scale * scale:
        raise ValueError("the three points are collinear")
    a2, b2, c2 = ax * ax + ay * ay, bx * bx + by * by, cx * cx + cy * cy
    ux = (a2 * (by - cy) + b2 * (cy - ay) + c2 * (ay - by)) / det
    uy = (a2 * (cx - bx) + b2 * (ax - cx) + c2 * (bx - ax)) / det
    return (ux, uy), math.hypot(ax - ux, ay - uy)


def sector_outer_radius(sector: AnnulusSector) -> float:
    """Outer bound of a sector: ``outer_radius``, or for a cut sector the farthest point of
    its outer circle if that is nearer."""
    r = sector.outer_radius
    if sector.outer_circle is not None:
        (cx, cy), rho = circle_through(sector.outer_circle)
        r = min(r, math.hypot(cx, cy) + rho)
    return r


def _arc_points(center, radius, a0, a1, tol):
    """Points on an arc from angle a0 to a1 (rad), chord sagitta <= tol, ends exact."""
    if radius <= 0:
        return [tuple(center)]
    ratio = min(max(1.0 - tol / radius, -1.0), 1.0)
    dmax = 2.0 * math.acos(ratio) if ratio < 1.0 else 1e-3
    n = max(2, int(math.ceil(abs(a1 - a0) / max(dmax, 1e-6))))
    n = min(n, 20000)
    cx, cy = center
    return [(cx + radius * math.cos(a0 + (a1 - a0) * k / n),
             cy + radius * math.sin(a0 + (a1 - a0) * k / n)) for k in range(n + 1)]


# ---------------------------------------------------------------- polygons


def signed_area(points) -> float:
    """Shoelace area of a closed ring [mm^2]: > 0 counter-clockwise, < 0 clockwise."""
    pts = list(points)
    return 0.5 * sum(x0 * y1 - x1 * y0 for (x0, y0), (x1, y1) in zip(pts, pts[1:] + pts[:1]))


def counter_clockwise(points) -> tuple[tuple[float, float], ...]:
    """The ring's points in counter-clockwise order (the OCC outline face of a clockwise
    polygon is flipped and its 3D solid cannot be meshed). A clockwise ring is reversed keeping
    its first point first (and a repeated closing point last); others are returned as given."""
    pts = tuple(points)
    if len(pts) < 3 or not signed_area(pts) < 0:
        return pts
    closed = len(pts) > 3 and pts[0] == pts[-1]
    body = pts[:-1] if closed else pts
    out = (body[0],) + tuple(reversed(body[1:]))
    return out + (out[0],) if closed else out


@functools.lru_cache(maxsize=64)
def outline_polygon(outline, tol: float = 1e-3):
    """The outline as a shapely polygon (mm). Arcs are approximated by points on them with
    sagitta <= ``tol``; a full ring (sector angle 2 pi) has a hole."""
    if isinstance(outline, Rectangle):
        L, W = outline.length, outline.width
        return ShapelyPolygon([(0, 0), (L, 0), (L, W), (0, W)])
    if isinstance(outline, Polygon):
        return ShapelyPolygon(outline.points)
    if isinstance(outline, AnnulusSector):
        return _sector_polygon(outline, tol)
    raise TypeError(f"unknown outline {outline!r}")


def _sector_polygon(s: AnnulusSector, tol):
    r1, r2, th = s.inner_radius, s.outer_radius, s.angle
    if th >= 2.0 * math.pi - 1e-12:
        outer = _arc_points((0, 0), r2, math.pi / 2, math.pi / 2 + 2 * math.pi, tol)[:-1]
        inner = _arc_points((0, 0), r1, math.pi / 2, math.pi / 2 + 2 * math.pi, tol)[:-1] if r1 > 0 else None
        poly = ShapelyPolygon(outer, [inner] if inner else None)
    else:
        a0, a1 = math.pi / 2 - th / 2, math.pi / 2 + th / 2
        outer = _arc_points((0, 0), r2, a0, a1, tol)
        inner = _arc_points((0, 0), r1, a1, a0, tol) if r1 > 0 else [(0.0, 0.0)]
        poly = ShapelyPolygon(outer + inner)
    if s.outer_circle is not None:
        (cx, cy), rho = circle_through(s.outer_circle)
        disk = ShapelyPolygon(_arc_points((cx, cy), rho, 0.0, 2 * math.pi, tol)[:-1])
        poly = poly.intersection(disk)
        poly = _largest_polygon(poly)
    return poly


def _largest_polygon(geom):
    if geom.geom_type == "Polygon":
        return geom
    polys = [g for g in getattr(geom, "geoms", []) if g.geom_type == "Polygon"]
    return max(polys, key=lambda g: g.area) if polys else ShapelyPolygon()


def region_box(region):
    """A region as a shapely box (infinite bounds replaced by a huge finite box) or None."""
    if region is None:
        return None
    big = 1e9
    lo = lambda v: max(v, -big)
    hi = lambda v: min(v, big)
    return shapely.box(lo(region.xmin), lo(region.ymin), hi(region.xmax), hi(region.ymax))


def clipped_outline(outline, region, tol: float = 1e-3):
    """Outline intersected with the region box (shapely geometry, possibly empty)."""
    poly = outline_polygon(outline, tol)
    box = region_box(region)
    return poly if box is None else poly.intersection(box)


# ---------------------------------------------------------------- exact areas


def outline_area(outline) -> float:
    """Exact area of the outline [mm^2] (true arcs for sectors)."""
    if isinstance(outline, Rectangle):
        return outline.length * outline.width
    if isinstance(outline, Polygon):
        return abs(ShapelyPolygon(outline.points).area)
    if isinstance(outline, AnnulusSector):
        if outline.outer_circle is None:
            return 0.5 * outline.angle * (outline.outer_radius ** 2 - outline.inner_radius ** 2)
        from .integrate import chord_integral

        return chord_integral(outline, None, origin=(0.0, 0.0), direction=(0.0, 1.0),
                              s_range=_s_range(outline, (1.0, 0.0)), weight=None)
    raise TypeError(f"unknown outline {outline!r}")


def _s_range(outline, normal):
    poly = outline_polygon(outline, 1e-6)
    xs = [normal[0] * x + normal[1] * y for x, y in poly.exterior.coords]
    return min(xs) - 1e-6, max(xs) + 1e-6


# ---------------------------------------------------------------- exact chords


def _intersect(a, b):
    out, i, j = [], 0, 0
    while i < len(a) and j < len(b):
        lo, hi = max(a[i][0], b[j][0]), min(a[i][1], b[j][1])
        if lo < hi:
            out.append((lo, hi))
        if a[i][1] < b[j][1]:
            i += 1
        else:
            j += 1
    return out


def _union(a, b):
    out = []
    for lo, hi in sorted(a + b):
        if out and lo <= out[-1][1]:
            out[-1] = (out[-1][0], max(out[-1][1], hi))
        else:
            out.append((lo, hi))
    return out


def _subtract(a, b):
    out = a
    for lo, hi in b:
        out = [iv for x0, x1 in out for iv in ((x0, min(x1, lo)), (max(x0, hi), x1)) if iv[0] < iv[1]]
    return out


def _disk(o, d, center, radius):
    rx, ry = center[0] - o[0], center[1] - o[1]
    tc = rx * d[0] + ry * d[1]
    q = radius * radius - (rx * rx + ry * ry - tc * tc)
    if q <= 0:
        return []
    h = math.sqrt(q)
    return [(tc - h, tc + h)]


def _halfplane(o, d, m):
    """{t : m . (o + t d) >= 0}."""
    a, b = m[0] * o[0] + m[1] * o[1], m[0] * d[0] + m[1] * d[1]
    if b == 0:
        return [(-INF, INF)] if a >= 0 else []
    t0 = -a / b
    return [(t0, INF)] if b > 0 else [(-INF, t0)]


def _slab(o, d, lo, hi, axis):
    a, b = o[axis], d[axis]
    if b == 0:
        return [(-INF, INF)] if lo <= a <= hi else []
    t0, t1 = (lo - a) / b, (hi - a) / b
    return [(min(t0, t1), max(t0, t1))]


def _polygon_chords(o, d, points):
    nx, ny = d[1], -d[0]
    ts = []
    m = len(points)
    for k in range(m):
        (ax, ay), (bx, by) = points[k], points[(k + 1) % m]
        da = nx * (ax - o[0]) + ny * (ay - o[1])
        db = nx * (bx - o[0]) + ny * (by - o[1])
        if (da > 0) != (db > 0):
            f = da / (da - db)
            px, py = ax + f * (bx - ax), ay + f * (by - ay)
            ts.append((px - o[0]) * d[0] + (py - o[1]) * d[1])
    ts.sort()
    return [(ts[k], ts[k + 1]) for k in range(0, len(ts) - 1, 2)]


def _sector_chords(o, d, s: AnnulusSector):
    iv = _disk(o, d, (0.0, 0.0), s.outer_radius)
    if s.inner_radius > 0:
        iv = _subtract(iv, _disk(o, d, (0.0, 0.0), s.inner_radius))
    if s.angle < 2.0 * math.pi - 1e-12:
        a0, a1 = math.pi / 2 - s.angle / 2, math.pi / 2 + s.angle / 2
        # left of the edge ray at a0, right of the edge ray at a1 (normals point inwards)
        h0 = _halfplane(o, d, (-math.sin(a0), math.cos(a0)))
        h1 = _halfplane(o, d, (math.sin(a1), -math.cos(a1)))
        wedge = _intersect(h0, h1) if s.angle <= math.pi else _union(h0, h1)
        iv = _intersect(iv, wedge)
    if s.outer_circle is not None:
        center, rho = circle_through(s.outer_circle)
        iv = _intersect(iv, _disk(o, d, center, rho))
    return iv


def chord_intervals(outline, origin, direction, region=None, t_range=None):
    """Parameter intervals ``[(t0, t1), ...]`` where ``origin + t*direction`` lies inside the
    outline (true arcs), the region box and ``t_range`` (``(t_lo, t_hi)``, may be infinite).
    ``direction`` must be a unit vector."""
    o, d = origin, direction
    if isinstance(outline, Rectangle):
        iv = _intersect(_slab(o, d, 0.0, outline.length, 0), _slab(o, d, 0.0, outline.width, 1))
    elif isinstance(outline, Polygon):
        iv = _polygon_chords(o, d, outline.points)
    elif isinstance(outline, AnnulusSector):
        iv = _sector_chords(o, d, outline)
    else:
        raise TypeError(f"unknown outline {outline!r}")
    if region is not None:
        iv = _intersect(iv, _intersect(_slab(o, d, region.xmin, region.xmax, 0),
                                       _slab(o, d, region.ymin, region.ymax, 1)))
    if t_range is not None:
        iv = _intersect(iv, [tuple(t_range)])
    return iv


def covers_point(geom, xy) -> bool:
    """True if the point lies inside or on the boundary of the shapely geometry."""
    return bool(geom.covers(Point(xy)))

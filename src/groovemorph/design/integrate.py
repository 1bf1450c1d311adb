"""Integrals over an outline of functions of one coordinate, by exact chords (true arcs):
``int w(s) L(s) ds`` where ``L(s)`` is the length of the chord at offset ``s``.

Used for areas and groove volumes of curved outlines (annulus sectors), where the
footprint is not a polygon: the groove volume is ``int depth(s) L(s) ds`` across the
groove (vertical clipping walls, so the chord does not depend on z).
"""
from __future__ import annotations

import warnings

from scipy.integrate import IntegrationWarning, quad

from ..errors import GroovemorphError

from .shapes import chord_intervals, clipped_outline


def _breakpoints(outline, region, normal, s_lo, s_hi, extra=()):
    """Offsets where L(s) may have a kink: projections of the corners of the clipped outline
    (a coarse polygon: arcs add harmless extra points) and of ``extra``."""
    geom = clipped_outline(outline, region, tol=2e-2)
    pts = []
    for poly in getattr(geom, "geoms", [geom]):
        if poly.is_empty or poly.geom_type != "Polygon":
            continue
        for ring in [poly.exterior, *poly.interiors]:
            pts.extend(normal[0] * x + normal[1] * y for x, y in ring.coords)
    pts.extend(extra)
    return sorted({p for p in pts if s_lo < p < s_hi} | {s_lo, s_hi})


def chord_integral(outline, region, origin, direction, s_range, weight=None, t_range=None,
                   kinks=()) -> float:
    """``int_{s_range} weight(s) L(s) ds`` [mm^2 * unit of weight].

    Lines run along the unit vector ``direction`` through ``origin + s*normal`` with
    ``normal = (direction_y, -direction_x)``; ``L(s)`` is the length of such a line inside
    outline, region and ``t_range`` (see :func:`shapes.chord_intervals`). ``kinks`` are
    extra offsets where ``weight`` has a kink.
    """
    d = direction
    n = (d[1], -d[0])
    o = origin

    def chord(s):
        p = (o[0] + s * n[0], o[1] + s * n[1])
        return sum(t1 - t0 for t0, t1 in chord_intervals(outline, p, d, region, t_range))

    def f(s):
        return chord(s) * (1.0 if weight is None else weight(s))

    s_lo, s_hi = s_range
    o_n = n[0] * o[0] + n[1] * o[1]
    # breakpoints are computed in absolute projections, shift to offsets from origin
    cuts = _breakpoints(outline, region, n, s_lo + o_n, s_hi + o_n,
                        [k + o_n for k in kinks])
    cuts = [c - o_n for c in cuts]
    cuts[0], cuts[-1] = s_lo, s_hi
    total = 0.0
    scale = max(abs(s_hi - s_lo), 1e-12)
    for a, b in zip(cuts[:-1], cuts[1:]):
        if b - a <= 1e-15 * scale:
            continue
        with warnings.catch_warnings():   # round-off at the tight tolerance (a radial centre far away):
            warnings.simplefilter("ignore", IntegrationWarning)   # judged by the error estimate below
            val, err = quad(f, a, b, limit=200, epsabs=1e-15 * scale * scale, epsrel=1e-13)
        if not err <= 1e-9 * abs(val) + 1e-12 * scale * scale:
            raise GroovemorphError(f"an area or groove volume of the outline did not converge (integral {val:.6g} "
                                   f"+- {err:.2g} mm^2 over offsets {a:.6g} to {b:.6g} mm); please report the design")
        total += val
    return total


def polygon_weighted_area(poly, normal, origin_offset, a, b) -> float:
    """Exact ``int_poly (a + b s) dA`` with ``s = normal . p - origin_offset`` (shapely polygon
    or multipolygon; the integrand is linear so area and centroid give it exactly)."""
    if poly.is_empty or poly.area == 0.0:
        return 0.0
    c = poly.centroid
    s_c = normal[0] * c.x + normal[1] * c.y - origin_offset
    return poly.area * (a + b * s_c)

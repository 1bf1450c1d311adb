"""Sheet outlines drawn in a vector editor: SVG or DXF file -> closed polygon in mm.

The largest closed shape in the file is the outline. Curves are flattened to points
(chord error well below 0.01 mm for sheet-sized drawings).

SVG: ``path`` (all commands: M L H V Z C S Q T A, absolute and relative), ``polygon``,
``polyline``, ``rect``, ``circle``, ``ellipse``, with ``transform`` attributes. Units: if
the root has a ``viewBox`` and a ``width`` with a unit (mm, cm, in, pt, pc, px), one user
unit is ``width / viewBox width``; otherwise (no unit, or a percentage) one user unit is
1 mm, and another unit (em, ex) is refused. The y axis is flipped
(SVG y points down) so that the bottom-left corner of the viewBox (or of the page) is the
origin and the drawing appears as seen in the editor.

DXF (needs ``ezdxf``): LWPOLYLINE, POLYLINE, SPLINE, CIRCLE, ELLIPSE in model space,
units from ``$INSUNITS`` (unitless = mm).
"""
from __future__ import annotations

import math
import re
import xml.etree.ElementTree as ET
from pathlib import Path

from ..errors import GroovemorphError
from .shapes import counter_clockwise, signed_area


class OutlineFileError(GroovemorphError):
    """An outline file that cannot be read; the message names the file."""


_MM = {"mm": 1.0, "cm": 10.0, "in": 25.4, "pt": 25.4 / 72, "pc": 25.4 / 6, "px": 25.4 / 96,
       "m": 1000.0, "q": 0.25}
_IDENTITY = (1.0, 0.0, 0.0, 1.0, 0.0, 0.0)


def read_outline(path, scale: float = 1.0) -> tuple[tuple[float, float], ...]:
    """Points (mm) of the largest closed shape in an SVG or DXF file, times ``scale``,
    counter-clockwise (drawings come either way; the 3D geometry needs counter-clockwise)."""
    path = Path(path)
    if not path.exists():
        raise OutlineFileError(f"{path}: no such file")
    if not path.is_file():
        raise OutlineFileError(f"{path}: is not a file")
    suffix = path.suffix.lower()
    if suffix == ".svg":
        try:
            rings = _svg_rings(path)
        except (ValueError, ZeroDivisionError, IndexError, KeyError, OverflowError) as exc:   # an attribute we cannot read
            raise OutlineFileError(f"{path}: cannot read the drawing ({type(exc).__name__}: {exc}); a viewBox of "
                                   "four numbers with positive size, lengths in mm, cm, in, pt, pc, px or user "
                                   "units, and transforms with their numbers are what it reads") from None
    elif suffix == ".dxf":
        rings = _dxf_rings(path)
    else:
        raise OutlineFileError(f"{path}: unknown outline file type {suffix!r} (use .svg or .dxf)")
    _check_extent(path, rings, scale)
    drawn = [r for r in (_clean(r) for r in rings) if len(r) >= 3]
    rings = [r for r in drawn if abs(signed_area(r)) > 0]
    if not rings:
        if any(_crosses_itself(r) for r in drawn):   # a symmetric bow-tie: its signed area is 0
            raise OutlineFileError(f"{path}: the closed shape crosses itself (a figure of eight or bow-tie): "
                                   "an outline must not cross itself")
        raise OutlineFileError(f"{path}: no closed path, polygon or polyline found")
    best = max(rings, key=lambda r: abs(signed_area(r)))
    holes = _inside(best, [r for r in rings if r is not best])
    if holes:
        raise OutlineFileError(f"{path}: {holes} closed shape(s) inside the outline (holes, or details drawn on it): "
                               "the outline is the largest closed shape and a sheet has no holes here; remove "
                               "them from the drawing (a ring: outline = \"annulus_sector\" with angle = \"360 deg\")")
    return counter_clockwise((x * scale, y * scale) for x, y in best)


def _check_extent(path, rings, scale) -> None:
    """Every point finite (a NaN vertex was dropped without a word: a square became a
    triangle) and within the 10 m a design may measure (a 1e300 mm path broke shapely)."""
    from .validate import MAX_LENGTH

    for ring in rings:
        for x, y in ring:
            if not (math.isfinite(x) and math.isfinite(y)):
                raise OutlineFileError(f"{path}: a point ({x:g}, {y:g}) of the drawing is not a finite number")
            if max(abs(x), abs(y)) * abs(scale) > MAX_LENGTH:
                raise OutlineFileError(f"{path}: the drawing reaches ({x * scale:.3g}, {y * scale:.3g}) mm, beyond the "
                                       f"{MAX_LENGTH:g} mm (10 m) a design may measure (its units?)")


def _inside(outer, rings) -> int:
    """How many of ``rings`` lie inside ``outer`` and are not ``outer`` itself drawn again (a fill
    and a stroke, a cut layer): within the shell shrunk by 1e-6 of its size."""
    from shapely.geometry import Polygon

    shell = Polygon(outer).buffer(0)
    tol = 1e-6 * max(shell.area, 1e-300) ** 0.5
    inner = shell.buffer(-tol)
    count = 0
    for r in rings:
        ring = Polygon(r).buffer(0)
        if ring.symmetric_difference(shell).area <= tol * shell.length:   # the outline again
            continue
        if inner.contains(ring.representative_point()):
            count += 1
    return count


def _crosses_itself(ring) -> bool:
    from shapely.geometry import LinearRing

    return not LinearRing(ring).is_simple


def _clean(ring):
    out = []
    for p in ring:
        if not out or math.hypot(p[0] - out[-1][0], p[1] - out[-1][1]) > 1e-9:
            out.append((float(p[0]), float(p[1])))
    if len(out) > 1 and math.hypot(out[0][0] - out[-1][0], out[0][1] - out[-1][1]) <= 1e-9:
        out.pop()
    return out


# ---------------------------------------------------------------- SVG


def _length_mm(text):
    """(number, unit or None) of an SVG length; (None, None) without one; ValueError when
    the text is no length ("1.2.3mm")."""
    if text is None or not text.strip():
        return None, None
    m = re.fullmatch(r"\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*([a-zA-Z%]*)\s*", text)   # "10em": 10 em
    if not m:
        raise ValueError(f"length {text!r}")
    return float(m.group(1)), (m.group(2).lower() or None)


def _compose(a, b):
    """Affine a after b (both (a b c d e f) as in SVG)."""
    a1, b1, c1, d1, e1, f1 = a
    a2, b2, c2, d2, e2, f2 = b
    return (a1 * a2 + c1 * b2, b1 * a2 + d1 * b2, a1 * c2 + c1 * d2, b1 * c2 + d1 * d2,
            a1 * e2 + c1 * f2 + e1, b1 * e2 + d1 * f2 + f1)


def _parse_transform(text):
    m = _IDENTITY
    for name, args in re.findall(r"(\w+)\s*\(([^)]*)\)", text or ""):
        v = [float(x) for x in re.findall(r"[-+]?(?:\d*\.\d+|\d+\.?)(?:[eE][-+]?\d+)?", args)]
        if name == "matrix" and len(v) == 6:
            t = tuple(v)
        elif name == "translate":
            t = (1, 0, 0, 1, v[0], v[1] if len(v) > 1 else 0.0)
        elif name == "scale":
            t = (v[0], 0, 0, v[1] if len(v) > 1 else v[0], 0, 0)
        elif name == "rotate":
            a = math.radians(v[0])
            t = (math.cos(a), math.sin(a), -math.sin(a), math.cos(a), 0, 0)
            if len(v) == 3:
                t = _compose(_compose((1, 0, 0, 1, v[1], v[2]), t), (1, 0, 0, 1, -v[1], -v[2]))
        elif name == "skewX":
            t = (1, 0, math.tan(math.radians(v[0])), 1, 0, 0)
        elif name == "skewY":
            t = (1, math.tan(math.radians(v[0])), 0, 1, 0, 0)
        else:
            continue
        m = _compose(m, t)
    return m


def _apply(m, pts):
    a, b, c, d, e, f = m
    return [(a * x + c * y + e, b * x + d * y + f) for x, y in pts]


def _svg_rings(path):
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as exc:
        raise OutlineFileError(f"{path}: not a readable SVG ({exc})") from None
    k, flip_y = 1.0, None
    vb = [float(v) for v in re.split(r"[\s,]+", root.get("viewBox", "").strip()) if v]
    w, wu = _length_mm(root.get("width"))
    h, hu = _length_mm(root.get("height"))
    for name, unit in (("width", wu), ("height", hu)):   # em, ex, a typo: no length to scale by
        if unit not in _MM and unit not in (None, "%"):
            raise OutlineFileError(f"{path}: the drawing's {name}={root.get(name)!r} is in {unit!r}, a unit "
                                   f"groovemorph does not read as a length ({', '.join(_MM)}; none or % for "
                                   "1 mm per user unit)")
    if len(vb) == 4 and w and wu in _MM:
        k = w * _MM[wu] / vb[2]
    if len(vb) == 4:
        flip_y = vb[1] + vb[3]
    elif h is not None:
        flip_y = h * (_MM[hu] if hu in _MM else 1.0) / k
    rings = []
    _walk(root, _IDENTITY, rings, path, 0.01 / k)
    top = flip_y if flip_y is not None else 0.0
    return [[(x * k, (top - y) * k) for x, y in r] for r in rings]


def _tag(el):
    return el.tag.rsplit("}", 1)[-1]


def _walk(el, m, rings, path, tol):
    tag = _tag(el)
    if tag in ("defs", "clipPath", "mask", "symbol", "marker", "pattern", "metadata"):
        return
    m = _compose(m, _parse_transform(el.get("transform")))
    f = lambda key: float(el.get(key, 0) or 0)
    if tag == "path":
        for ring, closed in _path_rings(el.get("d", ""), path, tol):
            if closed or _closes(ring):
                rings.append(_apply(m, ring))
    elif tag in ("polygon", "polyline"):
        nums = [float(v) for v in re.findall(r"[-+]?(?:\d*\.\d+|\d+\.?)(?:[eE][-+]?\d+)?", el.get("points", ""))]
        ring = list(zip(nums[0::2], nums[1::2]))
        if tag == "polygon" or _closes(ring):
            rings.append(_apply(m, ring))
    elif tag == "rect":
        x, y, w, h = f("x"), f("y"), f("width"), f("height")
        rings.append(_apply(m, [(x, y), (x + w, y), (x + w, y + h), (x, y + h)]))
    elif tag in ("circle", "ellipse"):
        rx = f("r") if tag == "circle" else f("rx")
        ry = f("r") if tag == "circle" else f("ry")
        # (at most 4096 points: a 1e9 mm circle made millions and hung; its size is refused after)
        n = min(4096, max(16, int(math.ceil(math.pi / math.acos(max(-1.0, 1 - tol / max(rx, ry, tol)))))))
        rings.append(_apply(m, [(f("cx") + rx * math.cos(2 * math.pi * i / n),
                                 f("cy") + ry * math.sin(2 * math.pi * i / n)) for i in range(n)]))
    for child in el:
        _walk(child, m, rings, path, tol)


def _closes(ring):
    return len(ring) > 2 and math.hypot(ring[0][0] - ring[-1][0], ring[0][1] - ring[-1][1]) < 1e-9


_TOKEN = re.compile(r"[MmLlHhVvCcSsQqTtAaZz]|[-+]?(?:\d*\.\d+|\d+\.?)(?:[eE][-+]?\d+)?")


def _path_rings(d, path, tol):
    """Subpaths of an SVG path as (points, closed)."""
    from .svg_path import flatten_path

    try:
        return flatten_path(_TOKEN.findall(d), tol)
    except IndexError:
        raise OutlineFileError(f"{path}: cannot read path data (it ends in the middle of a command)") from None
    except ValueError as exc:
        raise OutlineFileError(f"{path}: cannot read path data ({exc})") from None


# ---------------------------------------------------------------- DXF


_DXF_UNITS = {0: 1.0, 1: 25.4, 2: 304.8, 4: 1.0, 5: 10.0, 6: 1000.0, 8: 25.4e-6, 9: 25.4e-3,
              10: 914.4, 13: 1e-3, 14: 100.0}


def _dxf_rings(path):
    from .validate import MAX_LENGTH

    try:
        import ezdxf
        from ezdxf import path as ezpath
    except ImportError:
        raise OutlineFileError(f"{path}: reading DXF outlines needs the ezdxf package: "
                               f"pip install ezdxf") from None
    try:
        doc = ezdxf.readfile(str(path))
    except Exception as exc:  # ezdxf raises IOError or DXFStructureError
        raise OutlineFileError(f"{path}: not a readable DXF file ({type(exc).__name__}: {exc})") from None
    code = int(doc.header.get("$INSUNITS", 0) or 0)
    if code not in _DXF_UNITS:
        raise OutlineFileError(f"{path}: $INSUNITS = {code}, a drawing unit groovemorph does not read (known: "
                               f"{', '.join(str(c) for c in sorted(_DXF_UNITS))}; 0 = unitless, read as mm, 4 = mm)")
    k = _DXF_UNITS[code]
    rings = []
    for e in doc.modelspace().query("LWPOLYLINE POLYLINE SPLINE CIRCLE ELLIPSE"):
        try:
            shape = ezpath.make_path(e)
        except Exception:  # unsupported entity flavour: skip it
            continue
        reach = max((max(abs(v.x), abs(v.y)) for v in shape.control_vertices()), default=0.0) * k
        if not math.isfinite(reach) or reach > MAX_LENGTH:   # flattening it to 2 um would never end
            raise OutlineFileError(f"{path}: a {e.dxftype()} reaches {reach:.3g} mm from the origin, beyond the "
                                   f"{MAX_LENGTH:g} mm (10 m) a design may measure (its units?)")
        try:
            pts = [(v.x * k, v.y * k) for v in shape.flattening(distance=0.002 / k)]
        except Exception:  # unsupported entity flavour: skip it
            continue
        closed = e.dxftype() in ("CIRCLE", "ELLIPSE") or bool(getattr(e, "closed", False)) \
            or bool(getattr(e, "is_closed", False)) or _closes(pts)
        if closed:
            rings.append(pts)
    return rings

"""Flat-pack savings (Applications: "59 to 86 %" space saved, "up to 60 %" for a helix).

The packing volume of a piece is measured three ways, all in mm^3:

- ``aabb``: the axis-aligned bounding box in the results' frame;
- ``obb``:  the minimum-volume oriented bounding box (trimesh's search over the convex
  hull's face directions, exact whenever a box face lies on a hull face -- true for plates
  and prisms; never reported larger than the aabb);
- ``hull``: the convex hull (the tightest a rigid piece can claim; no box packs it so well).

The saving of packing the flat (as-made) sheet instead of the morphed shape is, for each
measure, ``saving = 1 - V_flat / V_morphed`` (a fraction; x100 for %): 0.8 means the flat
pieces need 80 % less space than the morphed ones. It is negative if the morphed shape
packs tighter than the flat one.

The morphed shape of a results folder is swollen (or shrunk): its material occupies J times
the as-made volume, and a sheet that only swells, without morphing, already "saves"
1 - 1/J. ``saving_equal_volume = 1 - V_flat / (V_morphed / J)`` compares the two shapes at
the same amount of material -- our reading of the paper's comparison of flat with morphed
shapes (Applications: "based on volumetric calculations comparing flat shapes with morphed
shapes", without a definition; the plain ``saving`` is the other reading) -- where J is the material volume ratio of the two meshes
(``volume_ratio``; a 2D plane-strain section's area ratio, its width unchanged; a free-width
section's, since 0.8.1, with its width stretch F33 from the frames' ``width_stretch``, by which it is
also extruded).
"""
from __future__ import annotations

import dataclasses
import os
from dataclasses import dataclass

import numpy as np

from ..errors import GroovemorphError
from ..units import is_finite_real

MEASURES = ("aabb", "obb", "hull")


@dataclass(frozen=True)
class PackingVolumes:
    """Packing volumes [mm^3] of one point cloud and the box extents [mm] (sorted, largest first)."""

    aabb: float
    obb: float
    hull: float
    aabb_extents: tuple[float, float, float]
    obb_extents: tuple[float, float, float]

    def to_dict(self) -> dict:
        return {"aabb_mm3": self.aabb, "obb_mm3": self.obb, "hull_mm3": self.hull,
                "aabb_extents_mm": list(self.aabb_extents), "obb_extents_mm": list(self.obb_extents)}


@dataclass(frozen=True)
class PackSaving:
    """Flat vs morphed packing volumes, ``saving[m] = 1 - flat.m / morphed.m`` per measure and,
    given the material volume ratio J (morphed / flat), ``saving_equal_volume[m] = 1 - flat.m
    / (morphed.m / J)`` (module docstring); without J it is empty."""

    flat: PackingVolumes
    morphed: PackingVolumes
    saving: dict
    #: where the shapes came from (results folder, frame files and times, width used)
    source: dict
    volume_ratio: float | None = None
    saving_equal_volume: dict = dataclasses.field(default_factory=dict)

    def to_dict(self) -> dict:
        return {"flat": self.flat.to_dict(), "morphed": self.morphed.to_dict(),
                "saving": dict(self.saving),
                "saving_percent": {m: 100.0 * v for m, v in self.saving.items()},
                "volume_ratio": self.volume_ratio,
                "saving_equal_volume": dict(self.saving_equal_volume),
                "saving_equal_volume_percent": {m: 100.0 * v for m, v in self.saving_equal_volume.items()},
                **self.source}


def packing_volumes(points) -> PackingVolumes:
    """Packing volumes of a 3D point cloud ``points`` (n, 3) [mm]."""
    from scipy.spatial import ConvexHull, QhullError
    from trimesh.bounds import oriented_bounds

    pts = np.asarray(points, float)
    if pts.ndim != 2 or pts.shape[1] != 3 or len(pts) < 4 or not np.all(np.isfinite(pts)):
        raise GroovemorphError(f"packing volume needs at least 4 finite 3D points, got shape {pts.shape}")
    ext = np.ptp(pts, axis=0)
    aabb = float(np.prod(ext))
    try:
        hull = ConvexHull(pts)
    except QhullError:
        raise GroovemorphError("packing volume: the points are flat (no thickness); cannot make a 3D hull") from None
    corners = pts[hull.vertices]
    _, obb_ext = oriented_bounds(corners, angle_digits=6)
    obb = float(np.prod(obb_ext))
    if obb > aabb:
        obb, obb_ext = aabb, ext
    return PackingVolumes(aabb=aabb, obb=obb, hull=float(hull.volume),
                          aabb_extents=tuple(sorted(map(float, ext), reverse=True)),
                          obb_extents=tuple(sorted(map(float, obb_ext), reverse=True)))


def pack_saving(flat_points, morphed_points, source: dict | None = None,
                volume_ratio: float | None = None) -> PackSaving:
    """Packing volumes of the flat and the morphed point clouds (n, 3) [mm] and the savings;
    ``volume_ratio``: the morphed material volume over the flat one (J), for the saving at
    equal volume."""
    flat = packing_volumes(flat_points)
    morphed = packing_volumes(morphed_points)
    saving = {m: 1.0 - getattr(flat, m) / getattr(morphed, m) for m in MEASURES}
    equal = {}
    if volume_ratio is not None:
        if not (np.isfinite(volume_ratio) and volume_ratio > 0):
            raise GroovemorphError(f"packing volume: material volume ratio {volume_ratio!r} must be positive")
        equal = {m: 1.0 - getattr(flat, m) * volume_ratio / getattr(morphed, m) for m in MEASURES}
    return PackSaving(flat=flat, morphed=morphed, saving=saving, source=dict(source or {}),
                      volume_ratio=None if volume_ratio is None else float(volume_ratio), saving_equal_volume=equal)


def material_volume_ratio(mesh, displacement, width_stretch=None) -> float | None:
    """Material volume (3D: tetrahedra; 2D: triangle area, times the mean of ``width_stretch``
    F33 at its corners for a free-width section) of the deformed mesh over the reference one,
    from the cells' corner vertices; None without such cells."""
    pts = np.asarray(mesh.points, float)
    cur = pts + np.asarray(displacement, float)[:, :pts.shape[1]]
    cells = mesh.cells_dict
    for kind, corners in (("tetra10", 4), ("tetra", 4), ("triangle6", 3), ("triangle", 3)):
        if kind not in cells:
            continue
        c = np.asarray(cells[kind])[:, :corners]
        if corners == 4:
            def size(x):
                a, b, d = (x[c[:, i]][:, :3] - x[c[:, 0]][:, :3] for i in (1, 2, 3))
                return np.abs(np.einsum("ij,ij->i", a, np.cross(b, d))).sum() / 6.0
        else:
            def size(x, stretch=None):
                a, b = (x[c[:, i]][:, :2] - x[c[:, 0]][:, :2] for i in (1, 2))
                area = 0.5 * np.abs(a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0])
                return (area if stretch is None else area * np.asarray(stretch, float)[c].mean(axis=1)).sum()
        v0 = size(pts)
        if not v0 > 0:
            return None
        return float((size(cur) if width_stretch is None or corners == 4 else size(cur, width_stretch)) / v0)
    return None


# --- results folders --------------------------------------------------------------------

def _frames(results_dir):
    from ..io.frames import read_pvd

    pvd = os.path.join(results_dir, "fields.pvd")
    if os.path.exists(pvd):
        frames = sorted(read_pvd(pvd))
    else:
        names = sorted(f for f in os.listdir(results_dir) if f.startswith("fields_") and f.endswith(".vtu"))
        frames = [(float("nan"), f) for f in names]
    if not frames:
        raise GroovemorphError(f"{results_dir}: no VTU frames (fields.pvd / fields_NNNNN.vtu)")
    return frames


def _summary(results_dir) -> dict:
    from ..analysis.results import read_summary

    return read_summary(results_dir) or {}


def _sheet_size(results_dir, summary):
    """(length, width) [mm] of a rectangular sheet (None otherwise) and the symmetry flags
    (x, y) of the model, from design.toml, else summary.json's "design" tables."""
    from ..design.io import from_dict, load

    path = os.path.join(results_dir, "design.toml")
    if os.path.exists(path):
        design = load(path)
    elif summary.get("design"):
        design = from_dict(summary["design"])
    else:
        return None, None, (False, False)
    outline = design.sheet.outline
    return (getattr(outline, "length", None), getattr(outline, "width", None),
            (bool(design.symmetry.x), bool(design.symmetry.y)))


def _mirror(points, axis, plane):
    """``points`` and their mirror images in the plane x_axis = ``plane``."""
    mirrored = points.copy()
    mirrored[:, axis] = 2.0 * plane - mirrored[:, axis]
    return np.vstack([points, mirrored])


def _extrude(section_points, width):
    """2D section points (x, z, 0) -> 3D (x, y, z) at y = 0 and y = width (a number, or one per
    point: a free-width section's width times its stretch F33 there)."""
    x, z = section_points[:, 0], section_points[:, 1]
    zero = np.zeros_like(x)
    return np.vstack([np.column_stack([x, zero, z]), np.column_stack([x, zero + width, z])])


def _frame_index(frames, frame, summary, results_dir) -> int:
    """Index into ``frames`` of "last", "first", "peak" (nearest to time_of_peak_s) or an int."""
    if frame == "last":
        return len(frames) - 1
    if frame == "first":
        return 0
    if frame == "peak":
        t_peak = summary.get("time_of_peak_s")
        if t_peak is None:
            raise GroovemorphError(f"{results_dir}: summary.json has no time_of_peak_s for --frame peak")
        from ..analysis.results import nearest_frame

        return nearest_frame([t for t, _ in frames], t_peak, str(results_dir))
    try:
        index = int(frame)
    except (TypeError, ValueError):
        index = _frame_at_time(frames, frame)
    if index is None or not -len(frames) <= index < len(frames):
        raise GroovemorphError(f"frame {frame!r}: expected last, first, peak, an index "
                               f"in [-{len(frames)}, {len(frames) - 1}] or a time with its unit (e.g. 300s)")
    return index % len(frames)


def _frame_at_time(frames, frame) -> int | None:
    """The frame nearest a time with its unit ("482 s", "8 min"), as analyze --time takes it; None
    for what is no time; a time outside the frames' is an error (analysis.results.nearest_frame)."""
    from ..analysis.results import nearest_frame
    from ..units import parse

    if not isinstance(frame, str):
        return None
    try:
        t = parse(frame, "time", "frame")
    except GroovemorphError:
        return None
    return nearest_frame([ft for ft, _ in frames], t, f"frame {frame!r}")


def pack_results(results_dir, frame="last", width: float | None = None) -> PackSaving:
    """Flat-pack saving of a results folder (format: see the results-folder docs).

    Flat shape: the reference (as-made) points of the first VTU frame. Morphed shape: the
    deformed points (points + displacement) of ``frame``: "last" (default), "first",
    "peak" (the frame nearest summary.json's time_of_peak_s), an integer index or a time with
    its unit ("300 s": the nearest frame).
    A 2D section is extruded by the sheet ``width`` [mm] (default: from design.toml /
    summary.json) times its width stretch: 1 in plane strain, the frames' ``width_stretch``
    F33 for a free-width section (refused for free-width folders made before 0.8.1, whose
    frames lack it). Half or
    quarter models (design symmetry x/y) are mirrored about x = L/2, y = W/2 first.
    """
    results_dir = os.fspath(results_dir)
    from ..design.validate import MAX_LENGTH, MIN_FEATURE

    if width is not None and not (is_finite_real(width) and MIN_FEATURE <= width <= MAX_LENGTH):
        raise GroovemorphError(f"packing volume: sheet width = {width!r} mm must be a length from "
                               f"{MIN_FEATURE:g} mm (1 um) to {MAX_LENGTH:g} mm (10 m)")
    if not os.path.isdir(results_dir):
        raise GroovemorphError(f"{results_dir}: not a results folder")
    frames = _frames(results_dir)
    summary = _summary(results_dir)
    index = _frame_index(frames, frame, summary, results_dir)
    from ..io.frames import read_vtu

    first = read_vtu(os.path.join(results_dir, frames[0][1]))
    chosen = read_vtu(os.path.join(results_dir, frames[index][1]))
    if "displacement" not in chosen.point_data:
        raise GroovemorphError(f"{frames[index][1]}: no 'displacement' point data")
    flat = np.asarray(first.points, float)
    morphed = np.asarray(chosen.points, float) + np.asarray(chosen.point_data["displacement"], float)[:, :3]
    dim = summary.get("dim") or (2 if not {"tetra", "tetra10"} & set(chosen.cells_dict) else 3)
    length, sheet_width, (sym_x, sym_y) = _sheet_size(results_dir, summary)
    if dim == 3 and width is not None:   # (it was ignored without a word)
        raise GroovemorphError(f"{results_dir}: a 3D result has its own width; the sheet width (--width) "
                               "extrudes 2D sections only")
    if dim == 2:
        width = width if width is not None else sheet_width
        if width is None:
            raise GroovemorphError(f"{results_dir}: a 2D section needs the sheet width to extrude "
                                   "(none in design.toml/summary.json; pass it)")
        stretch = chosen.point_data.get("width_stretch")   # a free-width section (else plane strain: 1)
        if stretch is None and ((summary.get("solver") or {}).get("discretization") or {}).get("width") == "free":
            raise GroovemorphError(f"{results_dir}: a free-width section made before groovemorph 0.8.1, whose frames "
                                   "do not record the width stretch F33: rerun it to pack it")
        flat, morphed = _extrude(flat, width), _extrude(morphed, width * (1.0 if stretch is None else np.asarray(stretch)))
    mirror_y = sym_y and dim == 3          # a 2D section has no y
    for on, axis, size in ((sym_x, 0, length), (mirror_y, 1, sheet_width)):
        if not on:
            continue
        if size is None:
            raise GroovemorphError(f"{results_dir}: a half/quarter model needs a rectangular sheet to mirror")
        flat, morphed = _mirror(flat, axis, 0.5 * size), _mirror(morphed, axis, 0.5 * size)
    t = frames[index][0]
    source = {"results_dir": os.path.abspath(results_dir), "dim": int(dim),
              "flat_frame": frames[0][1], "morphed_frame": frames[index][1],
              "morphed_time_s": t if np.isfinite(t) else None, "width_mm": width if dim == 2 else None,
              # the run's status (failed/interrupted: the shape of an unfinished run; None: no summary.json)
              "run_status": summary.get("status"), "run_error": summary.get("error"),
              "mirrored": {"x": bool(sym_x), "y": bool(mirror_y)}}
    ratio = material_volume_ratio(chosen, chosen.point_data["displacement"], chosen.point_data.get("width_stretch"))
    return pack_saving(flat, morphed, source, volume_ratio=ratio)

"""Read a results folder written by ``groovemorph simulate`` (format: docs/results.md): pure
reading, no solver. Frames come from fields.pvd + fields_NNNNN.vtu (meshio)."""
from __future__ import annotations

import csv
import json
import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import GroovemorphError
from ..units import is_real

__all__ = ["ResultsError", "Frame", "Results", "open_results", "read_pvd", "load_frame",
           "read_curvature_csv", "read_summary", "read_design"]


class ResultsError(GroovemorphError):
    """A results folder that is missing, incomplete or unreadable."""


@dataclass(frozen=True)
class Frame:
    """One time of a result: reference ``points`` (N, 3) [mm] (2D: (x, z, 0)), ``cells``
    {"triangle"|"tetra": (M, k) int}, ``point_data`` {name: (N,) or (N, 3)}, time [s].
    Frames with quadratic cells (since 0.4) also hold "triangle6"|"tetra10" (corners, then
    edge midpoints, io/frames.py), and "triangle"|"tetra" are their corners. ``path``: the VTU
    file; the results folder or None for a Result's in-memory frame (``Result.final_frame``)."""

    time: float
    points: np.ndarray
    cells: dict
    point_data: dict
    path: Path | None

    @property
    def displacement(self) -> np.ndarray:
        u = self.point_data.get("displacement")
        if u is None:
            raise ResultsError(f"{self.path.name if self.path else 'frame'}: no 'displacement' point data")
        return np.asarray(u, dtype=float).reshape(len(self.points), -1)

    @property
    def deformed(self) -> np.ndarray:
        u = self.displacement
        return self.points + np.pad(u, ((0, 0), (0, self.points.shape[1] - u.shape[1])))


@dataclass(frozen=True)
class Results:
    """An opened results folder: ``frames`` [(time s, vtu path)] sorted by time, ``summary``
    (dict or None), ``design`` (a Design if groovemorph.design.load reads it, else the TOML
    dict, or None), ``dim`` (2, 3 or None)."""

    path: Path
    frames: list
    summary: dict | None
    design: object | None
    dim: int | None = None
    notes: list = field(default_factory=list)

    def frame(self, index: int | None = None, time: float | None = None) -> Frame:
        """Frame by index (default: last; negative from the end) or the one nearest ``time`` [s]
        (:meth:`frame_index`: a time outside the frames is a ResultsError naming their range,
        as an index outside them is)."""
        if not self.frames:
            raise ResultsError(f"{self.path}: no frames in fields.pvd")
        if time is not None:
            index = self.frame_index(time)
        elif index is None:
            index = len(self.frames) - 1
        n = len(self.frames)
        if not (is_real(index) and float(index).is_integer() and -n <= index < n):
            raise ResultsError(f"{self.path}: frame {index!r}: the folder has {n} frames (0 to {n - 1})")
        t, p = self.frames[int(index)]
        return load_frame(p, t)

    def frame_index(self, time: float | None = None) -> int:
        """Index of the frame nearest ``time`` [s] (None: the last). A time outside the frames'
        range (beyond 1e-8 of it: fields.pvd keeps 9 digits) is a ResultsError naming the
        range: the nearest frame would silently be another time."""
        if not self.frames:
            raise ResultsError(f"{self.path}: no frames in fields.pvd")
        if time is None:
            return len(self.frames) - 1
        if not is_real(time):   # "10 s" from a notebook: the API takes seconds
            raise ResultsError(f"time {time!r}: a number of seconds (the Python API takes s; the CLI's --time takes '10 s')")
        return nearest_frame(self.times, time, str(self.path))

    @property
    def times(self) -> np.ndarray:
        return np.array([t for t, _ in self.frames], dtype=float)


def nearest_frame(times, time: float, where: str) -> int:
    """Index of the time in ``times`` (sorted, s) nearest ``time`` [s]. A time outside their
    range (beyond 1e-8 of it: fields.pvd keeps 9 digits) is a ResultsError naming the range
    (``where``: what the frames are of): the nearest frame would silently be another time."""
    t = np.asarray(times, dtype=float)
    slack = 1e-8 * max(1.0, float(np.abs(t).max()))
    if not math.isfinite(time) or time < t[0] - slack or time > t[-1] + slack:
        raise ResultsError(f"{where}: t = {time:.6g} s is outside the run's frames, t = {t[0]:.6g} s to {t[-1]:.6g} s")
    return int(np.argmin(np.abs(t - time)))


def read_pvd(path) -> list[tuple[float, Path]]:
    """[(time [s], vtu path)] of a ParaView collection file, sorted by time."""
    path = Path(path)
    try:
        root = ET.parse(path).getroot()
    except (OSError, ET.ParseError) as exc:
        raise ResultsError(f"{path}: cannot read ({exc})") from None
    out = []
    for ds in root.iter("DataSet"):
        f = ds.get("file")
        if f is None:
            continue
        try:
            t = float(ds.get("timestep", "nan"))
        except ValueError:
            raise ResultsError(f"{path}: bad timestep {ds.get('timestep')!r} for {f}") from None
        out.append((t, (path.parent / f)))
    out.sort(key=lambda x: x[0])
    return out


def with_corner_cells(cells: dict) -> dict:
    """``cells`` with the corners of quadratic cells as linear cells too (frames since 0.4)."""
    cells = dict(cells)
    for quadratic, linear, k in (("triangle6", "triangle", 3), ("tetra10", "tetra", 4)):
        if quadratic in cells and linear not in cells:
            cells[linear] = cells[quadratic][:, :k]
    return cells


def load_frame(vtu_path, time: float = math.nan) -> Frame:
    """Read one VTU frame with meshio."""
    from ..io.frames import read_vtu

    vtu_path = Path(vtu_path)
    try:
        m = read_vtu(vtu_path)
    except GroovemorphError as exc:
        raise ResultsError(str(exc)) from None
    cells = {}
    for block in m.cells:
        cells[block.type] = np.concatenate([cells[block.type], block.data]) if block.type in cells else block.data
    cells = with_corner_cells(cells)
    pts = np.asarray(m.points, dtype=float)
    if pts.shape[1] == 2:
        pts = np.column_stack([pts, np.zeros(len(pts))])
    return Frame(float(time), pts, cells, {k: np.asarray(v) for k, v in m.point_data.items()}, vtu_path)


#: a most negative curvature counts as the bending reversed only beyond this fraction of the
#: peak: below it, it is the round-off and mesh noise of a strip near flat (the start, the
#: flattened end of a swell), not a reversal; the paper's reversals are a third of the peak and
#: more (the demo: -0.0162 against 0.0514 /mm)
REVERSAL_FRACTION = 0.05


def bending_reversed(summary: dict) -> bool:
    """True when the run's most negative curvature is below -REVERSAL_FRACTION x its peak."""
    k, peak = summary.get("min_curvature_per_mm"), summary.get("peak_curvature_per_mm")
    if k is None or not k < 0:
        return False
    return peak is None or peak <= 0 or -k > REVERSAL_FRACTION * peak


def read_summary(path) -> dict | None:
    """summary.json as a dict (None if absent)."""
    f = Path(path) / "summary.json"
    if not f.exists():
        return None
    try:
        s = json.loads(f.read_text())
    except (OSError, ValueError) as exc:   # ValueError: not JSON, not UTF-8 text
        raise ResultsError(f"{f}: cannot read ({exc})") from None
    bad = _summary_problems(s)
    if bad:
        raise ResultsError(f"{f}: {bad} (a damaged file? simulate writes it)")
    return s


#: summary.json entries the readers use, with what they must be (None always allowed)
_SUMMARY_NUMBERS = ("time_of_peak_s", "time_of_min_s", "peak_curvature_per_mm", "min_curvature_per_mm",
                    "final_curvature_per_mm", "end_time_s", "reached_time_s")


def _summary_problems(s) -> str | None:
    """What makes a summary.json unusable to the readers (pack, analyze), or None."""
    if not isinstance(s, dict):
        return f"a {type(s).__name__}, not a JSON object"
    if s.get("dim") not in (None, 2, 3) or isinstance(s.get("dim"), bool):
        return f"dim = {s.get('dim')!r} is not 2 or 3"
    for key in ("solver", "design", "material"):
        if s.get(key) is not None and not isinstance(s[key], dict):
            return f"{key} = {s[key]!r} is not a table"
    for key in _SUMMARY_NUMBERS:
        v = s.get(key)
        if v is not None and not (is_real(v) and math.isfinite(v)):
            return f"{key} = {v!r} is not a finite number"
    return None


def read_curvature_csv(path) -> dict | None:
    """curvature.csv as {column: float array} (None if absent)."""
    f = Path(path) / "curvature.csv"
    if not f.exists():
        return None
    with open(f, newline="") as fh:
        rows = list(csv.DictReader(fh))
    if not rows:
        return {}
    out = {}
    for key in rows[0]:
        try:
            out[key] = np.array([float(r[key]) if r[key] not in ("", None) else math.nan for r in rows])
        except ValueError:
            raise ResultsError(f"{f}: column {key!r} is not numeric") from None
    return out


def read_design(path):
    """design.toml via groovemorph.design.load if that exists and accepts it, else the raw
    TOML dict (None if absent). Returns (design, note) where note says why it fell back."""
    import tomllib

    f = Path(path) / "design.toml"
    if not f.exists():
        return None, None
    try:
        from ..design import load
    except ImportError:
        load = None
    if load is not None:
        try:
            return load(f), None
        except GroovemorphError as exc:
            note = f"design.toml not loadable as a Design ({exc}); using the raw table"
        except Exception as exc:  # pragma: no cover - defensive
            note = f"design.toml: {type(exc).__name__}: {exc}; using the raw table"
    else:
        note = None
    try:
        with open(f, "rb") as fh:
            return tomllib.load(fh), note
    except (OSError, tomllib.TOMLDecodeError) as exc:
        raise ResultsError(f"{f}: cannot read ({exc})") from None


def open_results(path) -> Results:
    """Open a results folder: frames from fields.pvd (if present), summary.json, design.toml."""
    path = Path(path)
    if not path.is_dir():
        raise ResultsError(f"{path}: not a results folder (no such directory)")
    pvd = path / "fields.pvd"
    frames = read_pvd(pvd) if pvd.exists() else []
    missing = [str(p.name) for _, p in frames if not p.exists()]
    if missing:
        raise ResultsError(f"{pvd}: lists missing frame files: {', '.join(missing[:3])}")
    summary = read_summary(path)
    design, note = read_design(path)
    notes = [note] if note else []
    frames = _without_a_torn_last_frame(frames, summary, notes)
    dim = summary.get("dim") if isinstance(summary, dict) else None
    return Results(path, frames, summary, design, dim, notes)


def _ends_whole(path) -> bool:
    """True when the VTU file ends with its closing tag (a file cut off while written does not)."""
    try:
        with open(path, "rb") as f:
            f.seek(0, 2)
            f.seek(max(0, f.tell() - 64))
            return f.read().rstrip().endswith(b"</VTKFile>")
    except OSError:
        return False


def _without_a_torn_last_frame(frames, summary, notes) -> list:
    """``frames`` without its last one when a run that did not finish (no summary.json, or a
    status other than ok: killed while writing) left it unreadable, with a note; a finished
    run's frames are kept, an unreadable one is then an error where it is read."""
    from ..io.frames import read_vtu

    finished = isinstance(summary, dict) and summary.get("status") == "ok"
    if finished or not frames or _ends_whole(frames[-1][1]):   # (a whole file is not parsed twice)
        return frames
    try:
        read_vtu(frames[-1][1])
    except GroovemorphError as exc:
        notes.append(f"left out the last frame, t = {frames[-1][0]:.6g} s: {exc} (the run stopped while writing "
                     "it; --resume rewrites it)")
        return frames[:-1]
    return frames

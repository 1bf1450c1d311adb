"""Conical frustum model of an annulus sector with radial grooves (Results Eqs. 2-6, Fig. 4).

Eq. 2   kappa_b = A(t) / (g + w)        strip bending vs groove period (Fig. 4B)
Eq. 3   g + w = s dtheta  =>  kappa_b = A(t) / (dtheta s)   at slant height (radius) s
Eq. 4   kappa_c = tan(alpha) / s        non-zero principal curvature of a cone
Eq. 5   kappa_b = kappa_c  =>  tan(alpha) = A(t) / dtheta
Eq. 6   h = (s2 - s1) sin(alpha)        frustum height from inner/outer radii s1 < s2

alpha is the angle between a generator and the base plane (so the cone's half apex angle
is pi/2 - alpha). The flat sector keeps its lengths (a cone is developable), so a sector
of angle theta_a wraps theta_a / cos(alpha) about the axis (a closed cone at 2 pi).

A(t) [-] (rad: a curvature times a length) is fitted from strip simulations over gaps
for one material and one groove cross-section (w, d, h): :func:`fit_A` for one time,
:func:`fit_A_table` for a time series. :class:`ATable` stores the series; ``save_A_table``
and ``load_A_table`` keep many of them in one JSON file keyed by material + groove.
"""
from __future__ import annotations

import json
import math
import os
from dataclasses import asdict, dataclass

import numpy as np

from ..errors import GroovemorphError


@dataclass(frozen=True)
class ConePrediction:
    """Frustum of Eqs. 3-6. Lengths in mm, angles in rad, curvatures in 1/mm."""

    A: float                  #: A(t) of Eq. 2 [-]
    angle_period: float       #: dtheta [rad]
    inner_radius: float       #: s1 [mm]
    outer_radius: float       #: s2 [mm]
    cone_angle: float         #: alpha = atan(A / dtheta) (Eq. 5) [rad]
    height: float             #: h = (s2 - s1) sin(alpha) (Eq. 6) [mm]
    curvature_inner: float    #: kappa_b = A / (dtheta s1) (Eq. 3) [1/mm]
    curvature_outer: float    #: kappa_b = A / (dtheta s2) [1/mm]
    period_inner: float       #: g + w = s1 dtheta at the inner radius [mm]
    period_outer: float       #: g + w = s2 dtheta at the outer radius [mm]

    def wrap_angle(self, sector_angle: float) -> float:
        """Angle [rad] about the cone axis covered by a flat sector of ``sector_angle``
        theta_a [rad]: theta_a / cos(alpha) (lengths are kept); at most a full turn
        (:func:`check_wrap`)."""
        return check_wrap(sector_angle, self.cone_angle, "cone model")

    def to_dict(self) -> dict:
        return {
            "A": self.A,
            "angle_period_deg": math.degrees(self.angle_period),
            "inner_radius_mm": self.inner_radius,
            "outer_radius_mm": self.outer_radius,
            "cone_angle_deg": math.degrees(self.cone_angle),
            "height_mm": self.height,
            "curvature_inner_per_mm": self.curvature_inner,
            "curvature_outer_per_mm": self.curvature_outer,
            "period_inner_mm": self.period_inner,
            "period_outer_mm": self.period_outer,
        }


def check_wrap(sector_angle: float, cone_angle: float, where: str) -> float:
    """The wrap angle theta_a / cos(alpha) [rad] of a flat sector of ``sector_angle`` on a cone
    of ``cone_angle`` alpha (lengths are kept: a circle of radius s becomes one of s cos alpha);
    a GroovemorphError if the sector angle is not positive or the sector would wrap more than
    a full turn, overlapping itself (the cone closes at 360 cos(alpha) deg)."""
    if not (math.isfinite(sector_angle) and sector_angle > 0):
        raise GroovemorphError(f"{where}: sector angle {math.degrees(sector_angle):.6g} deg must be positive")
    wrap = sector_angle / math.cos(cone_angle)
    if wrap > 2 * math.pi * (1 + 1e-9):
        raise GroovemorphError(
            f"{where}: a {math.degrees(sector_angle):.6g} deg sector wraps {math.degrees(wrap):.6g} deg about the "
            f"axis of a {math.degrees(cone_angle):.4g} deg cone, more than a full turn (it would overlap itself); "
            f"the cone closes at 360 cos(alpha) = {360 * math.cos(cone_angle):.4g} deg")
    return wrap


def _check_radii(s1, s2, problems):
    if not (math.isfinite(s1) and math.isfinite(s2) and 0.0 < s1 < s2):
        problems.append(f"radii must satisfy 0 < inner ({s1!r} mm) < outer ({s2!r} mm)")


def predict_cone(A: float, angle_period: float, inner_radius: float, outer_radius: float) -> ConePrediction:
    """Forward model, Eqs. 3-6: cone angle and height from A(t) [-], the angle period
    dtheta [rad] of the radial grooves and the sector radii s1 < s2 [mm]."""
    problems = []
    if not (math.isfinite(A) and A >= 0):
        problems.append(f"A = {A!r} must be a non-negative number")
    if not (math.isfinite(angle_period) and 0 < angle_period < math.pi):
        problems.append(f"angle period = {math.degrees(angle_period):.6g} deg must lie in (0, 180) deg")
    _check_radii(inner_radius, outer_radius, problems)
    if problems:
        raise GroovemorphError("cone model: " + "; ".join(problems))
    alpha = math.atan(A / angle_period)                                  # Eq. 5
    return ConePrediction(
        A=A, angle_period=angle_period, inner_radius=inner_radius, outer_radius=outer_radius,
        cone_angle=alpha, height=(outer_radius - inner_radius) * math.sin(alpha),   # Eq. 6
        curvature_inner=A / (angle_period * inner_radius),               # Eq. 3
        curvature_outer=A / (angle_period * outer_radius),
        period_inner=inner_radius * angle_period, period_outer=outer_radius * angle_period,
    )


def angle_period_for(A: float, *, cone_angle: float | None = None, height: float | None = None,
                     inner_radius: float | None = None, outer_radius: float | None = None) -> float:
    """Inverse model: the angle period dtheta [rad] that gives a target ``cone_angle``
    alpha [rad] (Eq. 5: dtheta = A / tan(alpha)) or a target frustum ``height`` [mm]
    between ``inner_radius`` and ``outer_radius`` [mm] (Eq. 6: sin(alpha) = h / (s2 - s1))."""
    if (cone_angle is None) == (height is None):
        raise GroovemorphError("cone model: give exactly one target, a cone angle or a height")
    if not (math.isfinite(A) and A > 0):
        raise GroovemorphError(f"cone model: A = {A!r} must be positive to reach a non-flat target")
    if height is not None:
        problems = []
        if inner_radius is None or outer_radius is None:
            raise GroovemorphError("cone model: a target height needs the inner and outer radius")
        _check_radii(inner_radius, outer_radius, problems)
        if not problems and not (math.isfinite(height) and 0 < height < outer_radius - inner_radius):
            problems.append(f"target height {height!r} mm must lie in (0, s2 - s1 = "
                            f"{outer_radius - inner_radius:g} mm)")
        if problems:
            raise GroovemorphError("cone model: " + "; ".join(problems))
        cone_angle = math.asin(height / (outer_radius - inner_radius))
    if not (math.isfinite(cone_angle) and 0 < cone_angle < 0.5 * math.pi):
        raise GroovemorphError(f"cone model: target cone angle {math.degrees(cone_angle):.6g} deg must lie in (0, 90) deg")
    return A / math.tan(cone_angle)


# --- A(t): fit and store ---------------------------------------------------------------

def fit_A(gaps, widths, kappas) -> tuple[float, float]:
    """Eq. 2 fitted by least squares through the origin: kappa = A x with x = 1/(g + w).

    ``gaps``, ``widths`` [mm] (scalars broadcast) and ``kappas`` [1/mm], one per strip.
    Returns (A [-], R^2). R^2 = 1 - SS_res / SS_tot with SS_tot taken about the mean of
    kappa (the usual, centred definition; it can be negative when a line through the
    origin fits worse than a constant) and is nan for fewer than two distinct strips.
    """
    g, w, k = np.broadcast_arrays(np.asarray(gaps, float), np.asarray(widths, float), np.asarray(kappas, float))
    g, w, k = g.ravel(), w.ravel(), k.ravel()
    if g.size == 0:
        raise GroovemorphError("fit_A: no strips given")
    if not np.all(np.isfinite(g) & np.isfinite(w) & np.isfinite(k)):
        raise GroovemorphError("fit_A: gaps, widths and curvatures must be finite numbers")
    if np.any(g + w <= 0):
        raise GroovemorphError("fit_A: every groove period g + w must be positive")
    x = 1.0 / (g + w)
    A = float(x @ k / (x @ x))
    ss_res = float(np.sum((k - A * x) ** 2))
    ss_tot = float(np.sum((k - k.mean()) ** 2))
    if np.ptp(x) == 0 or ss_tot == 0:
        r2 = math.nan
    else:
        r2 = 1.0 - ss_res / ss_tot
    return A, r2


@dataclass(frozen=True)
class ATable:
    """A(t) of Eq. 2 for one material and one groove cross-section, from strip simulations.

    Key: ``material`` (name), groove ``width``, ``depth`` and sheet ``thickness`` [mm] and
    ``wall_tilt`` [rad]. ``times`` [s] ascending, ``A`` [-] and ``r2`` [-] one per time.
    """

    material: str
    width: float
    depth: float
    thickness: float
    times: tuple[float, ...]
    A: tuple[float, ...]
    r2: tuple[float, ...]
    wall_tilt: float = 0.0
    source: str = ""          #: free text: how the table was made (e.g. sweep folder)

    def __post_init__(self):
        n = len(self.times)
        if n == 0 or len(self.A) != n or len(self.r2) != n:
            raise GroovemorphError(f"A table {self.key}: times, A and r2 need the same non-zero length")
        if any(b <= a for a, b in zip(self.times, self.times[1:])):
            raise GroovemorphError(f"A table {self.key}: times must increase")

    @property
    def key(self) -> str:
        """Readable store key, e.g. 'pasta w=1 d=0.75 h=1.5 tilt=0deg' (mm)."""
        return (f"{self.material} w={self.width:.6g} d={self.depth:.6g} h={self.thickness:.6g} "
                f"tilt={math.degrees(self.wall_tilt):.6g}deg")

    def at(self, time: float) -> float:
        """A at ``time`` [s], linear between tabulated times; outside them an error."""
        t = self.times
        if not t[0] <= time <= t[-1]:
            raise GroovemorphError(f"A table {self.key}: time {time!r} s outside the table [{t[0]:g}, {t[-1]:g}] s")
        return float(np.interp(time, t, self.A))

    def peak(self) -> tuple[float, float]:
        """(time [s], A [-]) of the largest A in the table."""
        i = int(np.argmax(self.A))
        return self.times[i], self.A[i]

    def matches(self, material: str, width: float, depth: float, thickness: float,
                wall_tilt: float = 0.0, rtol: float = 1e-6) -> bool:
        same = lambda a, b: math.isclose(a, b, rel_tol=rtol, abs_tol=1e-12)  # noqa: E731
        return (self.material.lower() == str(material).lower() and same(self.width, width)
                and same(self.depth, depth) and same(self.thickness, thickness)
                and same(self.wall_tilt, wall_tilt))


def fit_A_table(material: str, width: float, depth: float, thickness: float, times, gaps, kappas,
                wall_tilt: float = 0.0, source: str = "") -> ATable:
    """Fit Eq. 2 at every time. ``kappas`` [1/mm] has shape (len(gaps), len(times)): row i
    is the curvature history of the strip with gap ``gaps[i]`` [mm]; ``width`` [mm]."""
    k = np.asarray(kappas, float)
    times = np.asarray(times, float).ravel()
    gaps = np.asarray(gaps, float).ravel()
    if k.shape != (gaps.size, times.size):
        raise GroovemorphError(f"fit_A_table: kappas has shape {k.shape}, expected "
                               f"(n_gaps, n_times) = ({gaps.size}, {times.size})")
    fits = [fit_A(gaps, width, k[:, j]) for j in range(times.size)]
    return ATable(material=str(material), width=float(width), depth=float(depth), thickness=float(thickness),
                  times=tuple(float(t) for t in times), A=tuple(a for a, _ in fits),
                  r2=tuple(r for _, r in fits), wall_tilt=float(wall_tilt), source=source)


# JSON store: {"format": "groovemorph-A-tables", "version": 1, "units": {...}, "tables": [...]}
_STORE_FORMAT = "groovemorph-A-tables"
_UNITS = {"width": "mm", "depth": "mm", "thickness": "mm", "wall_tilt": "rad", "times": "s",
          "A": "1", "r2": "1"}


def _read_store(path) -> list[ATable]:
    if not os.path.exists(path):
        return []
    try:
        with open(path, encoding="utf-8") as fh:
            data = json.load(fh)
    except (OSError, json.JSONDecodeError) as exc:
        raise GroovemorphError(f"{path}: cannot read A-table store ({exc})") from None
    if not isinstance(data, dict) or data.get("format") != _STORE_FORMAT:
        found = data.get("format") if isinstance(data, dict) else type(data).__name__
        raise GroovemorphError(f"{path}: not an A-table store (format {found!r})")
    tables = []
    for i, entry in enumerate(data.get("tables", [])):
        try:
            entry = dict(entry)
            for key in ("times", "A", "r2"):
                entry[key] = tuple(float("nan") if v is None else float(v) for v in entry[key])
            tables.append(ATable(**entry))
        except (TypeError, KeyError, ValueError) as exc:
            raise GroovemorphError(f"{path}: tables[{i}] is malformed ({exc})") from None
    return tables


def save_A_table(table: ATable, path) -> None:
    """Add ``table`` to the JSON store at ``path`` (created if missing), replacing an entry
    with the same key (material + width, depth, thickness, wall tilt)."""
    tables = [t for t in _read_store(path)
              if not t.matches(table.material, table.width, table.depth, table.thickness, table.wall_tilt)]
    tables.append(table)
    rows = []
    for t in tables:
        row = asdict(t)
        row["r2"] = [None if math.isnan(v) else v for v in t.r2]   # JSON has no NaN
        rows.append(row)
    data = {"format": _STORE_FORMAT, "version": 1, "units": _UNITS, "tables": rows}
    tmp = f"{path}.tmp"
    with open(tmp, "w", encoding="utf-8") as fh:
        json.dump(data, fh, indent=1)
    os.replace(tmp, path)


def load_A_table(path, material: str, width: float, depth: float, thickness: float,
                 wall_tilt: float = 0.0) -> ATable:
    """The stored A(t) table for ``material`` and groove ``width``, ``depth``, sheet
    ``thickness`` [mm], ``wall_tilt`` [rad] (matched to 1e-6 relative)."""
    if not os.path.exists(path):
        raise GroovemorphError(f"{path}: no such A-table store (design law --cache DIR writes DIR/A_tables.json)")
    tables = _read_store(path)
    for t in tables:
        if t.matches(material, width, depth, thickness, wall_tilt):
            return t
    have = ", ".join(repr(t.key) for t in tables) or "none"
    probe = ATable(str(material), width, depth, thickness, (0.0,), (0.0,), (0.0,), wall_tilt)
    raise GroovemorphError(f"{path}: no A table for {probe.key!r} (stored: {have})")


def list_A_tables(path) -> list[ATable]:
    """Every table in the store at ``path`` (empty if the file does not exist)."""
    return _read_store(path)

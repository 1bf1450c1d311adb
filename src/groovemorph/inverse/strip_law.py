"""The strip law: bending curvature kappa_b(t) of a beta = 90 deg strip over its groove
parameters (w, g, d), from cached 2D plane-strain simulations, interpolated in between.

This is the quantity both geometric models consume: Eq. 1 (helix) takes kappa_b of the
same grooves at beta = 90 deg (Fig. 3B), Eq. 2 (cone) takes A(t) = kappa_b (g + w) fitted
over gaps (Fig. 4B). One material and sheet thickness make one :class:`StripSpec`; each
(w, g, d) of a grid is one simulation of the strip of :func:`strip_design` (``n_grooves``
grooves, length n (g + w) + g, a half model by default), run by
:func:`groovemorph.solve.simulate.simulate` with the given :class:`SolverSettings`.

Cache: one file ``strip_<key>.json`` (+ ``.csv``, time_s,curvature_per_mm) per simulation,
``key`` = a SHA-256 of material + strip geometry + protocol + solver settings, so a run is
never repeated and never reused for other settings; ``index.csv`` lists them all.

Interpolation (:meth:`StripLaw.kappa`): in time, linear in each sample's own step history;
across the grid, multilinear in (w, g, d) of A = kappa_b (g + w), then kappa_b = A / (g + w).
Along g this is exact for Eq. 2 (A independent of g) and, between two grid gaps, monotone
with the sign of the data (d kappa/dg has the sign of A'(g1 + w) - A(g1), constant on the
interval). A grid axis with one value fixes that parameter; no extrapolation.
"""
from __future__ import annotations

import csv
import dataclasses
import hashlib
import itertools
import json
import math
import os
import sys
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..design.model import Design, GrooveGroup, MeshSettings, Protocol, Rectangle, Sheet, Stage, Symmetry
from ..errors import DesignError, GroovemorphError
from ..materials import Material, to_dict as material_dict

FORMAT = "groovemorph-strip-sample"

#: default end of the swell stage of the strip runs, per material [s] (pasta: maximum
#: bending within 7-12 min, Applications; PDMS: Fig. 3B/4B peak within ~2 min)
DEFAULT_END = {"pasta": 720.0, "pdms": 300.0}


def default_cache_dir() -> Path:
    """$GROOVEMORPH_CACHE, else ~/.cache/groovemorph/strip_law."""
    env = os.environ.get("GROOVEMORPH_CACHE")
    return Path(env) if env else Path.home() / ".cache" / "groovemorph" / "strip_law"


def default_solver_settings():
    """Coarse 2D half-model settings (bulk 0.5 mm, first layer 1/64 mm): ~20-60 s a strip."""
    from ..solve.settings import SolverSettings

    return SolverSettings(dim=2, size=0.5, min_size=1 / 64, frames=20, checkpoint_every=0)


def default_grid(material: str, thickness: float) -> tuple[tuple, tuple, tuple]:
    """(widths, gaps, depths) [mm] sampled when the user gives none. PDMS: the Fig. 3/4
    grooves (w = 1 mm, d = h/2) over the Fig. 4B gaps 1.5-6.5 mm (3 runs); pasta: w 0.5 and
    1.5 mm, g 1.5 and 3 mm, d h/2 and 3h/4 (8 runs)."""
    h = thickness
    if str(material).lower() == "pdms":
        return (1.0,), (1.5, 3.0, 6.5), (0.5 * h,)
    return (0.5, 1.5), (1.5, 3.0), (0.5 * h, 0.75 * h)


def _clean(x: float) -> float:
    return float(f"{float(x):.12g}")


@dataclass(frozen=True)
class StripSpec:
    """What a strip-law table is for: ``material``, sheet ``thickness`` [mm], the strip of
    :func:`strip_design` (``n_grooves`` top grooves, ``strip_width`` [mm], half model if
    ``half``) and one swell stage of ``end_time`` [s] from t = 0."""

    material: Material
    thickness: float
    end_time: float
    n_grooves: int = 8
    strip_width: float = 5.0
    half: bool = True
    #: groove-bottom corner radius of the 2D section [mm]; None = the mesher's default
    corner_radius: float | None = None

    def key_data(self) -> dict:
        return {"material": material_dict(self.material), "thickness_mm": _clean(self.thickness),
                "end_time_s": _clean(self.end_time), "n_grooves": int(self.n_grooves),
                "strip_width_mm": _clean(self.strip_width), "half": bool(self.half), "side": "top"}


def _mesh_settings(corner_radius):
    names = {f.name for f in dataclasses.fields(MeshSettings)}
    if corner_radius is None or "corner_radius" not in names:
        return MeshSettings()
    return MeshSettings(corner_radius=corner_radius)


def effective_corner_radius(design: Design) -> float:
    """Radius [mm] of the rounded groove-bottom corners the 2D mesher builds for ``design``
    (0 = sharp; meshers without rounding are sharp). Part of the cache key."""
    try:
        from ..mesh.section2d import corner_radius
    except ImportError:
        return 0.0
    return _clean(corner_radius(design))


def strip_design(spec: StripSpec, width: float, gap: float, depth: float, name: str | None = None,
                 end_time: float | None = None, half: bool | None = None) -> Design:
    """The beta = 90 deg strip of the law at (w, g, d) [mm]: ``n_grooves`` top grooves with a
    full gap at both ends (L = n (g + w) + g, as the paper's strips: 8 x 2.5 + 1.5 = 21.5 mm,
    Fig. 3B), one swell stage of ``end_time`` (default the spec's) [s]."""
    h = spec.thickness
    length = spec.n_grooves * (gap + width) + gap
    design = Design(
        material=spec.material,
        sheet=Sheet(Rectangle(length, spec.strip_width), h),
        grooves=(GrooveGroup("parallel", "top", width=width, depth=depth, gap=gap, angle=0.5 * math.pi),),
        protocol=Protocol((Stage("swell", spec.end_time if end_time is None else end_time),)),
        symmetry=Symmetry(x=spec.half if half is None else half),
        mesh=_mesh_settings(spec.corner_radius),
        name=name or f"strip_w{width:.4g}_g{gap:.4g}_d{depth:.4g}",
        min_wall=min(0.1, gap, h - depth) if h > depth else 0.1,
    )
    from ..design.validate import validate

    problems = validate(design)
    if problems:
        raise DesignError(problems)
    return design


def _inputs(spec, width, gap, depth, settings) -> dict:
    from ..solve.settings import key_settings_dict

    radius = effective_corner_radius(strip_design(spec, width, gap, depth))
    return {**spec.key_data(), "width_mm": _clean(width), "gap_mm": _clean(gap), "depth_mm": _clean(depth),
            "corner_radius_mm": radius, "solver": key_settings_dict(settings)}


def sample_key(spec: StripSpec, width: float, gap: float, depth: float, settings) -> str:
    """Cache key of one strip simulation: SHA-256 (16 hex digits) of material, geometry,
    protocol, the 2D mesh's groove corner radius and solver settings."""
    data = {"format": FORMAT, "version": 1, **_inputs(spec, width, gap, depth, settings)}
    text = json.dumps(data, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


@dataclass(frozen=True)
class StripSample:
    """One cached strip simulation: groove (w, g, d) [mm], its end-tangent curvature history
    ``kappa`` [1/mm] at ``times`` [s] (t = 0 first), and where it came from."""

    key: str
    width: float
    gap: float
    depth: float
    times: tuple[float, ...]
    kappa: tuple[float, ...]
    meta: dict = field(default_factory=dict, compare=False)

    def at(self, t):
        return np.interp(t, self.times, self.kappa)

    @property
    def peak(self) -> tuple[float, float]:
        """(time [s], kappa [1/mm]) of the largest curvature of the history."""
        i = int(np.argmax(self.kappa))
        return self.times[i], self.kappa[i]


class StripCache:
    """Folder of cached strip simulations (see module doc)."""

    def __init__(self, path=None):
        self.path = Path(path) if path is not None else default_cache_dir()
        if self.path.exists() and not self.path.is_dir():
            raise GroovemorphError(f"{self.path}: the strip-law cache is a folder, this is a file (--cache DIR)")

    def file(self, key: str) -> Path:
        return self.path / f"strip_{key}.json"

    def get(self, key: str) -> StripSample | None:
        f = self.file(key)
        if not f.exists():
            return None
        try:
            data = json.loads(f.read_text(encoding="utf-8"))
            if data.get("format") != FORMAT or data.get("key") != key:
                raise ValueError("not a strip sample of this key")
            inp = data["inputs"]
            return StripSample(key, float(inp["width_mm"]), float(inp["gap_mm"]), float(inp["depth_mm"]),
                               tuple(map(float, data["time_s"])), tuple(map(float, data["curvature_per_mm"])),
                               {k: v for k, v in data.items() if k not in ("time_s", "curvature_per_mm")})
        except (OSError, ValueError, KeyError, TypeError) as exc:
            raise GroovemorphError(f"{f}: unreadable strip-law cache entry ({exc}); delete it to rerun") from None

    def put(self, sample: StripSample, inputs: dict, extra: dict) -> None:
        self.path.mkdir(parents=True, exist_ok=True)
        data = {"format": FORMAT, "version": 1, "key": sample.key, "inputs": inputs, **extra,
                "time_s": list(sample.times), "curvature_per_mm": list(sample.kappa)}
        f = self.file(sample.key)
        tmp = f.with_suffix(".json.tmp")
        tmp.write_text(json.dumps(data, indent=1), encoding="utf-8")
        os.replace(tmp, f)
        with open(f.with_suffix(".csv"), "w", newline="", encoding="utf-8") as fh:
            w = csv.writer(fh)
            w.writerow(["time_s", "curvature_per_mm"])
            w.writerows(zip(sample.times, sample.kappa))
        self.write_index()

    def entries(self) -> list[dict]:
        out = []
        for f in sorted(self.path.glob("strip_*.json")):
            try:
                data = json.loads(f.read_text(encoding="utf-8"))
            except (OSError, ValueError):
                continue
            if data.get("format") == FORMAT:
                out.append(data)
        return out

    def write_index(self) -> None:
        rows = []
        for d in self.entries():
            inp = d["inputs"]
            rows.append([d["key"], inp["material"]["name"], inp["thickness_mm"], inp["width_mm"], inp["gap_mm"],
                         inp["depth_mm"], inp["end_time_s"], d.get("peak_curvature_per_mm"),
                         d.get("time_of_peak_s"), d.get("dofs"), d.get("wall_time_s")])
        with open(self.path / "index.csv", "w", newline="", encoding="utf-8") as fh:
            w = csv.writer(fh)
            w.writerow(["key", "material", "thickness_mm", "width_mm", "gap_mm", "depth_mm", "end_time_s",
                        "peak_curvature_per_mm", "time_of_peak_s", "dofs", "wall_time_s"])
            w.writerows(rows)


def run_sample(spec: StripSpec, width: float, gap: float, depth: float, settings, cache: StripCache,
               log=None) -> StripSample:
    """The cached sample at (w, g, d) [mm], simulating (and caching) it if missing."""
    from ..solve.simulate import simulate

    key = sample_key(spec, width, gap, depth, settings)
    hit = cache.get(key)
    if hit is not None:
        return hit
    design = strip_design(spec, width, gap, depth)
    if log:
        log(f"strip law: simulating {spec.material.name} w = {width:g} mm, g = {gap:g} mm, d = {depth:g} mm, "
            f"h = {spec.thickness:g} mm to {spec.end_time:g} s (2D, cache {cache.path})")
    result = simulate(design, settings)
    s = result.summary
    if s["status"] != "ok":
        raise GroovemorphError(f"strip law: the strip w = {width:g} mm, g = {gap:g} mm, d = {depth:g} mm "
                               f"failed: {s['error']}")
    times = (0.0,) + tuple(float(t) for t in result.times) if result.times[0] > 0 else tuple(map(float, result.times))
    kappa = (0.0,) + tuple(float(k) for k in result.curvature) if result.times[0] > 0 else tuple(map(float, result.curvature))
    sample = StripSample(key, width, gap, depth, times, kappa)
    inputs = _inputs(spec, width, gap, depth, settings)
    extra = {k: s.get(k) for k in ("peak_curvature_per_mm", "time_of_peak_s", "peak_curvature_fit_per_mm",
                                   "dofs", "steps", "wall_time_s", "version")}
    cache.put(sample, inputs, extra)
    return sample


def _axis(values, name):
    vals = tuple(sorted({_clean(v) for v in values}))
    if not vals or any(not (math.isfinite(v) and v > 0) for v in vals):
        raise GroovemorphError(f"strip law: {name} {values!r} must be positive lengths")
    return vals


@dataclass(frozen=True)
class StripLaw:
    """kappa_b(w, g, d, t) over a grid of cached strip samples (module doc).
    Lengths in mm, times in s, curvatures in 1/mm."""

    spec: StripSpec
    widths: tuple[float, ...]
    gaps: tuple[float, ...]
    depths: tuple[float, ...]
    samples: dict = field(compare=False, repr=False)   #: (w, g, d) -> StripSample

    @property
    def t_max(self) -> float:
        """Latest time every sample reached [s]."""
        return min(s.times[-1] for s in self.samples.values())

    def ranges(self) -> dict:
        return {"width_mm": (self.widths[0], self.widths[-1]), "gap_mm": (self.gaps[0], self.gaps[-1]),
                "depth_mm": (self.depths[0], self.depths[-1]), "time_s": (0.0, self.t_max)}

    def contains(self, width: float, gap: float, depth: float) -> bool:
        try:
            self._corners(width, gap, depth)
        except GroovemorphError:
            return False
        return True

    @staticmethod
    def _weights(axis, x, name):
        if len(axis) == 1:
            if math.isclose(x, axis[0], rel_tol=1e-9, abs_tol=1e-12):
                return [(axis[0], 1.0)]
            raise GroovemorphError(f"strip law: {name} = {x:.6g} mm, but the law has only {name} = {axis[0]:g} mm "
                                   f"(add {name}s to the grid to vary it)")
        lo, hi = axis[0], axis[-1]
        if not (lo - 1e-9 * hi <= x <= hi * (1 + 1e-9)):
            raise GroovemorphError(f"strip law: {name} = {x:.6g} mm lies outside the simulated range "
                                   f"[{lo:g}, {hi:g}] mm (no extrapolation)")
        for a in axis:
            if math.isclose(x, a, rel_tol=1e-12, abs_tol=1e-15):
                return [(a, 1.0)]
        j = int(np.searchsorted(axis, x)) - 1
        j = min(max(j, 0), len(axis) - 2)
        a, b = axis[j], axis[j + 1]
        s = (x - a) / (b - a)
        return [(a, 1.0 - s), (b, s)]

    def _corners(self, width, gap, depth):
        ww = self._weights(self.widths, width, "width")
        gw = self._weights(self.gaps, gap, "gap")
        dw = self._weights(self.depths, depth, "depth")
        return [((w, g, d), a * b * c) for (w, a), (g, b), (d, c) in itertools.product(ww, gw, dw)]

    def _check_time(self, t):
        t = np.asarray(t, float)
        if np.any(t < 0) or np.any(t > self.t_max * (1 + 1e-12)):
            raise GroovemorphError(f"strip law: time {np.max(t):.6g} s outside the simulated [0, {self.t_max:g}] s "
                                   f"(run the strips longer: the law's swell stage, --law-end)")
        return t

    def kappa(self, width: float, gap: float, depth: float, t):
        """kappa_b [1/mm] at (w, g, d) [mm] and time(s) ``t`` [s]. At a grid point it is the
        sample's own history (exactly, at its step times)."""
        t = self._check_time(t)
        corners = self._corners(width, gap, depth)
        if len(corners) == 1:
            out = self.samples[corners[0][0]].at(t)
        else:
            A = sum(wt * self.samples[c].at(t) * (c[1] + c[0]) for c, wt in corners if wt != 0.0)
            out = A / (gap + width)
        return float(out) if np.ndim(out) == 0 else out

    def time_grid(self) -> np.ndarray:
        """Every sample's step times up to :attr:`t_max`, merged [s]."""
        ts = np.unique(np.concatenate([np.asarray(s.times) for s in self.samples.values()]))
        return ts[ts <= self.t_max]

    def peak(self, width: float, gap: float, depth: float) -> tuple[float, float]:
        """(time [s], kappa_b [1/mm]) of the largest interpolated curvature over time."""
        ts = self.time_grid()
        k = np.asarray(self.kappa(width, gap, depth, ts))
        i = int(np.argmax(k))
        return float(ts[i]), float(k[i])

    def value(self, width: float, gap: float, depth: float, time: float | None) -> tuple[float, float]:
        """(time, kappa_b) at ``time`` [s], or at the peak if ``time`` is None."""
        if time is None:
            return self.peak(width, gap, depth)
        return float(time), self.kappa(width, gap, depth, time)

    def a_table(self, width: float, depth: float, source: str = ""):
        """Eq. 2's A(t) at a grid (w, d), fitted over the grid's gaps by
        :func:`groovemorph.models.fit_A_table` at every sample step time (:meth:`time_grid`)."""
        from ..models import fit_A_table

        if len(self.gaps) < 2:
            raise GroovemorphError("strip law: A(t) needs at least two gaps in the grid (Eq. 2 fit over gaps)")
        times = self.time_grid()
        kappas = np.array([self.kappa(width, g, depth, times) for g in self.gaps])
        return fit_A_table(self.spec.material.name, width, depth, self.spec.thickness, times, self.gaps, kappas,
                           source=source or f"groovemorph.inverse strip law, {len(self.gaps)} gaps "
                                            f"{', '.join(f'{g:g}' for g in self.gaps)} mm, 2D strips")

    def rows(self) -> list[dict]:
        out = []
        for (w, g, d), s in sorted(self.samples.items()):
            tp, kp = s.peak
            out.append({"width_mm": w, "gap_mm": g, "depth_mm": d, "peak_curvature_per_mm": kp,
                        "time_of_peak_s": tp, "key": s.key})
        return out


def build_strip_law(spec: StripSpec, widths, gaps, depths, settings=None, cache: StripCache | None = None,
                    max_runs: int = 12, log=None) -> StripLaw:
    """The strip law on the grid widths x gaps x depths [mm]; missing samples are simulated
    (at most ``max_runs`` of them, else an error saying how many are missing)."""
    settings = settings or default_solver_settings()
    cache = cache or StripCache()
    widths, gaps, depths = _axis(widths, "widths"), _axis(gaps, "gaps"), _axis(depths, "depths")
    bad = [d for d in depths if d >= spec.thickness]
    if bad:
        raise GroovemorphError(f"strip law: depth {bad[0]:g} mm >= sheet thickness {spec.thickness:g} mm")
    points = list(itertools.product(widths, gaps, depths))
    missing = [p for p in points if cache.get(sample_key(spec, *p, settings)) is None]
    if len(missing) > max_runs:
        raise GroovemorphError(f"strip law: {len(missing)} of {len(points)} strip simulations are not cached in "
                               f"{cache.path}; more than max_runs = {max_runs} (--max-runs): use a smaller grid or raise it")
    log = log or (lambda msg: print(msg, file=sys.stderr, flush=True))
    if missing:
        log(f"strip law: {len(missing)} of {len(points)} strips not cached; simulating them (~20-60 s each)")
    samples = {p: run_sample(spec, *p, settings, cache, log) for p in points}
    law = StripLaw(spec, widths, gaps, depths, samples)
    _write_law_file(law, cache, settings)
    return law


def _write_law_file(law: StripLaw, cache: StripCache, settings) -> None:
    """law_<key>.json / .csv: the grid and its samples' peaks, one file per table."""
    from ..solve.settings import key_settings_dict

    head = {**law.spec.key_data(), "widths_mm": law.widths, "gaps_mm": law.gaps, "depths_mm": law.depths,
            "solver": key_settings_dict(settings)}
    key = hashlib.sha256(json.dumps(head, sort_keys=True).encode()).hexdigest()[:16]
    cache.path.mkdir(parents=True, exist_ok=True)
    data = {"format": "groovemorph-strip-law", "version": 1, "key": key, **head, "samples": law.rows()}
    (cache.path / f"law_{key}.json").write_text(json.dumps(data, indent=1), encoding="utf-8")
    with open(cache.path / f"law_{key}.csv", "w", newline="", encoding="utf-8") as fh:
        w = csv.DictWriter(fh, fieldnames=list(law.rows()[0]))
        w.writeheader()
        w.writerows(law.rows())


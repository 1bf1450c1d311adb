"""Run validation cases with a cache of every simulation they need.

Each simulation is keyed by a hash of what determines it (the design as TOML tables, the
solver settings, the kind of run, and a fingerprint of the solver/mesher/physics sources, so
a code change recomputes rather than reusing stale numbers); its compact result (histories, summary numbers, analysis
measures) is stored as ``OUT/cache/runs/<key>.json``. A rerun of the suite or of the report
finds the file and does not recompute. The raw results folders (VTU frames) go to
``OUT/cache/raw/<key>/`` only while a run is analysed and are then deleted, unless
``keep_raw``. Case verdicts are kept in ``OUT/cache/cases.json`` so that ``--only`` updates
some rows and the report still shows the others (with the mode they ran in).

Mesh settings (the report's "ran on" column): quick = coarse 2D half models (bulk 0.5 mm,
first layer 1/16 mm, 1/64 mm with a deswell stage: the dried skin needs it); full = the
solver's default 2D mesh (bulk min(0.25 mm, h/8), first layer 1/32 of it) on half models.
3D cases pass their own coarse sizes.
"""
from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import shutil
import time
from pathlib import Path

import numpy as np

from ..errors import GroovemorphError
from .base import CaseResult

SCHEMA = 2
QUICK_SIZE, QUICK_MIN_SIZE, QUICK_MIN_SIZE_DESWELL = 0.5, 1 / 16, 1 / 64


def _jsonable(obj):
    from ..analysis.report import json_safe

    return json_safe(obj)


def design_key_dict(design) -> dict:
    from ..design.io import to_dict

    return to_dict(design)


#: source folders/files whose code determines a simulation's numbers (the cache key includes
#: a hash of them, so a solver or mesher change recomputes instead of reusing stale runs)
CODE_PARTS = ("solve", "mesh", "physics", "materials", "design/layout.py", "design/model.py")
_FINGERPRINT = None


def normalized_source(text: str) -> str:
    """Python source without comments, docstrings and layout (``ast.unparse`` of the parse
    tree with the docstrings removed): what the code fingerprint hashes, so that editing a
    comment does not invalidate hours of cached validation runs."""
    import ast

    tree = ast.parse(text)
    for node in ast.walk(tree):
        body = getattr(node, "body", None)
        if (isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)) and body
                and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant)
                and isinstance(body[0].value.value, str)):
            node.body = body[1:] or [ast.Pass()]
    return ast.unparse(tree)


def code_fingerprint() -> str:
    """Short hash of the solver/mesher/physics sources (CODE_PARTS) as they are on disk now,
    comments and docstrings left out (:func:`normalized_source`)."""
    global _FINGERPRINT
    if _FINGERPRINT is None:
        root = Path(__file__).resolve().parent.parent
        h = hashlib.sha1()
        for part in CODE_PARTS:
            p = root / part
            files = sorted(p.rglob("*.py")) if p.is_dir() else [p]
            for f in files:
                if f.is_file():
                    h.update(str(f.relative_to(root)).encode())
                    h.update(normalized_source(f.read_text(encoding="utf-8")).encode())
        _FINGERPRINT = h.hexdigest()[:12]
    return _FINGERPRINT


def run_key(kind: str, payload: dict) -> str:
    text = json.dumps({"schema": SCHEMA, "kind": kind, "code": code_fingerprint(), **payload}, sort_keys=True,
                      default=str)
    return hashlib.sha1(text.encode()).hexdigest()[:16]


def _has_deswell(design) -> bool:
    return any(s.kind == "deswell" for s in design.protocol.stages)


def _mirror_x_ok(design) -> bool:
    """True if a half model (x = L/2 mirror) of the design is valid (grooves mirror-symmetric)."""
    from ..design.model import Symmetry
    from ..design.validate import validate

    return not validate(dataclasses.replace(design, symmetry=Symmetry(x=True, y=design.symmetry.y)))


class Context:
    """What a case's ``run`` gets: the mode, the output folder and cached simulations."""

    def __init__(self, out, quick: bool, keep_raw: bool = False, log=None, threads: int = 1):
        self.out = Path(out)
        self.threads = threads    # assembly threads of every simulation; results agree to round-off
        self.quick = quick
        self.keep_raw = keep_raw
        self.cache = self.out / "cache"
        (self.cache / "runs").mkdir(parents=True, exist_ok=True)
        self.log = log or (lambda msg: None)
        self.cpu_s = 0.0          # CPU seconds spent simulating in this process
        self.computed, self.reused = 0, 0

    # -- cache -------------------------------------------------------------------------
    def _load(self, key):
        f = self.cache / "runs" / f"{key}.json"
        if f.exists():
            try:
                return json.loads(f.read_text())
            except (OSError, json.JSONDecodeError):
                return None
        return None

    def _store(self, key, data):
        f = self.cache / "runs" / f"{key}.json"
        tmp = f.with_suffix(".tmp")
        tmp.write_text(json.dumps(_jsonable(data)))
        tmp.replace(f)

    def _cached(self, kind, payload, label, compute):
        key = run_key(kind, payload)
        data = self._load(key)
        if data is not None:
            self.reused += 1
            self.log(f"  reuse {label} ({key})")
            return data
        self.log(f"  run   {label} ({key}) ...")
        c0, w0 = time.process_time(), time.perf_counter()
        data = compute(key)
        data["cpu_s"] = time.process_time() - c0
        data["wall_s"] = time.perf_counter() - w0
        data["key"] = key
        data["label"] = label
        data["code"] = code_fingerprint()
        data["payload"] = payload
        self.cpu_s += data["cpu_s"]
        self.computed += 1
        self._store(key, data)
        self.log(f"        {label}: {data.get('status')} in {data['cpu_s']:.0f} s CPU")
        return data

    def _drop_raw(self, raw):
        shutil.rmtree(raw, ignore_errors=True)
        try:
            raw.parent.rmdir()       # OUT/cache/raw, once empty
        except OSError:
            pass

    # -- settings ----------------------------------------------------------------------
    def settings_2d(self, design):
        from ..solve.settings import SolverSettings

        if self.quick:
            mins = QUICK_MIN_SIZE_DESWELL if _has_deswell(design) else QUICK_MIN_SIZE
            return SolverSettings(dim=2, size=QUICK_SIZE, min_size=mins, frames=0, checkpoint_every=0)
        return SolverSettings(dim=2, frames=0, checkpoint_every=0)

    def _threaded(self, settings):
        """``settings`` on this context's threads (applied after the cache key is made)."""
        disc = dataclasses.replace(settings.discretization, threads=self.threads)
        return dataclasses.replace(settings, discretization=disc)

    # -- runs --------------------------------------------------------------------------
    def strip(self, design, label: str, half: bool = True, extract=None, frames: int = 0,
              width: str = "plane_strain") -> dict:
        """2D run of the section of a strip with beta = 90 deg grooves, as a half model (x = L/2
        mirror) when ``half`` and the grooves are mirror-symmetric; ``width``: "plane_strain"
        (F33 = 1) or "free" (generalized plane strain, Discretization.width). Returns {"status",
        "error", "times", "curvature", "curvature_fit", "summary": {dofs, elements, ...}, "mesh":
        text, "extra": extract(results_dir) if given (needs ``frames`` > 0 VTU frames)}."""
        from ..design.model import Symmetry

        if half and _mirror_x_ok(design):
            design = dataclasses.replace(design, symmetry=Symmetry(x=True))
        settings = dataclasses.replace(self.settings_2d(design), frames=frames)
        if width != "plane_strain":
            settings = dataclasses.replace(settings, discretization=dataclasses.replace(
                settings.discretization, width=width))
        payload = {"design": design_key_dict(design), "settings": _settings_dict(settings),
                   "extract": getattr(extract, "__name__", None)}

        def compute(key):
            from ..solve.simulate import simulate

            raw = self.cache / "raw" / key if (extract is not None or self.keep_raw) else None
            try:
                res = simulate(design, self._threaded(settings), out=raw)
            except GroovemorphError as exc:
                return {"status": "failed", "error": str(exc), "times": [], "curvature": [], "curvature_fit": [],
                        "summary": {}, "mesh": _mesh_text(settings, None, design)}
            s = res.summary
            data = {"status": s["status"], "error": s["error"], "times": res.times, "curvature": res.curvature,
                    "curvature_fit": res.curvature_fit,
                    "summary": {k: s.get(k) for k in ("dofs", "vertices", "elements", "steps", "reached_time_s",
                                                      "end_time_s", "wall_time_s", "newton_iterations")},
                    "mesh": _mesh_text(settings, s, design)}
            if extract is not None and raw is not None:
                try:
                    data["extra"] = extract(raw, design)
                except Exception as exc:  # an analysis error must not lose the run
                    data["extra"] = {"error": f"{type(exc).__name__}: {exc}"}
            if raw is not None and not self.keep_raw:
                self._drop_raw(raw)
            return data

        return self._cached("strip2d", payload, label, compute)

    def disk(self, material, radius: float, thickness: float, end: float, label: str) -> dict:
        """Axisymmetric free-disk swelling (solve.disk), cached: {"times", "ratio", "tau", "dofs"}."""
        size, edge = (thickness / 3, thickness / 12) if self.quick else (None, None)
        from ..materials import to_dict

        payload = {"material": to_dict(material), "radius": radius, "thickness": thickness, "end": end,
                   "size": size, "edge": edge}

        def compute(key):
            from ..solve.disk import disk_swelling

            try:
                r = disk_swelling(material, radius, thickness, end, size=size, edge_size=edge)
            except GroovemorphError as exc:
                return {"status": "failed", "error": str(exc), "times": [], "ratio": []}
            mesh = (f"axisymmetric (r, z) section R = {radius:g} mm, H = {thickness:g} mm, "
                    f"bulk {size or thickness / 4:.3g} mm, faces {edge or (size or thickness / 4) / 4:.3g} mm, "
                    f"{r.dofs} dofs")
            return {"status": "ok", "error": None, "times": r.times, "ratio": r.radius_ratio, "tau": r.tau,
                    "dofs": r.dofs, "mesh": mesh}

        return self._cached("disk", payload, label, compute)

    def simulate3d(self, design, settings, label: str, extract=None) -> dict:
        """3D run, then ``groovemorph analyze``'s measures of its results folder (all frames
        the settings write), plus ``extract(results_dir, design)`` if given (pictures)."""
        payload = {"design": design_key_dict(design), "settings": _settings_dict(settings),
                   "extract": getattr(extract, "__name__", None)}

        def compute(key):
            from ..analysis.report import analyze_results
            from ..analysis.results import open_results
            from ..solve.simulate import simulate

            raw = self.cache / "raw" / key
            try:
                res = simulate(design, self._threaded(settings), out=raw)
            except GroovemorphError as exc:
                return {"status": "failed", "error": str(exc), "times": [], "curvature": [], "summary": {},
                        "mesh": _mesh_text(settings, None, design)}
            s = res.summary
            data = {"status": s["status"], "error": s["error"], "times": res.times, "curvature": res.curvature,
                    "curvature_fit": res.curvature_fit,
                    "summary": {k: s.get(k) for k in ("dofs", "vertices", "elements", "steps", "reached_time_s",
                                                      "end_time_s", "wall_time_s")},
                    "mesh": _mesh_text(settings, s, design)}
            try:
                data["analysis"] = analyze_results(open_results(raw))
            except GroovemorphError as exc:
                data["analysis"] = {"error": str(exc)}
            if extract is not None:
                try:
                    data["extra"] = extract(raw, design)
                except Exception as exc:
                    data["extra"] = {"error": f"{type(exc).__name__}: {exc}"}
            if not self.keep_raw:
                self._drop_raw(raw)
            return data

        return self._cached("sim3d", payload, label, compute)


def _settings_dict(settings) -> dict:
    from ..solve.settings import key_settings_dict

    d = key_settings_dict(settings)
    d.pop("checkpoint_every", None)
    return d


def _mesh_text(settings, summary, design) -> str:
    from ..mesh import default_size_2d

    half = " half model (x = L/2 mirror)," if design.symmetry.x else ""
    quarter = " quarter model," if design.symmetry.x and design.symmetry.y else ""
    end = design.protocol.end_time
    if settings.dim == 2:
        size = settings.size or default_size_2d(design)
        mins = settings.min_size or size / 32
        across = ("plane strain" if settings.discretization.width == "plane_strain"
                  else "free width (generalized plane strain)")
        text = f"2D {across},{half} bulk {size:.3g} mm, first layer {mins:.3g} mm"
    else:
        size = settings.size or design.mesh.size
        gs = design.mesh.groove_size
        text = (f"3D,{quarter or half} bulk {size if size is not None else 'default'} mm, grooves "
                f"{gs if gs is not None else 'default'} mm")
    if summary:
        text += f", {summary.get('dofs')} dofs"
    return text + f", 0-{end:.0f} s"


# -- running the suite ---------------------------------------------------------------------

def select(cases, only=None, quick: bool = False):
    """The cases to run: all, or those named in ``only`` (ids, comma-separated or list)."""
    if only is not None:
        ids = [s.strip() for part in ([only] if isinstance(only, str) else only) for s in part.split(",") if s.strip()]
        known = {c.case_id for c in cases}
        if not ids:   # --only "" ran nothing and said so by exit 0
            raise GroovemorphError(f"--only: no case named (cases: {', '.join(sorted(known))})")
        bad = [i for i in ids if i not in known]
        if bad:
            raise GroovemorphError(f"--only: unknown case {', '.join(bad)} (cases: {', '.join(sorted(known))})")
        cases = [c for c in cases if c.case_id in ids]
    return sorted(cases, key=lambda c: c.order)


def run_cases(cases, ctx: Context) -> list[CaseResult]:
    """Run each case (3D ones are skipped in quick mode); an exception inside a case becomes a
    "failed" row naming it, so one broken case does not stop the suite."""
    results = []
    for case in cases:
        ctx.log(f"{case.case_id} ({case.figure})")
        c0 = ctx.cpu_s
        t0 = time.process_time()
        if case.three_d and ctx.quick:
            r = CaseResult(case.case_id, "skipped", "not run: 3D case, skipped by --quick",
                           why="run `groovemorph validate` without --quick")
        else:
            try:
                r = case.run(ctx)
            except GroovemorphError as exc:
                r = CaseResult(case.case_id, "failed", f"the case could not run: {exc}", why=str(exc))
            except Exception as exc:  # keep the other rows
                r = CaseResult(case.case_id, "failed", f"the case raised {type(exc).__name__}: {exc}",
                               why="a bug in the validation suite or the solver")
        r.cpu_s = (ctx.cpu_s - c0) + 0.0
        results.append(r)
        ctx.log(f"  -> {r.status}: {r.ours}  [{time.process_time() - t0:.0f} s CPU in this process]")
    return results


def merge_results(path: Path, results: list[CaseResult], mode: str) -> dict:
    """Update OUT/cache/cases.json with ``results`` (ran in ``mode``); return {id: dict}."""
    stored = {}
    if path.exists():
        try:
            stored = json.loads(path.read_text())
        except (OSError, json.JSONDecodeError):
            stored = {}
    for r in results:
        if r.status == "skipped" and r.case_id in stored and stored[r.case_id]["status"] != "skipped":
            continue  # a quick rerun does not erase a full-mode 3D row
        stored[r.case_id] = {**r.to_dict(), "mode": mode}
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(_jsonable(stored), indent=1))
    return stored


def finite(x) -> bool:
    return x is not None and isinstance(x, (int, float)) and math.isfinite(x)


def arrays(run: dict, *keys):
    return tuple(np.asarray(run.get(k, []), dtype=float) for k in keys)

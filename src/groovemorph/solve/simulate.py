"""simulate(design) -> Result: mesh the design, run the transient gel model, record measures.

This is the Python API behind ``groovemorph simulate``. The time-stepping generator does the
physics; this module only iterates it and hands each (t, state) to observers (curvature log,
VTU frames, checkpoints, progress bar). A solver failure keeps everything computed until then:
the results folder is complete up to the failure and summary.json says where and why.
"""
from __future__ import annotations

import dataclasses
import json
import math
import numbers
import platform
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .. import __version__
from ..design.model import Design
from ..errors import ConvergenceError, DesignError, GroovemorphError
from ..physics.protocol import boundary_potential
from ..units import is_finite_real
from .measure import MeasureLine
from .nodes import EdgeMidpoints
from .problem import Discretization, GelProblem
from .stepping import StepSettings, run


@dataclass(frozen=True)
class SolverSettings:
    dim: int = 2
    size: float | None = None        #: bulk element size [mm]; None = mesher default
    min_size: float | None = None    #: element size at exposed faces (2D grading) [mm]
    discretization: Discretization = Discretization()
    stepping: StepSettings = StepSettings()
    frames: int = 60                 #: about this many VTU frames over the run
    checkpoint_every: int = 10       #: steps between checkpoints (0 = none)


@dataclass(frozen=True)
class Result:
    """What a run produced (also written to the results folder)."""

    times: np.ndarray                #: s
    curvature: np.ndarray            #: end-tangent curvature [1/mm]
    curvature_fit: np.ndarray        #: circle-fit curvature [1/mm]
    summary: dict
    out: Path | None
    final_state: object = field(repr=False, default=None)
    problem: object = field(repr=False, default=None)
    #: order of the time scheme of each step (1 backward Euler, 2 BDF2), aligned with ``times``
    orders: np.ndarray = field(repr=False, default=None)

    @property
    def ok(self) -> bool:
        return self.summary["status"] == "ok"


def grooved_side(design: Design) -> int:
    sides = {g.side for g in design.grooves}
    return -1 if sides == {"bottom"} else +1


def build_mesh(design: Design, settings: SolverSettings):
    from .. import mesh as meshing

    if settings.dim == 2:
        return meshing.mesh_2d(design, size=settings.size, min_size=settings.min_size)
    for key in ("corner_radius", "corner_segments"):
        if getattr(design.mesh, key):
            raise DesignError(f"mesh.{key}: rounded groove corners are built in 2D sections only; "
                              "remove it (3D meshes keep sharp corners) or use --dim 2")
    return meshing.mesh_3d(design, size=settings.size)


def mesh_sizes(design: Design, settings: SolverSettings) -> dict:
    """The element sizes [mm] build_mesh meshes the design with (the settings', else the
    mesher's defaults): 2D the bulk and the exposed faces', 3D the bulk and the grooves'."""
    from .. import mesh as meshing

    if settings.dim == 2:
        size, min_size = meshing.section_sizes(design, settings.size, settings.min_size)
        return {"size": size, "min_size": min_size}
    size, groove_size = meshing.solid_sizes(design, settings.size)
    return {"size": size, "groove_size": groove_size if design.grooves else None}   # (no grooves: unused)


#: version of the curvature measure (solve/measure.py) in settings dicts, so summaries and cache
#: keys made with another measure do not match: 4 (0.8) divides the angle between the end
#: windows' lines by the deformed length, the paper's measure (the length their tangent points
#: span at their nominal places over 0.95; 3 divided it by the distance of the lines' tangent
#: points, ~0.95 of the length: 5.3 % higher); 3 (0.4) samples the P2 field densely along the
#: face (analysis/outline.py); 2 (0.3) measured half and quarter models on the whole strip's
#: mirrored vertex outline; runs without the field (1) measured the half outline as it was
CURVATURE_MEASURE = 4


def settings_dict(settings: SolverSettings) -> dict:
    """The settings as plain JSON data, with the curvature measure's version and the time
    scheme resolved (StepSettings.resolved: "auto" is recorded as the scheme it ran)."""
    settings = dataclasses.replace(settings, stepping=settings.stepping.resolved(settings.dim))
    return {**json.loads(json.dumps(dataclasses.asdict(settings), default=str)), "curvature_measure": CURVATURE_MEASURE}


#: Discretization fields that change results by round-off or linear-solver tolerance only
#: (tests/test_solve_linear.py: 1e-8 for threads and the direct solver, 1e-7 for reusing
#: factorizations as GMRES preconditioners; tests/test_solve_pardiso.py: 1e-7 for
#: single-precision factorizations, which precondition GMRES on the double-precision Jacobian;
#: tests/test_solve_assembly.py: the numba and NGSolve assemblies)
ROUNDOFF_ONLY = ("threads", "linear_solver", "reuse_factorization", "jacobian_products", "precision", "assembly")


#: Discretization fields added after results and caches were made, with the value that
#: reproduces the solver from before they existed: left out of keys at that value, so the
#: cached strip laws and verified runs made before stay valid
ADDED_LATER = {"quadrature_degree": None, "width": "plane_strain"}


#: NewtonSettings fields that change results within Newton's tolerance only (measured:
#: docs/model.md, "Newton's stopping test")
NEWTON_ROUNDOFF_ONLY = ("simplified_check", "chord_contraction", "broyden", "lagged_check_margin")


#: what simulate records beside the settings in summary.json's "solver" block: what "auto" resolved to
SOLVER_USED = ("linear_solver_used", "compile_used", "precision_used", "assembly_used")
#: what settings_dict and simulate add to the settings there
RECORDED_ONLY = (*SOLVER_USED, "curvature_measure")


def settings_from_dict(d: dict, where: str = "solver") -> SolverSettings:
    """The SolverSettings of a settings dict (``settings_dict``, or summary.json's "solver"
    block: a run's own settings, to run it again; the scheme as it ran, "auto" resolved):
    what was recorded only (RECORDED_ONLY) is left out; an unknown key or a wrong value is a
    GroovemorphError naming it."""
    if not isinstance(d, dict):
        raise GroovemorphError(f"{where}: expected a table of solver settings, got {type(d).__name__}")
    settings = _dataclass_from_dict(SolverSettings, {k: v for k, v in d.items() if k not in RECORDED_ONLY}, where)
    bad = settings_problems(settings)
    if bad:
        raise GroovemorphError("; ".join(f"{where}{b.removeprefix('settings')}" for b in bad))
    return settings


def _dataclass_from_dict(cls, data, where):
    if not isinstance(data, dict):
        raise GroovemorphError(f"{where}: expected a table, got {data!r}")
    defaults = cls()
    fields = {f.name: f for f in dataclasses.fields(cls)}
    names = set(fields)
    unknown = sorted(set(data) - names)
    if unknown:
        raise GroovemorphError(f"{where}: unknown setting(s) {', '.join(unknown)} (written by another version?)")
    values = {}
    for name, value in data.items():
        default = getattr(defaults, name)
        if dataclasses.is_dataclass(default):
            values[name] = _dataclass_from_dict(type(default), value, f"{where}.{name}")
        else:
            value = tuple(value) if isinstance(default, tuple) and isinstance(value, list) else value
            _check_type(value, fields[name].type, f"{where}.{name}")
            values[name] = value
    try:
        return cls(**values)
    except (TypeError, ValueError) as exc:
        raise GroovemorphError(f"{where}: {exc}") from None


_TYPES = {"int": (int,), "float": (int, float), "bool": (bool,), "str": (str,), "None": (type(None),)}


def _check_type(value, annotation, where) -> None:
    """``value`` against a field's annotation string ("float | None", "bool | str"); other
    annotations (tuples, dataclasses) are not checked here."""
    names = [n.strip() for n in str(annotation).split("|")]
    if not all(n in _TYPES for n in names):
        return
    ok = any(isinstance(value, _TYPES[n]) and not (n in ("int", "float") and isinstance(value, bool)) for n in names)
    if not ok:
        raise GroovemorphError(f"{where}: {value!r} is not {' or '.join(names)}")


def without_roundoff(d: dict) -> dict:
    """A copy of a settings dict (``settings_dict``, or the ``solver`` block of summary.json)
    without the round-off-only Discretization fields, the solver-used record and later-added
    fields at their old behaviour (ADDED_LATER)."""
    d = {k: v for k, v in d.items() if k not in SOLVER_USED}
    d["discretization"] = {k: v for k, v in (d.get("discretization") or {}).items()
                           if k not in ROUNDOFF_ONLY and not (k in ADDED_LATER and v == ADDED_LATER[k])}
    if "compile" in d["discretization"]:   # compiled or not, the same forms: round-off only
        d["discretization"]["compile"] = True
    if "stepping" in d:
        d["stepping"] = _stepping_key(d["stepping"])
    return d


def _stepping_key(step: dict) -> dict:
    """The stepping block of a key: J^s tolerance resolved to the scheme's default and the
    scheme left out when it is backward Euler, so keys written before the time scheme existed
    (groovemorph 0.1: Euler, js_tol 1e-2 explicit) match an explicit scheme="euler" run's."""
    from .stepping import DEFAULT_TOLERANCES

    step = dict(step)
    scheme = step.pop("scheme", "euler")
    if isinstance(step.get("newton"), dict):  # Newton's stopping test: within its tolerance only
        step["newton"] = {k: v for k, v in step["newton"].items() if k not in NEWTON_ROUNDOFF_ONLY}
    if step.get("js_tol") is None:
        step["js_tol"] = DEFAULT_TOLERANCES[scheme][1]
    if scheme != "euler":
        step["scheme"] = scheme
    return step


def key_settings_dict(settings: SolverSettings) -> dict:
    """``settings_dict`` without the round-off-only fields: what cache keys of runs hash, so a
    run made on two threads or with Pardiso is reused by one on one thread with UMFPACK."""
    return without_roundoff(settings_dict(settings))


def _positive(value) -> bool:
    return is_finite_real(value) and value > 0


def _count(value, least: int) -> bool:
    return isinstance(value, numbers.Integral) and not isinstance(value, bool) and value >= least


def settings_problems(settings: SolverSettings) -> list[str]:
    """What is wrong with ``settings`` (one line each; empty if nothing): the checks the CLI's
    options make, for settings built in Python."""
    if not isinstance(settings, SolverSettings):
        return [f"settings: expected a SolverSettings, got {type(settings).__name__}"]
    out = []
    from ..design.validate import MIN_FEATURE as MIN_ELEMENT_SIZE   # the 1 um the CLI's size options keep too

    if settings.dim not in (2, 3) or isinstance(settings.dim, bool):
        out.append(f"settings.dim = {settings.dim!r}: 2 (a section) or 3 (the solid)")
    for key in ("size", "min_size"):
        v = getattr(settings, key)
        if v is not None and not (_positive(v) and v >= MIN_ELEMENT_SIZE):
            out.append(f"settings.{key} = {v!r}: a length in mm of at least {MIN_ELEMENT_SIZE:g} (1 um), "
                       "or None for the mesher's default")
    if not _count(settings.frames, 0):
        out.append(f"settings.frames = {settings.frames!r}: a whole number >= 0 (0: the first and last only)")
    if not _count(settings.checkpoint_every, 0):
        out.append(f"settings.checkpoint_every = {settings.checkpoint_every!r}: a whole number >= 0 (0 = no checkpoints)")
    step = settings.stepping
    for key in ("u_tol", "js_tol", "dt_initial", "dt_max"):
        v = getattr(step, key)
        if v is not None and not _positive(v):
            out.append(f"settings.stepping.{key} = {v!r}: positive, or None for the default")
    if not _positive(step.dt_min):
        out.append(f"settings.stepping.dt_min = {step.dt_min!r}: positive [s]")
    if not (_positive(step.grow_max) and step.grow_max > 1):
        out.append(f"settings.stepping.grow_max = {step.grow_max!r}: above 1")
    if not _count(step.max_rejections, 0):
        out.append(f"settings.stepping.max_rejections = {step.max_rejections!r}: a whole number >= 0")
    newton = step.newton
    for key in ("tol", "rtol", "growth_allowed", "atol"):
        if not _positive(getattr(newton, key)):
            out.append(f"settings.stepping.newton.{key} = {getattr(newton, key)!r}: positive")
    for key, least in (("max_iterations", 1), ("max_backtracks", 0)):
        if not _count(getattr(newton, key), least):
            out.append(f"settings.stepping.newton.{key} = {getattr(newton, key)!r}: a whole number >= {least}")
    disc = settings.discretization
    if not _count(disc.threads, 1):
        out.append(f"settings.discretization.threads = {disc.threads!r}: a whole number >= 1")
    if not _count(disc.order, 2):
        # P1 displacements lock in bending (a run with order 1 bent the wrong way)
        out.append(f"settings.discretization.order = {disc.order!r}: a whole number >= 2 (the order of u)")
    if disc.quadrature_degree is not None and not _count(disc.quadrature_degree, 1):
        out.append(f"settings.discretization.quadrature_degree = {disc.quadrature_degree!r}: a whole number >= 1, or None")
    if not (is_finite_real(disc.stabilization) and disc.stabilization >= 0):
        out.append(f"settings.discretization.stabilization = {disc.stabilization!r}: a number >= 0")
    return out


def simulate(design: Design, settings: SolverSettings = SolverSettings(), out=None, resume: bool = False,
             quiet: bool = True, mesh=None) -> Result:
    """Run the design's protocol and return the Result; with ``out``, write the results folder
    (summary.json, design.toml, curvature.csv, fields.pvd + VTU frames, checkpoint.npz).

    The design is validated first (``design.validate``, as reading a file does: a design built
    or changed in Python gets the same DesignError listing every problem), and so are the
    settings (:func:`settings_problems`). An interruption (Ctrl-C, a notebook's "interrupt")
    raises KeyboardInterrupt carrying the run so far as its ``result`` attribute. A results
    folder that stops taking files (a full disk) ends the run as failed, with the history,
    summary and a checkpoint at the last step written if they still fit (``resume`` continues
    from there); if not even those can be written, a GroovemorphError carrying ``result``."""
    from ..design.validate import validate
    from ..io import checkpoint as ckpt
    from ..io.frames import FrameWriter
    from ..io.results import CurvatureLog, write_design, write_summary

    if not isinstance(design, Design):
        hint = " (read a file with groovemorph.load_design)" if isinstance(design, (str, Path)) else ""
        raise GroovemorphError(f"simulate takes a Design, got {type(design).__name__}{hint}")
    bad = settings_problems(settings)
    if bad:
        raise GroovemorphError("; ".join(bad))
    problems = validate(design)
    if problems:
        raise DesignError(problems)
    wall0 = time.perf_counter()
    out = Path(out) if out is not None else None
    identity = _resume_identity(design, settings)
    loaded = ckpt.load(out) if (resume and out is not None) else None
    if loaded is not None:
        differ = ckpt.mismatch(loaded[4], identity)
        if differ:
            raise GroovemorphError(f"cannot resume from {out}: its checkpoint was made with a different "
                                   f"{', '.join(differ[:6])}{' ...' if len(differ) > 6 else ''}; "
                                   "run into a new folder (or without --resume to start this one afresh)")
    given_mesh = mesh is not None
    mesh = mesh if given_mesh else build_mesh(design, settings)
    problem = GelProblem(mesh, design.material, settings.discretization)
    if not problem.has_exposed:
        raise GroovemorphError("the mesh has no boundary named 'exposed': nothing is in contact with solvent")
    if out is not None:   # after meshing: a design that cannot be meshed leaves no folder behind
        out.mkdir(parents=True, exist_ok=True)
        if loaded is None:
            _clear_outputs(out)     # a fresh run: no frames or checkpoint of an earlier one stay behind
        write_design(out, design)
    bc = boundary_potential(design.material, design.protocol)
    end = design.protocol.end_time
    stops = bc.stage_starts()[1:]
    midpoints = EdgeMidpoints(problem)   # the P2 nodes shared by the measure and the frames
    line = MeasureLine(problem, design.sheet.thickness, grooved_side(design), midpoints=midpoints)

    history, recent, frames = [], [], []
    if loaded is not None:
        recent, history, ndof, frames, _ = loaded
        if ndof != problem.ndof:
            raise GroovemorphError(f"cannot resume from {out}: checkpoint has {ndof} dofs, the mesh now has {problem.ndof}")
    writer = FrameWriter(out, problem, every=end / max(settings.frames, 1), frames=frames, midpoints=midpoints) if out is not None else None
    log = CurvatureLog(history)
    recent = (recent + [None, None, None])[:3]  # newest first
    start = recent[0]
    bar = None
    if not quiet and sys.stderr.isatty():
        from tqdm import tqdm

        bar = tqdm(total=round(end, 6), unit="s", desc=design.name, mininterval=1.0, bar_format="{l_bar}{bar}| {n:.1f}/{total:.0f} s {postfix}")
        if start is not None:
            bar.update(start.t)
    status, error, unwritable = "ok", None, None
    try:
        for t, st in run(problem, bc, end, settings.stepping, start=start, previous=recent[1], previous2=recent[2],
                         stops=stops, thickness=design.sheet.thickness):
            k, kfit = line.curvatures(st.x)
            if not (math.isfinite(k) and math.isfinite(kfit)):
                raise ConvergenceError(f"curvature is not finite at t = {t:.6g} s", time=t, reason="NaN")
            log.append(t, k, kfit, st)
            recent = [st] + recent[:2]   # after its row: an interruption keeps history and state together
            if writer is not None:
                writer(t, st, force=(t >= end * (1 - 1e-12)))
                if settings.checkpoint_every and st.step % settings.checkpoint_every == 0:
                    ckpt.save(out, recent, log.rows, problem.ndof, writer.frames, identity)
            if bar is not None:
                bar.update(round(t - bar.n, 6))
                bar.set_postfix_str(f"dt={st.dt:.3g}s newton={st.newton_iterations} kappa={k:.4f}/mm")
    except ConvergenceError as exc:
        status, error = "failed", str(exc)
        hint = _failure_hint(design, problem.dim, exc)
        if hint:
            error += "; " + hint
    except KeyboardInterrupt:   # Ctrl-C, or SIGTERM through the CLI: keep what was computed, then stop
        status = "interrupted"
        if recent[0] is not None and log.rows and log.rows[-1][0] > recent[0].t:
            log.rows.pop()   # stopped between a step's row and its state: keep the two together
        error = (f"interrupted after t = {recent[0].t:.6g} s (step {recent[0].step})" if recent[0] is not None
                 else "interrupted before the first step")
    except OSError as exc:   # the results folder cannot be written (a full disk, a read-only mount)
        if out is None:      # nothing is written: not this
            raise
        status, unwritable = "failed", exc
        if recent[0] is not None and log.rows and log.rows[-1][0] > recent[0].t:
            log.rows.pop()
        error = (f"cannot write the results folder after t = {recent[0].t:.6g} s (step {recent[0].step}): "
                 f"{_os_reason(exc)}" if recent[0] is not None else f"cannot write the results folder: {_os_reason(exc)}")
    finally:
        if bar is not None:
            bar.close()
    state = recent[0]
    # the last state a failure or stop left as a frame, and a checkpoint --resume continues
    # from; each tried on its own, and an interrupted run stays interrupted when they fail
    lost = []
    if writer is not None and state is not None and status != "ok" and unwritable is None:
        try:
            writer(state.t, state, force=True)
        except OSError as exc:
            lost.append(f"the last frame could not be written: {_os_reason(exc)}")
    if out is not None and state is not None and (status in ("ok", "interrupted") or unwritable is not None):
        try:
            ckpt.save(out, recent, log.rows, problem.ndof, writer.frames, identity)
        except OSError as exc:
            lost.append(f"the checkpoint could not be written: {_os_reason(exc)}")
    if lost:
        status = "failed" if status == "ok" else status
        error = "; ".join(([error] if error else []) + lost)
    from ..mesh.section2d import corner_segments

    radius = _corner_radius(design, problem.dim)   # None or 0: no rounded corners to segment
    summary = {
        "status": status, "error": error, "dim": problem.dim,
        **log.measures(),
        "dofs": problem.ndof, "vertices": mesh.nv, "elements": mesh.ne,
        # the sizes meshed with; None: a mesh handed to simulate, not built from design and settings
        "mesh_sizes_mm": None if given_mesh else mesh_sizes(design, settings),
        "corner_radius_mm": radius,
        "corner_segments": corner_segments(design) if radius else None,
        "steps": state.step if state else 0,
        "newton_iterations": state.total_newton_iterations if state else 0,
        "chord_iterations": state.total_chord_iterations if state else 0,
        "rejected_steps": state.rejected if state else 0,
        "factorizations": problem.factorizations, "krylov_iterations": problem.krylov_iterations,
        "precision_fallbacks": problem.fallbacks,
        "jacobian_assemblies": problem.assemblies,
        "end_time_s": end, "reached_time_s": state.t if state else 0.0,
        "wall_time_s": time.perf_counter() - wall0,
        "design": _design_dict(design),
        "material": _material_dict(design.material),
        "solver": {**settings_dict(settings), "linear_solver_used": problem.linear_solver,
                   "compile_used": problem.compile, "precision_used": problem.precision,
                   "assembly_used": problem.assembly},
        "version": __version__,
        "provenance": {"python": platform.python_version(), "ngsolve": _ngsolve_version(), "machine": platform.machine(),
                       "node": platform.node(), "source": source_revision()},
    }
    saved = True
    if out is not None:
        try:
            log.write(out)
            write_summary(out, summary)
        except OSError as exc:
            saved = False
            summary["error"] = "; ".join(([error] if error else [])
                                         + [f"the history could not be saved: {_os_reason(exc)}"])
    t_arr, k_arr, kf_arr = log.arrays()
    result = Result(t_arr, k_arr, kf_arr, summary, out, state, problem, log.orders())
    if not saved:   # nothing on disk says what happened: the error says it, and carries the run
        stop = GroovemorphError(f"{out}: {summary['error']} (the run so far is in memory only; free the "
                                "space or choose another --out)")
        stop.result = result
        raise stop
    if status == "interrupted":
        # (run in memory, out=None: the exception's .result holds the run; the docstring says so)
        stop = KeyboardInterrupt(error + (f"; {out}/ holds the run so far (--resume continues it)" if out is not None
                                          else ""))
        stop.result = result
        raise stop
    return result


def _os_reason(exc: OSError) -> str:
    """A file error in one line: its reason and the file."""
    return f"{exc.strerror or exc}" + (f" ({exc.filename})" if exc.filename else "")


def _corner_radius(design, dim):
    """Radius of the rounded groove-bottom corners the mesh has [mm] (3D: sharp)."""
    if dim != 2:
        return 0.0
    from ..mesh.section2d import check_sectionable, corner_radius

    try:
        check_sectionable(design)
    except GroovemorphError:  # a 2D mesh given by the caller, not a section of the design
        return None
    return corner_radius(design)


def _failure_hint(design, dim, exc) -> str | None:
    """What the place of a solver failure suggests (2D sections: a rounded groove corner that
    folds, mesh.section2d.corner_fold_hint), or None."""
    if dim != 2 or getattr(exc, "point", None) is None:
        return None
    from ..mesh.section2d import corner_fold_hint

    return corner_fold_hint(design, exc.point)


def _resume_identity(design, settings) -> dict:
    """What a resume must match: the design (with its material; not its name, which sweeps
    leave out of their case ids too) and the settings that change results (key_settings_dict,
    without the output cadence: frames, checkpoint_every)."""
    d = _design_dict(design)
    d.pop("name", None)
    st = key_settings_dict(settings)
    for k in ("frames", "checkpoint_every"):
        st.pop(k, None)
    return {"design": d, "settings": st}


#: what a run, ``analyze`` and a sweep write into a results folder (io.results, io.frames,
#: io.checkpoint, viz, analysis.report, sweep.runner), removed before a fresh run
OUTPUTS = ("summary.json", "curvature.csv", "curvature.png", "snapshots.png", "fields.pvd", "checkpoint.npz",
           "analysis.json", "analysis_surface.vtu", "sweep_measures.json")
OUTPUT_PATTERNS = ("fields_*.vtu", "*.tmp")


def _clear_outputs(out: Path) -> None:
    """Remove an earlier run's outputs from ``out`` (its frames and analysis would otherwise
    outlive the new run's, and its checkpoint could be resumed by mistake); other files stay."""
    from ..analysis.report import PLOT_FILES

    files = [out / n for n in OUTPUTS + PLOT_FILES] + [f for pat in OUTPUT_PATTERNS for f in sorted(out.glob(pat))]
    for f in files:
        if f.is_file():
            f.unlink()


def _design_dict(design):
    from ..design.io import to_dict

    return to_dict(design)


def _material_dict(material):
    from ..materials import to_dict

    return to_dict(material)


def source_revision() -> str | None:
    """``git describe --always --dirty`` of the checkout the package runs from (a "-dirty" suffix:
    uncommitted changes, so the version alone does not name the code), or None when it is not a
    git checkout (an installed wheel) or git is missing."""
    import subprocess

    global _REVISION
    if _REVISION is False:
        _REVISION = None
        package = Path(__file__).resolve().parent.parent
        try:
            def git(*args):
                done = subprocess.run(["git", "-C", str(package), *args], capture_output=True, text=True, timeout=10)
                return done.stdout.strip() if done.returncode == 0 else ""

            top = git("rev-parse", "--show-toplevel")
            # the checkout must be groovemorph's own (src layout), not a project the package sits in
            if top and (Path(top) / "src" / "groovemorph").resolve() == package:
                _REVISION = git("describe", "--always", "--dirty") or None
        except (OSError, subprocess.SubprocessError):
            pass
    return _REVISION


_REVISION = False   # not looked up yet (once per process)


def _ngsolve_version():
    import ngsolve

    return ngsolve.__version__

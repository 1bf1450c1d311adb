"""simulate(design) -> Result: mesh the design, run the transient gel model, record measures.

This is the Python API behind ``groovemorph simulate``. The time-stepping generator does the
physics; this module only iterates it and hands each (t, state) to observers (curvature log,
VTU frames, checkpoints, progress bar). A solver failure keeps everything computed until then:
the results folder is complete up to the failure and summary.json says where and why.
"""
from __future__ import annotations

import math
import sys
import time
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .. import __version__
from ..provenance import provenance, source_revision
from ..design.model import Design
from ..errors import ConvergenceError, DesignError, GroovemorphError, MeshWarning, ResumeMismatch
from ..physics.protocol import boundary_potential
from .measure import MeasureLine
from .nodes import EdgeMidpoints
from .problem import GelProblem
# the settings' API, also importable from here (``from groovemorph.solve.simulate import SolverSettings``)
from .settings import (CURVATURE_MEASURE, NEWTON_ROUNDOFF_ONLY, ROUNDOFF_ONLY, SolverSettings,
                       key_settings_dict, settings_dict, settings_from_dict, settings_problems, without_roundoff)
from .stepping import run

__all__ = ["simulate", "Result", "build_mesh", "mesh_sizes", "mesh_warnings", "grooved_side", "source_revision", "OUTPUTS",
           "SolverSettings", "settings_dict", "key_settings_dict", "settings_from_dict", "settings_problems",
           "without_roundoff", "CURVATURE_MEASURE", "ROUNDOFF_ONLY", "NEWTON_ROUNDOFF_ONLY"]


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

    def __repr__(self) -> str:   # one line, not every array and the whole summary
        s = self.summary
        peak, low = s.get("peak_curvature_per_mm"), s.get("min_curvature_per_mm")
        kappa = "" if peak is None else f", kappa {low:.4g} to {peak:.4g} /mm"   # summary.json's signed extremes
        return (f"Result({s.get('status')!r}, {s.get('dim')}D, {s.get('dofs')} dofs, {s.get('steps')} steps to "
                f"t = {s.get('reached_time_s', math.nan):g} s{kappa}, out={self.out!r})")

    def __getstate__(self):   # picklable (a Dask worker's return, a notebook's cache): without the problem,
        return {**self.__dict__, "problem": None}   # which holds NGSolve objects and closures

    def final_frame(self):
        """The last state's fields as an in-memory :class:`groovemorph.analysis.results.Frame`
        (reference points [mm], quadratic cells, displacement, chemical_potential,
        polymer_fraction, swelling_ratio: io/frames.py), no results folder needed. Needs the
        run's problem (a Result read back from a pickle has none)."""
        from ..analysis.results import Frame, ResultsError, with_corner_cells
        from ..io.frames import frame_geometry, point_fields

        if self.problem is None or self.final_state is None:
            raise ResultsError("this Result carries no problem or state (unpickled, or no step taken): "
                               "open its results folder with groovemorph.open_results(folder)")
        points, cells, midpoints = frame_geometry(self.problem)
        return Frame(float(self.final_state.t), points, with_corner_cells(dict(cells)),
                     point_fields(self.problem, self.final_state.x, midpoints), self.out)


def grooved_side(design: Design) -> int:
    """-1 when every groove is on the bottom face (the top face is then measured), else +1."""
    sides = {g.side for g in design.grooves}
    return -1 if sides == {"bottom"} else +1


def build_mesh(design: Design, settings: SolverSettings):
    """The mesh simulate runs on: the 2D section (mesh.mesh_2d) or the 3D solid (mesh.mesh_3d)
    at the settings' sizes."""
    from .. import mesh as meshing

    if settings.dim == 2:
        return meshing.mesh_2d(design, size=settings.size, min_size=settings.min_size)
    return meshing.mesh_3d(design, size=settings.size)   # (refuses rounded corners: 2D sections only)


def mesh_warnings(design: Design, settings: SolverSettings) -> list[str]:
    """What is too coarse in the mesh build_mesh makes (mesh.mesh2d.coarse_layers_warning,
    mesh.mesh3d.coarse_grooves_warning), one line each: simulate issues them as MeshWarning
    and records them in summary.json's "warnings"; the CLI prints them before a run."""
    from ..mesh.mesh2d import coarse_layers_warning
    from ..mesh.mesh3d import coarse_grooves_warning

    if settings.dim == 3:
        text = coarse_grooves_warning(design, size=settings.size)
    else:
        text = coarse_layers_warning(settings.size, settings.min_size, "SolverSettings.min_size (--min-size)")
    return [text.removeprefix("warning: ")] if text else []


def mesh_sizes(design: Design, settings: SolverSettings) -> dict:
    """The element sizes [mm] build_mesh meshes the design with (the settings', else the
    mesher's defaults): 2D the bulk and the exposed faces', 3D the bulk and the grooves'."""
    from .. import mesh as meshing

    if settings.dim == 2:
        size, min_size = meshing.section_sizes(design, settings.size, settings.min_size)
        return {"size": size, "min_size": min_size}
    size, groove_size = meshing.solid_sizes(design, settings.size)
    return {"size": size, "groove_size": groove_size if design.grooves else None}   # (no grooves: unused)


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
    from ..design.model import expect_design
    from ..design.validate import validate
    from ..io import checkpoint as ckpt
    from ..io.frames import FrameWriter
    from ..io.results import CurvatureLog, write_design, write_summary

    expect_design(design, "simulate")
    bad = settings_problems(settings)
    if bad:
        raise GroovemorphError("; ".join(bad))
    problems = validate(design)
    if problems:
        raise DesignError(problems)
    if resume and out is None:
        raise GroovemorphError("resume=True continues a results folder: give it as out=")
    if settings.stepping.dt_min >= design.protocol.end_time:   # a rejected step could never be retried
        raise GroovemorphError(f"settings.stepping.dt_min = {settings.stepping.dt_min!r} s: below the run's end, "
                               f"{design.protocol.end_time:g} s")
    wall0 = time.perf_counter()
    out = Path(out) if out is not None else None
    identity = _resume_identity(design, settings)
    loaded = ckpt.load(out) if (resume and out is not None) else None
    if loaded is not None:
        differ = ckpt.mismatch(loaded[4], identity)
        if "version" in differ:   # a run continued by another version would be neither's
            made_by = (loaded[4] or {}).get("version") or "a version before 0.8.4"
            raise ResumeMismatch(f"cannot resume from {out}: its checkpoint was made by groovemorph {made_by}, this is "
                                 f"{__version__}; run afresh (without --resume), or continue it with {made_by}")
        if differ:
            raise ResumeMismatch(f"cannot resume from {out}: its checkpoint was made with a different "
                                   f"{', '.join(differ[:6])}{' ...' if len(differ) > 6 else ''}; "
                                   "run into a new folder (or without --resume to start this one afresh)")
    given_mesh = mesh is not None
    too_coarse = [] if given_mesh else mesh_warnings(design, settings)
    for text in too_coarse:
        warnings.warn(text, MeshWarning, stacklevel=2)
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
    resumed_from = None
    if loaded is not None:
        recent, history, ndof, frames, _ = loaded
        resumed_from = recent[0].t if recent and recent[0] is not None else None
        if ndof != problem.ndof:
            raise ResumeMismatch(f"cannot resume from {out}: checkpoint has {ndof} dofs, the mesh now has {problem.ndof}")
    writer = FrameWriter(out, problem, every=end / max(settings.frames, 1), frames=frames, midpoints=midpoints) if out is not None else None
    log = CurvatureLog(history)
    recent = (recent + [None, None, None])[:3]  # newest first
    start = recent[0]
    bar = None
    if not quiet:   # a large 3D run factorizes for minutes before its first step: say what it is solving
        print(f"{design.name}: {problem.dim}D mesh of {mesh.nv:,} vertices and {mesh.ne:,} elements, "
              f"{problem.ndof:,} dofs; {'resuming at t = ' + format(start.t, 'g') + ' s, ' if start else ''}"
              f"running to {end:g} s", file=sys.stderr, flush=True)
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
        error = f"interrupted {_stopped_after(log, recent[0]) or 'before the first step'}"
    except OSError as exc:   # the results folder cannot be written (a full disk, a read-only mount)
        if out is None:      # nothing is written: not this
            raise
        status, unwritable = "failed", exc
        where = _stopped_after(log, recent[0])
        error = f"cannot write the results folder{' ' + where if where else ''}: {_os_reason(exc)}"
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
        "warnings": too_coarse,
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
        "resumed_from_s": resumed_from,   # None: run from t = 0 by this process
        "wall_time_s": time.perf_counter() - wall0,
        "design": _design_dict(design),
        "material": _material_dict(design.material),
        "solver": {**settings_dict(settings), "linear_solver_used": problem.linear_solver,
                   "compile_used": problem.compile, "precision_used": problem.precision,
                   "assembly_used": problem.assembly},
        "version": __version__,
        "provenance": provenance(),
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


def _stopped_after(log, state) -> str:
    """Where a run stopped between steps ("after t = ... s (step n)", "" before the first),
    with a history row written after the last kept state dropped: history and state stay together."""
    if state is None:
        return ""
    if log.rows and log.rows[-1][0] > state.t:
        log.rows.pop()
    return f"after t = {state.t:.6g} s (step {state.step})"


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
    return {"design": d, "settings": st, "version": __version__}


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


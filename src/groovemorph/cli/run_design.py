"""Shared by simulate and demo: run a design into a folder, plot, print a one-screen summary."""
from __future__ import annotations

import dataclasses
import json
import sys
import warnings
from pathlib import Path

from ..design.model import shorten
from ..errors import MeshWarning
from ._common import print_json


def run_design(design, out, dim=2, size=None, min_size=None, end=None, resume=False, quiet=False, stepping=None,
               threads=1, linear_solver="auto", reuse_factorization="auto", precision="auto", width="plane_strain",
               assembly="auto", settings=None):
    """``stepping``: StepSettings (None = the defaults); ``threads``, ``linear_solver``,
    ``reuse_factorization``, ``precision``, ``width``, ``assembly``: see
    :class:`~groovemorph.solve.discretization.Discretization`; ``settings``: SolverSettings to run
    with instead of all of these but ``threads`` (simulate --settings-from)."""
    from ..physics.protocol import boundary_potential
    from ..solve.problem import Discretization
    from ..solve.simulate import SolverSettings, simulate
    from ..solve.stepping import StepSettings
    from ..viz.plots import plot_curvature

    if end is not None:
        full = design.protocol.end_time
        if end > full * (1 + 1e-9):
            from ..errors import GroovemorphError

            raise GroovemorphError(f"--end {end:g} s is after the end of the design's protocol ({full:g} s); "
                                   "lengthen its [protocol] stages instead")
        design = shorten(design, end)
    from ..io import checkpoint

    if resume and not (Path(out) / checkpoint.FILE).exists():
        if (Path(out) / "summary.json").exists():   # starting afresh would delete that run's results
            from ..errors import GroovemorphError

            raise GroovemorphError(f"--resume: {out} holds a run (summary.json) but no {checkpoint.FILE} to resume "
                                   "from; without --resume the run starts afresh and replaces it, or choose another --out")
        print(f"{out}: no checkpoint to resume from; starting the run afresh", file=sys.stderr)
    if settings is not None:
        settings = dataclasses.replace(settings, discretization=dataclasses.replace(settings.discretization, threads=threads))
    else:
        settings = SolverSettings(dim=dim, size=size, min_size=min_size, stepping=stepping or StepSettings(),
                                  discretization=Discretization(threads=threads, linear_solver=linear_solver,
                                                                reuse_factorization=reuse_factorization,
                                                                precision=precision, width=width,
                                                                assembly=assembly))
    dim = settings.dim
    from ._common import warn_coarse_grooves, warn_coarse_layers

    if dim == 3:
        warn_coarse_grooves(design, size=settings.size)
    else:
        warn_coarse_layers(settings.size, settings.min_size)
    from ..errors import ResumeMismatch

    with warnings.catch_warnings():   # printed above, before the run starts
        warnings.simplefilter("ignore", MeshWarning)
        try:
            result = simulate(design, settings, out=out, resume=resume, quiet=quiet)
        except ResumeMismatch as exc:
            explained = _explain_resume_mismatch(out, design, settings)
            if explained is None:
                raise
            raise ResumeMismatch(explained) from exc
    starts = boundary_potential(design.material, design.protocol).stage_starts()[1:]
    plot_curvature(result.times, result.curvature, result.curvature_fit, path=f"{out}/curvature.png",
                   title=f"{design.name} ({design.material.name}, {dim}D)", stage_starts=starts)
    if len(result.times) > 1:
        from ..viz.snapshots import snapshot_sheet

        snapshot_sheet(out, path=f"{out}/snapshots.png")
    return result


def _explain_resume_mismatch(out, design, settings) -> str | None:
    """What differs between a results folder's checkpoint and the run asked for, with both
    values and how to resume it (the options it was made with); None when only the version
    differs (simulate's own message says that)."""
    from ..io import checkpoint
    from ..solve.simulate import _resume_identity

    saved = checkpoint.load(out)[4]
    diffs = [d for d in checkpoint.differences(saved, _resume_identity(design, settings)) if d[0] != "version"]
    if not diffs:
        return None
    parts, hints = [], []
    for key, then, now in diffs[:6]:
        if key == "design.protocol.stages":
            parts.append(f"protocol {_stages(then)} in the checkpoint, {_stages(now)} now")
            end = _stages_end(then)
            if end is not None and end < design.protocol.end_time:
                cut = _resume_identity(shorten(design, end), settings)["design"]["protocol"]["stages"]
                if json.loads(json.dumps(cut, default=str)) == then:
                    hints.append(f"--end {end:g}s resumes it to the end it was run to (a longer run starts afresh)")
                    continue
            hints.append("the design's [protocol] has changed since it was made")
        else:
            parts.append(f"{key} = {_short(then)} in the checkpoint, {_short(now)} now")
    if len(diffs) > 6:
        parts.append(f"and {len(diffs) - 6} more")
    if any(k.startswith("settings.") for k, _, _ in diffs):
        hints.append(f"--settings-from {out} takes the solver settings it was made with")
    if any(k.startswith("design.") and k != "design.protocol.stages" for k, _, _ in diffs):
        hints.append("the design has changed since it was made")
    hints.append("or run into a new folder (without --resume this one starts afresh)")
    return f"cannot resume from {out}: {'; '.join(parts)}. To resume: {'; '.join(hints)}"


def _stages(stages) -> str:
    if not isinstance(stages, list):
        return _short(stages)
    return " + ".join(f"{st.get('kind')} {st.get('duration')}" if isinstance(st, dict) else _short(st) for st in stages)


def _stages_end(stages) -> float | None:
    """The total duration [s] of a checkpoint's stages (their durations with units, "600 s")."""
    from ..errors import GroovemorphError
    from ..units import parse

    try:
        return sum(parse(st["duration"], "time") for st in stages)
    except (TypeError, KeyError, GroovemorphError):
        return None


def _short(value) -> str:
    text = "unset" if value is None else value if isinstance(value, str) else json.dumps(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _present(out):
    names = ("summary.json", "curvature.csv", "curvature.png", "snapshots.png", "fields.pvd")
    return [n for n in names if (Path(out) / n).exists()]


def _k(x) -> str:
    return "n/a" if x is None else f"{x:.5f} /mm"


def _t(x) -> str:
    return "n/a" if x is None else f"{x:.1f} s"


def _most_negative(s) -> str:
    """The most negative curvature, or that it never went negative (not "0.00000 at t = 0")."""
    k = s.get("min_curvature_per_mm")
    if k is None:
        return "n/a"
    if k >= 0:
        return "never negative (the bending did not reverse)"
    from ..analysis.results import REVERSAL_FRACTION, bending_reversed

    note = "" if bending_reversed(s) else f" (smaller than {REVERSAL_FRACTION:.0%} of the peak: noise, not a reversal)"
    return f"{_k(k)} at t = {_t(s['time_of_min_s'])}{note}"


def measure_note(design) -> str | None:
    """Why the end-tangent curvature does not describe this design's shape (grooves on both
    faces, inclined or radial grooves, an outline that is no rectangle), or None."""
    import math

    reasons = []
    if len({g.side for g in design.grooves}) == 2:
        reasons.append("grooves on both faces")
    inclined = sorted({round(math.degrees(g.angle), 1) for g in design.grooves
                       if g.pattern == "parallel" and abs(math.degrees(g.angle) - 90.0) > 0.5})
    if inclined:
        reasons.append(f"grooves at {', '.join(f'{a:g}' for a in inclined)} deg to the length")
    if any(g.pattern == "radial" for g in design.grooves):
        reasons.append("radial grooves")
    if design.sheet.outline.kind != "rectangle":
        reasons.append(f"a{'n' if design.sheet.outline.kind[0] in 'aeiou' else ''} "
                       f"{design.sheet.outline.kind.replace('_', ' ')} outline")
    if not reasons:
        return None
    return (f"the curvature above is one number for a strip with grooves across it (the angle between the end "
            f"tangents of a line along its length, over that length); with {' and '.join(reasons)} the sheet "
            "bends otherwise: `groovemorph analyze` on the results folder fits a helix, a screw and a cone and "
            "maps the curvatures")


def report(result, as_json=False, design=None) -> int:
    """Print the one-screen summary of a run (or summary.json with ``as_json``); ``design``: the
    run's, for a note when the curvature line does not describe its shape."""
    s = result.summary
    if as_json:
        print_json(s)
    else:
        lines = [
            f"status            {s['status']}" + (f": {s['error']}" if s["error"] else ""),
            f"mesh              {s['dim']}D, {s['elements']} elements, {s['dofs']} dofs",
            f"time              {s['reached_time_s']:.1f} of {s['end_time_s']:.1f} s in {s['steps']} steps, "
            f"{s['newton_iterations']} Newton iterations ({s['rejected_steps']} rejected, {s.get('chord_iterations', 0)} "
            f"chord steps; {s['factorizations']} factorizations by this process: a resumed run counts its own), "
            f"wall {s['wall_time_s']:.1f} s "
            f"({s['solver']['linear_solver_used']}, {s['solver']['discretization']['threads']} thread(s))",
            f"peak curvature    {_k(s['peak_curvature_per_mm'])} at t = {_t(s['time_of_peak_s'])} "
            f"(circle fit {_k(s['peak_curvature_fit_per_mm'])})",
            f"most negative     {_most_negative(s)}",
            f"final curvature   {_k(s['final_curvature_per_mm'])}",
            f"results           {result.out}/ ({', '.join(_present(result.out))})",
        ]
        note = measure_note(design) if design is not None else None
        if note:
            lines.append(f"note              {note}")
        print("\n".join(lines))
    return 0 if s["status"] == "ok" else 1

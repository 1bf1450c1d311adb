"""Worker side: run one case into its folder and return its outcome (a small dict).

``run_case`` is what the local pool and Dask workers execute. It never raises for a case that
fails: a solver failure is in summary.json (written by simulate), an error raised by the
pipeline (DesignError, MeshError, ...) is written as a failed summary.json so a rerun does not
repeat it, and any other exception (a bug, a full disk) is returned but not written, so a
rerun tries again. A killed worker leaves the folder without summary.json: the next run
resumes the case from its checkpoint.
"""
from __future__ import annotations

import json
import os
import platform
import time
import warnings
from dataclasses import dataclass
from pathlib import Path

from .. import __version__
from ..errors import GroovemorphError, MeshWarning, ResumeMismatch

MARKER = "sweep_attempt.json"     #: written when a worker starts a case (who, when)
MEASURES = "sweep_measures.json"  #: 3D shape measures (helix, cone) of a finished case
SUMMARY = "summary.json"


@dataclass(frozen=True)
class CaseTask:
    """What a worker needs: the case folder (absolute; shared by all machines of a cluster),
    the normalized design and the solver settings. ``token`` identifies the attempt."""

    case_id: str
    out: str
    design: object
    settings: object
    token: str = ""


def finished(case_dir, rerun_failed: bool = False) -> dict | None:
    """The summary of a finished case (status ok or failed), else None."""
    from ..io.results import summary_if_readable

    summary = summary_if_readable(case_dir) or {}
    status = summary.get("status")
    if status == "ok" or (status == "failed" and not rerun_failed):
        return summary
    return None


def started_by(case_dir, token: str) -> bool:
    """Did the attempt ``token`` start this case (its marker carries the token)?"""
    try:
        return json.loads((Path(case_dir) / MARKER).read_text()).get("token") == token
    except (OSError, ValueError):
        return False


def mark_started(task: CaseTask) -> Path:
    """Create the case folder and write the marker saying which attempt started it (a worker
    function must call this first: the local pool tells a culprit from a bystander by it)."""
    out = Path(task.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / MARKER).write_text(json.dumps({"token": task.token, "pid": os.getpid(), "node": platform.node(),
                                          "started": time.time()}) + "\n")
    return out


def run_case(task: CaseTask) -> dict:
    """Simulate the case (resuming from a checkpoint) and return its outcome (see module doc)."""
    from ..io.results import write_summary
    from .cases import one_line
    from ..solve.simulate import settings_dict, simulate

    out = mark_started(task)
    wall0 = time.perf_counter()
    try:
        with warnings.catch_warnings():   # a coarse [run] mesh: the sweep warned once, not per case
            warnings.simplefilter("ignore", MeshWarning)
            try:
                simulate(task.design, task.settings, out=out, resume=True, quiet=True)
            except ResumeMismatch:        # a checkpoint of another version or case: start the case afresh
                simulate(task.design, task.settings, out=out, quiet=True)
    except GroovemorphError as exc:   # DesignError, MeshError, ...: deterministic, so recorded
        write_summary(out, {"status": "failed", "error": one_line(exc), "error_type": type(exc).__name__,
                            "dim": task.settings.dim, "wall_time_s": time.perf_counter() - wall0,
                            **_design_record(task.design),
                            "solver": settings_dict(task.settings), "version": __version__})
    except Exception as exc:  # noqa: BLE001 -- anything else: report, do not cache
        return {"status": "failed", "error": one_line(exc) or repr(exc), "error_type": type(exc).__name__,
                "wall_time_s": time.perf_counter() - wall0}
    summary = finished(out) or {"status": "failed", "error": "no summary.json after the run",
                                "error_type": "RuntimeError"}
    return outcome(summary, out)


def _design_record(design) -> dict:
    """{"design": ..., "material": ...} as a summary records them (a failed case keeps what it
    was asked to run: simulate writes design.toml only once the design has meshed)."""
    from ..design import to_dict
    from ..materials import to_dict as material_dict

    try:
        return {"design": to_dict(design), "material": material_dict(design.material)}
    except Exception:  # noqa: BLE001 -- a design too broken to write: the error says why
        return {}


def outcome(summary: dict, case_dir=None) -> dict:
    """The table's share of a summary.json (scalars only) plus 3D shape measures if any."""
    skip = {"design", "material", "solver", "provenance", "version"}
    out = {k: v for k, v in summary.items() if k not in skip and (v is None or isinstance(v, (int, float, str)))}
    if out.get("status") == "failed" and not out.get("error_type"):
        out["error_type"] = "ConvergenceError"   # simulate records solver failures itself
    if case_dir is not None and summary.get("status") == "ok" and summary.get("dim") == 3:
        out.update(measures(case_dir))
    return out


def measures(case_dir) -> dict:
    """Helix / cone measures at the last frame where they apply (cached in sweep_measures.json);
    {} when none apply or the analysis fails (the reason is kept in the file)."""
    path = Path(case_dir) / MEASURES
    try:
        return json.loads(path.read_text()).get("measures", {})
    except (OSError, ValueError):
        pass
    from ..analysis.report import analyze_results
    from ..analysis.results import open_results

    try:
        rep = analyze_results(open_results(case_dir))
        result, note = shape_measures(rep), None
    except GroovemorphError as exc:
        result, note = {}, str(exc)
    tmp = path.with_suffix(".tmp")
    tmp.write_text(json.dumps({"measures": result, "note": note}, indent=2) + "\n")
    os.replace(tmp, path)
    return result


def shape_measures(report: dict) -> dict:
    """Flat columns from an analysis report (groovemorph.analysis.analyze_results): helix fit
    and screw measure (lengths mm, angles rad) and cone/frustum heights, at the report's
    selected time."""
    m = report.get("measures", {})
    out = {}
    hx = m.get("helix")
    if hx:
        f = hx.get("fit", {})
        out.update({"helix_time_s": hx.get("time_s"), "helix_radius_mm": f.get("radius"),
                    "helix_pitch_mm": f.get("pitch"), "helix_gamma_rad": f.get("gamma"),
                    "helix_loops": f.get("loops"), "helix_kappa_b_per_mm": f.get("kappa_b"),
                    "helix_rms_mm": f.get("rms")})
        sw = hx.get("screw") or {}
        out.update({"helix_screw_pitch_mm": sw.get("pitch"), "helix_screw_loops": sw.get("loops"),
                    "helix_screw_radius_mm": sw.get("radius"), "helix_screw_gamma_rad": sw.get("gamma")})
    cn = m.get("cone")
    if cn:
        c = cn.get("measures", {})
        cone = c.get("cone") or {}
        out.update({"cone_time_s": cn.get("time_s"), "cone_height_centre_mm": c.get("height_centre"),
                    "cone_height_edge_mm": c.get("height_edge"), "cone_alpha_centre_rad": c.get("alpha_centre"),
                    "cone_alpha_edge_rad": c.get("alpha_edge"), "cone_alpha_fit_rad": cone.get("alpha")})
    return out

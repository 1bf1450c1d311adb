"""The solver settings of a run (a frozen dataclass over the discretization's and the time
stepping's) as plain data and back: what summary.json records, what cache keys hash (without
the fields that change results by round-off only), and what is wrong with a given set.
"""
from __future__ import annotations

import dataclasses
import json
import numbers
from dataclasses import dataclass

from ..errors import GroovemorphError
from ..units import is_finite_real
from .discretization import Discretization
from .stepping import StepSettings


@dataclass(frozen=True)
class SolverSettings:
    """How a design is solved: ``dim`` 2 (the plane-strain section) or 3 (the solid), element
    sizes [mm] (None: the mesher's defaults), the discretization, the time stepping, and what is
    written (about ``frames`` VTU frames, a checkpoint every ``checkpoint_every`` steps)."""

    dim: int = 2
    size: float | None = None        #: bulk element size [mm]; None = mesher default
    min_size: float | None = None    #: element size at exposed faces (2D grading) [mm]
    discretization: Discretization = Discretization()
    stepping: StepSettings = StepSettings()
    frames: int = 60                 #: about this many VTU frames over the run
    checkpoint_every: int = 10       #: steps between checkpoints (0 = none)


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
    from ..design.field_types import field_problems   # the design's type check, on the settings' annotations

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
            wrong = field_problems(cls, name, value, f"{where}.{name}")
            if wrong:
                raise GroovemorphError(wrong[0])
            values[name] = value
    try:
        return cls(**values)
    except (TypeError, ValueError) as exc:
        raise GroovemorphError(f"{where}: {exc}") from None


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

"""The cases of a sweep: points of the product x Latin hypercube, their designs and stable ids.

A case's id is a hash of its full normalized design (groovemorph.design.to_dict of the design
that runs, protocol already shortened by [run] end; the design name left out) and of the
solver settings, so the same physics in two sweeps -- or a rerun -- maps to the same folder.
"""
from __future__ import annotations

import copy
import hashlib
import itertools
import json
from dataclasses import dataclass

from ..errors import GroovemorphError
from ..units import INTERNAL, parse
from .spec import SweepSpec, set_key

ID_LENGTH = 16   # hex digits of sha256 (64 bits: no collision in any realistic cache)


@dataclass(frozen=True)
class Case:
    """One point of the sweep: ``values`` {key: value as written into the design},
    ``columns`` {column: internal-unit float / number / string}, the normalized ``design``
    (None if the combination is invalid, then ``error`` says why) and its ``case_id``."""

    index: int
    values: dict
    columns: dict
    design: object | None
    error: str | None
    case_id: str
    error_type: str | None = None


def column_name(key: str, kind: str | None) -> str:
    """Table column of a varied key: "grooves.0.width" (length) -> "grooves.0.width_mm"."""
    if kind is None:
        return key
    unit = INTERNAL[kind].replace("**", "")
    unit = unit.replace("1/", "per_").replace("/", "_per_")
    return f"{key}_{unit}"


def column_value(value, kind: str | None, key: str = "value"):
    """A varied value for the table: quantities in internal units (float), others as given."""
    if kind is None:
        return value
    return parse(value, kind, key)


def points(spec: SweepSpec) -> list[dict]:
    """{key: design value} for every case, in sweep order: the product of the grid axes (last
    axis fastest), and for each of its points the Latin hypercube sample."""
    from ..design.io import fmt

    grid = [dict(zip([a.key for a in spec.axes], combo))
            for combo in itertools.product(*[a.values for a in spec.axes])]
    if not spec.intervals:
        return grid
    lhs = latin_hypercube(spec)
    out = []
    for g in grid:
        for row in lhs:
            p = dict(g)
            for iv, x in zip(spec.intervals, row):
                p[iv.key] = fmt(float(x), iv.kind) if iv.kind else float(x)
            out.append(p)
    return out


def latin_hypercube(spec: SweepSpec):
    """(n, k) array of the sample in internal units (scipy.stats.qmc.LatinHypercube, seeded)."""
    from scipy.stats import qmc

    k = len(spec.intervals)
    try:
        sampler = qmc.LatinHypercube(d=k, rng=spec.sample.seed)
    except TypeError:   # scipy < 1.15 calls it seed
        sampler = qmc.LatinHypercube(d=k, seed=spec.sample.seed)
    unit = sampler.random(spec.sample.n)
    return qmc.scale(unit, [iv.low for iv in spec.intervals], [iv.high for iv in spec.intervals])


def build_design(spec: SweepSpec, values: dict):
    """The design of one case (protocol shortened to [run] end); raises DesignError."""
    from ..design.model import shorten
    from ..design import from_dict

    data = copy.deepcopy(spec.base)
    for key, value in values.items():
        set_key(data, key, value)
    design = from_dict(data, spec.base_dir)
    if spec.run.end is not None:
        design = shorten(design, spec.run.end)
    return design


def one_line(exc) -> str:
    """An error's message on one line (a DesignError's problems joined by '; ')."""
    problems = getattr(exc, "problems", None)
    return "; ".join(problems) if problems else str(exc)


def type_name(exc) -> str:
    return type(exc).__name__


def _digest(obj) -> str:
    text = json.dumps(obj, sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:ID_LENGTH]


def case_id(design, settings) -> str:
    """Stable id of (normalized design, solver settings); the design's name does not count."""
    from ..design import to_dict
    from ..solve.settings import key_settings_dict

    d = to_dict(design)
    d.pop("name", None)
    return _digest({"design": d, "solver": key_settings_dict(settings)})


def expand(spec: SweepSpec) -> list[Case]:
    """Every case of the sweep, in order; invalid combinations carry their DesignError."""
    settings = spec.run.solver_settings()
    cases = []
    for i, values in enumerate(points(spec)):
        cols = {column_name(k, spec.kind(k)): column_value(v, spec.kind(k), k) for k, v in values.items()}
        try:
            design, error, etype = build_design(spec, values), None, None
            cid = case_id(design, settings)
        except GroovemorphError as exc:   # DesignError: an invalid combination
            design, error, etype = None, one_line(exc), type_name(exc)
            cid = _digest({"invalid": values, "base": spec.base})
        cases.append(Case(i, values, cols, design, error, cid, etype))
    return cases

"""SWEEP.toml -> :class:`SweepSpec`: the base design, the parameters to vary and how to run a case.

Format (docs/sweeps.md)::

    base = "strip.toml"          # a design file relative to this file, or "builtin:pasta_strip"
    [vary]
    "grooves.0.width" = ["0.5 mm", "1.0 mm"]                          # list
    "grooves.0.gap" = { start = "1.5 mm", stop = "2.5 mm", num = 3 }  # range, stop included
    "grooves.0.depth" = { start = "0.5 mm", stop = "1 mm", step = "0.25 mm" }
    "sheet.thickness" = { min = "1.5 mm", max = "2.5 mm" }            # Latin hypercube dimension
    [sample]                     # needed by {min, max} entries
    n = 8
    seed = 1
    [run]
    dim = 2                      # size, min_size, end, frames, workers optional
    [map]                        # optional: the design-map axes and measure
    x = "grooves.0.width"

Lists and ranges form the full product; {min, max} entries are sampled together by a Latin
hypercube of ``n`` points (scipy.stats.qmc, ``seed``) for every point of that product.
"""
from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass
from pathlib import Path

from ..errors import GroovemorphError, ProblemsError
from ..examples import BUILTIN   # "builtin:NAME" names a built-in example
from ..units import INTERNAL, parse

TOP_KEYS = ("base", "name", "vary", "sample", "run", "map")
RUN_KEYS = ("dim", "size", "min_size", "end", "frames", "workers")
MAP_KEYS = ("x", "y", "measure")
_KINDS = tuple(k for k in INTERNAL if k != "dimensionless")
#: cases a sweep may have at most (the product of its axes times the sample's n): each case is a
#: simulation of seconds to hours, so more is a typo (a step in the wrong unit), and lists of
#: millions would hang `sweep` before it says anything
MAX_CASES = 10_000


class SweepError(ProblemsError):
    """A sweep file that cannot be used: one line per problem, each naming its key
    (``problems``: every problem :func:`sweep_from_dict` found, as ``groovemorph check`` lists
    a design's)."""


@dataclass(frozen=True)
class Axis:
    """A grid parameter: ``values`` as written into the design's TOML tables; ``kind`` is the
    quantity kind ("length", "angle", ...) or None for plain numbers/strings."""

    key: str
    kind: str | None
    values: tuple


@dataclass(frozen=True)
class Interval:
    """A Latin hypercube parameter: bounds in internal units (mm, s, rad, ...)."""

    key: str
    kind: str | None
    low: float
    high: float


@dataclass(frozen=True)
class Sample:
    n: int
    seed: int


@dataclass(frozen=True)
class RunSettings:
    """[run]: dim (2/3), element sizes [mm], end time [s] (shortens the protocol), VTU frames
    per case, worker processes (None = the cores)."""

    dim: int = 2
    size: float | None = None
    min_size: float | None = None
    end: float | None = None
    frames: int | None = None
    workers: int | None = None

    def solver_settings(self):
        from ..solve.settings import SolverSettings

        extra = {"frames": self.frames} if self.frames is not None else {}
        return SolverSettings(dim=self.dim, size=self.size, min_size=self.min_size, **extra)


@dataclass(frozen=True)
class MapSpec:
    x: str | None = None
    y: str | None = None
    measure: str = "peak_curvature_per_mm"


@dataclass(frozen=True)
class SweepSpec:
    name: str
    base: dict             #: the base design as TOML tables (groovemorph.design.to_dict)
    base_dir: Path | None  #: where files named in the design are looked up
    base_source: str       #: the ``base`` entry as written
    axes: tuple            #: Axis, in file order (the last one varies fastest)
    intervals: tuple       #: Interval, in file order
    sample: Sample | None
    run: RunSettings
    map: MapSpec

    @property
    def keys(self) -> list[str]:
        return [a.key for a in self.axes] + [i.key for i in self.intervals]

    def kind(self, key: str) -> str | None:
        return {p.key: p.kind for p in (*self.axes, *self.intervals)}[key]


def load_sweep(path) -> SweepSpec:
    """Read a SWEEP.toml file (``base`` relative to it)."""
    path = Path(path)
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8-sig"))   # a byte-order mark is no TOML
    except FileNotFoundError:
        raise SweepError(f"{path}: no such file") from None
    except tomllib.TOMLDecodeError as exc:
        raise SweepError(f"{path}: not valid TOML ({exc})") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise SweepError(f"{path}: cannot read ({exc})") from None
    data.setdefault("name", path.stem)
    return sweep_from_dict(data, path.parent)


def sweep_from_dict(data: dict, base_dir=None) -> SweepSpec:
    """Build a SweepSpec from the tables of a SWEEP.toml (``base`` relative to ``base_dir``)."""
    from ..design import load, to_dict
    from ..design.reader import suggest

    problems = [f"sweep.{key}: unknown key{suggest(key, TOP_KEYS)}" for key in data if key not in TOP_KEYS]

    def attempt(read, *args):
        """read(*args), or None with its problems collected: every section is checked."""
        try:
            return read(*args)
        except ProblemsError as exc:
            problems.extend(exc.problems)
        except GroovemorphError as exc:   # a unit or a design value of a [vary] entry
            problems.append(str(exc))
        return None

    base_source = data.get("base")
    if not isinstance(base_source, str):
        raise SweepError([*problems, 'sweep: missing base = "DESIGN.toml" (or "builtin:NAME")'])
    base_path = _base_path(base_source, base_dir)
    base = to_dict(load(base_path))
    vary = attempt(_table, data, "vary")
    if vary == {}:
        problems.append('sweep: [vary] names no parameter (e.g. "grooves.0.width" = ["1 mm", "1.5 mm"])')
    axes, intervals = [], []
    sampled = False
    for key, spec in (vary or {}).items():
        is_interval = isinstance(spec, dict) and ("min" in spec or "max" in spec)
        sampled = sampled or is_interval
        parameter = attempt(_parameter, key, spec, base)
        if parameter is not None:
            (intervals if is_interval else axes).append(parameter)
    sample = attempt(_sample, attempt(_table, data, "sample") or {}, sampled)
    run = attempt(_run, attempt(_table, data, "run") or {})
    mp = attempt(_map, attempt(_table, data, "map") or {}, list(vary or {}))   # the keys as written
    problems.extend(_unknown_keys(base, base_path.parent, axes, intervals))
    if not problems:
        attempt(_check_count, "sweep: the product of the [vary] entries" + (" times [sample] n" if sample else ""),
                math.prod(len(a.values) for a in axes) * (sample.n if sample else 1))
    if problems:
        raise SweepError(problems)
    spec = SweepSpec(name=str(data.get("name", "sweep")), base=base, base_dir=base_path.parent,
                     base_source=base_source, axes=tuple(axes), intervals=tuple(intervals),
                     sample=sample, run=run, map=mp)
    return spec


def _check_count(what: str, cases: int) -> None:
    if cases > MAX_CASES:
        raise SweepError(f"{what} makes {cases:,} cases, more than the {MAX_CASES:,} a sweep may have "
                         "(check the values' units)")


def _base_path(source: str, base_dir) -> Path:
    """The base design's file: "builtin:NAME", a path (relative to the sweep file), or a bare
    example name where no such file is (as everywhere a design is named)."""
    from ..examples import resolve

    if source.startswith(BUILTIN):
        return resolve(source)
    p = Path(source)
    p = p if p.is_absolute() or base_dir is None else Path(base_dir) / p
    example = resolve(source)
    return example if not p.is_file() and example.is_file() else p


def _table(data, key) -> dict:
    t = data.get(key, {})
    if not isinstance(t, dict):
        raise SweepError(f"sweep.{key}: expected a table [{key}], got {t!r}")
    return t


def quantity_kind(value) -> str | None:
    """The quantity kind of a string like "1.5 mm" ("length"), or None for anything else."""
    if not isinstance(value, str):
        return None
    for kind in _KINDS:
        try:
            parse(value, kind)
            return kind
        except GroovemorphError:
            continue
    return None


def get_key(data, key: str, default=None):
    """The value at a dotted key ("grooves.0.width") of nested tables/lists, or ``default``."""
    cur = data
    for part in key.split("."):
        if isinstance(cur, list) and part.isdigit() and int(part) < len(cur):
            cur = cur[int(part)]
        elif isinstance(cur, dict) and part in cur:
            cur = cur[part]
        else:
            return default
    return cur


def set_key(data, key: str, value) -> None:
    """Set a dotted key in nested tables (missing tables are created, list indices must exist)."""
    parts = key.split(".")
    cur = data
    for i, part in enumerate(parts):
        last = i == len(parts) - 1
        where = ".".join(parts[:i + 1])
        if isinstance(cur, list):
            if not part.isdigit() or int(part) >= len(cur):
                raise SweepError(f"[vary] {key}: {where}: no such entry (the list has {len(cur)})")
            if last:
                cur[int(part)] = value
            else:
                cur = cur[int(part)]
        elif isinstance(cur, dict):
            if last:
                cur[part] = value
            else:
                cur = cur.setdefault(part, {})
        else:
            raise SweepError(f"[vary] {key}: {'.'.join(parts[:i])} is a value, not a table")


def _parameter(key, spec, base):
    if not isinstance(key, str) or not key:
        raise SweepError(f"[vary] {key!r}: expected a dotted design key like \"grooves.0.width\"")
    set_key(_copy(base), key, None)   # the path exists (or can be created)
    if isinstance(spec, list):
        if not spec:
            raise SweepError(f"[vary] {key}: empty list")
        values = tuple(spec)
    elif isinstance(spec, dict) and ("min" in spec or "max" in spec):
        return _interval(key, spec, base)
    elif isinstance(spec, dict):
        values = _range(key, spec)
    else:
        values = (spec,)
    kinds = {quantity_kind(v) for v in values}
    if len(kinds) > 1:
        raise SweepError(f"[vary] {key}: values of different kinds ({', '.join(map(repr, values))})")
    kind = kinds.pop()
    if kind is None and len({"number" if isinstance(v, (int, float)) and not isinstance(v, bool) else type(v).__name__
                             for v in values}) > 1:
        # plain values of mixed types ("rubber" and 5, true and "yes") make no table column
        raise SweepError(f"[vary] {key}: values of different types ({', '.join(map(repr, values))})")
    _check_kind(key, kind, base, values)
    return Axis(key, kind, values)


def _check_kind(key, kind, base, values=()):
    base_kind = quantity_kind(get_key(base, key))
    if base_kind is not None and kind is None:   # why a value is no quantity: "nan mm", "1.5 mx"
        for v in values:
            if isinstance(v, str):
                try:
                    parse(v, base_kind)
                except GroovemorphError as exc:
                    raise SweepError(f"[vary] {key}: {exc}") from None
    if base_kind is not None and kind != base_kind:
        raise SweepError(f"[vary] {key}: the base design has {get_key(base, key)!r} ({base_kind}); "
                         f"give the values as {base_kind} quantities with a unit")


def _bound(key, spec, name, kind=None):
    if name not in spec:
        raise SweepError(f"[vary] {key}: missing {name}")
    v = spec[name]
    k = quantity_kind(v)
    if k is None:
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise SweepError(f"[vary] {key}.{name}: expected a quantity like \"1 mm\" or a number, got {v!r}")
        if kind is not None:
            raise SweepError(f"[vary] {key}.{name}: {v!r} has no unit (the other bounds are {kind})")
        return None, v
    if kind is not None and k != kind:
        raise SweepError(f"[vary] {key}.{name}: {v!r} is not a {kind} like the other bounds")
    return k, parse(v, k, f"[vary] {key}.{name}")


def _range(key, spec):
    from ..design.io import fmt

    allowed = ("start", "stop", "num", "step")
    for k in spec:
        if k not in allowed:
            raise SweepError(f"[vary] {key}.{k}: unknown key (a range has start, stop and num or step; "
                             f"a Latin hypercube parameter has min and max)")
    kind, start = _bound(key, spec, "start")
    kind2, stop = _bound(key, spec, "stop", kind)
    kind = kind or kind2
    if ("num" in spec) == ("step" in spec):
        raise SweepError(f"[vary] {key}: give a range either num (number of values) or step")
    if "num" in spec:
        num = spec["num"]
        if isinstance(num, bool) or not isinstance(num, int) or num < 1:
            raise SweepError(f"[vary] {key}.num: expected a whole number >= 1, got {num!r}")
        _check_count(f"[vary] {key}.num", num)
        xs = [start] if num == 1 else [start + (stop - start) * i / (num - 1) for i in range(num)]
        if num > 1:
            xs[-1] = stop
    else:
        _, step = _bound(key, spec, "step", kind)
        if step == 0 or (stop - start) * step < 0:
            raise SweepError(f"[vary] {key}.step: {spec['step']!r} does not lead from start to stop")
        ratio = (stop - start) / step * (1 + 1e-12) + 1e-9
        n = int(math.floor(ratio)) + 1 if math.isfinite(ratio) and ratio < 1e15 else 10 ** 15
        _check_count(f"[vary] {key}.step: {spec['step']!r} from start to stop", n)
        xs = [start + i * step for i in range(n)]
        if abs(xs[-1] - stop) <= 1e-9 * max(abs(step), abs(stop)):
            xs[-1] = stop
    if kind is None:   # plain numbers: whole numbers stay whole (a groove count)
        ints = all(isinstance(spec.get(k, 0), int) for k in ("start", "stop", "step"))
        ints = ints and all(float(x).is_integer() for x in xs)
        return tuple(int(round(x)) if ints else float(x) for x in xs)
    return tuple(fmt(x, kind) for x in xs)


def _interval(key, spec, base):
    for k in spec:
        if k not in ("min", "max"):
            raise SweepError(f"[vary] {key}.{k}: unknown key (a Latin hypercube parameter has min and max)")
    kind, lo = _bound(key, spec, "min")
    kind2, hi = _bound(key, spec, "max", kind)
    kind = kind or kind2
    if not hi > lo:
        raise SweepError(f"[vary] {key}: max {spec['max']!r} must be above min {spec['min']!r}")
    _check_kind(key, kind, base)
    return Interval(key, kind, float(lo), float(hi))


def _sample(t, needed):
    if not t and not needed:
        return None
    for k in t:
        if k not in ("n", "seed", "method"):
            raise SweepError(f"[sample] {k}: unknown key (n, seed)")
    if t.get("method", "latin_hypercube") != "latin_hypercube":
        raise SweepError(f"[sample] method: only \"latin_hypercube\" is supported, got {t['method']!r}")
    if not needed:
        raise SweepError("[sample]: no [vary] entry is a {min, max} interval to sample")
    n, seed = t.get("n"), t.get("seed")
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise SweepError(f"[sample] n: expected the number of Latin hypercube points (>= 1), got {n!r}")
    _check_count("[sample] n", n)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise SweepError(f"[sample] seed: expected a whole number >= 0 (the sample must be reproducible), got {seed!r}")
    return Sample(n, seed)


def _run(t) -> RunSettings:
    from ..design.reader import suggest

    for k in t:
        if k not in RUN_KEYS:
            raise SweepError(f"[run] {k}: unknown key{suggest(k, RUN_KEYS)}")
    dim = t.get("dim", 2)
    if dim not in (2, 3) or isinstance(dim, bool):
        raise SweepError(f"[run] dim: expected 2 or 3, got {dim!r}")
    from ..design.validate import MIN_FEATURE

    q = {}
    for key, kind in (("size", "length"), ("min_size", "length"), ("end", "time")):
        if key in t:
            q[key] = parse(t[key], kind, f"[run] {key}")
            if not q[key] > 0:
                raise SweepError(f"[run] {key}: must be positive, got {t[key]!r}")
            if kind == "length" and q[key] < MIN_FEATURE:   # as simulate's --size (a 1e-9 mm size hung the mesher)
                raise SweepError(f"[run] {key}: {t[key]!r} is below the smallest element size, 1 um")
    ints = {}
    for key, lo in (("frames", 1), ("workers", 0)):
        v = t.get(key)
        if v is not None and (isinstance(v, bool) or not isinstance(v, int) or v < lo):
            raise SweepError(f"[run] {key}: expected a whole number >= {lo}, got {v!r}")
        ints[key] = v
    return RunSettings(dim=dim, **q, **ints)


def _map(t, keys) -> MapSpec:
    for k in t:
        if k not in MAP_KEYS:
            raise SweepError(f"[map] {k}: unknown key (x, y, measure)")
    for k in ("x", "y"):
        if k in t and t[k] not in keys:
            raise SweepError(f"[map] {k}: {t[k]!r} is not a [vary] key ({', '.join(keys)})")
    measure = t.get("measure", "peak_curvature_per_mm")
    _check_measure(measure)
    return MapSpec(t.get("x"), t.get("y"), measure)


def _check_measure(measure) -> None:
    """[map] measure must name a column the table will have: a summary.json measure, the
    wall time, or a 3D shape measure (helix_*, cone_*)."""
    import difflib

    from .table import MEASURES

    known = (*MEASURES, "wall_time_s")
    if isinstance(measure, str) and (measure in known or measure.startswith(("helix_", "cone_"))):
        return
    close = difflib.get_close_matches(str(measure), known, n=2)
    raise SweepError(f"[map] measure: {measure!r} is not a column of the sweep table"
                     + (f" (did you mean {' or '.join(close)}?)" if close else
                        f" (one of {', '.join(known[:7])}, ..., or a helix_*/cone_* shape measure)"))


def _copy(data):
    import copy

    return copy.deepcopy(data)


def _unknown_keys(base: dict, base_dir, axes, intervals) -> list[str]:
    """The [vary] keys the design reader would reject in every case (misspelt), one problem
    each: listed with the file's other problems, not one at a time."""
    from ..design import from_dict
    from ..design.io import fmt
    from ..errors import DesignError

    problems = []
    for key, value in ([(a.key, a.values[0]) for a in axes]
                       + [(i.key, fmt(i.low, i.kind) if i.kind else i.low) for i in intervals]):
        if get_key(base, key) is not None:
            continue
        data = _copy(base)
        set_key(data, key, value)
        try:
            from_dict(data, base_dir)
        except DesignError as exc:
            unknown = [p for p in exc.problems if "unknown key" in p]
            if unknown:
                problems.append(f"[vary] {key}: not a key of the design ({unknown[0]})")
    return problems

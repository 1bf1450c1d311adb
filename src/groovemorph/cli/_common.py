"""Helpers shared by subcommands: quantities on the command line, JSON output."""
from __future__ import annotations

import json

from ..units import parse


def _argparse_type(read, name: str):
    """argparse type calling ``read(text)``: its GroovemorphError becomes an argument error;
    ``name`` is what argparse calls the type in its messages."""
    def convert(text):
        import argparse
        import re

        from ..errors import GroovemorphError

        try:
            return read(text)
        except GroovemorphError as exc:   # argparse names the option itself: "argument --end: ..."
            raise argparse.ArgumentTypeError(re.sub(r"^--[\w-]+: ", "", str(exc))) from None
    convert.__name__ = name
    return convert


def quantity(kind: str, flag: str, positive: bool = False):
    """argparse type: a quantity with a unit ("0.25mm"), returned in internal units;
    ``positive``: zero and negative values are an argument error too."""
    return _argparse_type(lambda text: parse_positive(text, kind, flag) if positive else parse(text, kind, flag), kind)


def parse_positive(text, kind: str, flag: str) -> float:
    """:func:`~groovemorph.units.parse`, and the value must be > 0 (GroovemorphError names ``flag``)."""
    from ..errors import GroovemorphError

    x = parse(text, kind, flag)
    if not x > 0:
        raise GroovemorphError(f"{flag}: {text!r} must be positive")
    return x


def mesh_length(text, flag: str):
    """A mesh-size option (--size, --min-size, --groove-size): a positive length, not below the
    1 um smallest feature that a design's [mesh] sizes obey too (design/validate.py), or None
    when it was not given."""
    from ..design.validate import MIN_FEATURE
    from ..errors import GroovemorphError

    x = optional_length(text, flag)
    if x is not None and x < MIN_FEATURE:
        raise GroovemorphError(f"{flag}: {text!r} is below the smallest feature size {MIN_FEATURE:g} mm (1 um) "
                               "that the geometry kernel builds reliably")
    return x


def mesh_quantity(flag: str):
    """argparse type of a mesh-size option (:func:`mesh_length`)."""
    return _argparse_type(lambda text: mesh_length(text, flag), "length")


def optional_length(text, flag: str):
    """A positive length option (:func:`parse_positive`), or None when it was not given."""
    return None if text is None else parse_positive(text, "length", flag)


def nonnegative_length(text, flag: str, zero: str = ""):
    """A length option that may be 0 (``zero`` says what 0 means, in the message), or None when
    it was not given."""
    from ..errors import GroovemorphError

    if text is None:
        return None
    x = parse(text, "length", flag)
    if x < 0:
        raise GroovemorphError(f"{flag}: {text!r} must not be negative" + (f" ({zero})" if zero else ""))
    return x


def load_design(name):
    """Load the design a command was given: a file or a built-in example's bare name."""
    from ..design.io import load_design as load

    return load(name)


#: help text of every DESIGN argument (see :func:`load_design`)
DESIGN_HELP = "design TOML file, or the bare name of a built-in example (e.g. pasta_strip)"


def threads_arg(text):
    """argparse type: a thread count >= 1."""
    import argparse

    try:
        n = int(text)
    except ValueError:
        n = 0
    if n < 1:
        raise argparse.ArgumentTypeError(f"--threads must be a whole number >= 1, got {text!r}")
    cores = available_cores()
    if n > cores:   # more threads than cores only slow the run (8 on 2 cores: 2.5x; 1000 did not finish)
        raise argparse.ArgumentTypeError(f"--threads {n}: this process may use {cores} core(s); give at most {cores}")
    return n


def available_cores() -> int:
    """Cores this process may run on (its CPU affinity where the system has one)."""
    import os

    try:
        return len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        return os.cpu_count() or 1


def free_cores(cap: int = 4) -> int:
    """Cores this process may use, at most ``cap`` (assembly of 2D sections gains little beyond)."""
    return max(1, min(cap, available_cores()))


def add_threads_option(p, default: int | None = 1, scope: str = "a single run may use every free core") -> None:
    """--threads: NGSolve task-manager threads (results agree to round-off); ``default`` None:
    the free cores, at most 4 (:func:`free_cores`; the help says the rule, not this machine's count)."""
    said = "the free cores, at most 4" if default is None else default
    p.add_argument("--threads", type=threads_arg, default=free_cores() if default is None else default,
                   help=f"threads of NGSolve's task manager: its assembly (--assembly ngsolve) and the "
                        f"factorizations (default {said}; {scope}; at most the cores available)")


def add_run_options(p, default_threads: int | None = 1) -> None:
    """--threads and --linear-solver of the commands that run one simulation (``default_threads``
    as :func:`add_threads_option`'s)."""
    add_threads_option(p, default_threads)
    p.add_argument("--linear-solver", choices=("auto", "umfpack", "pardiso"), default="auto",
                   help="sparse direct solver (default auto: MKL Pardiso when installed, else UMFPACK)")
    p.add_argument("--reuse-factorization", choices=("auto", "on", "off"), default="auto",
                   help="keep factorized Jacobians as GMRES preconditioners across iterations and steps "
                        "(default auto: on for 3D meshes, where it pays; 2D from 150,000 dofs)")
    p.add_argument("--precision", choices=("auto", "single", "double"), default="auto",
                   help="precision of the factorizations: single (MKL Pardiso; preconditions GMRES on the "
                        "double-precision Jacobian: about half the time and memory), double, or auto (default: "
                        "single in 3D, where factorizations are reused, when MKL is installed; docs/model.md)")
    p.add_argument("--assembly", choices=("auto", "numba", "ngsolve"), default="auto",
                   help="who assembles residuals and Jacobians: the compiled element loops (numba; default auto: "
                        "where they apply, plane strain and 3D) or NGSolve's forms; equal to round-off")


def run_options(args) -> dict:
    """The Discretization fields that add_run_options' arguments set (threads, linear_solver,
    reuse_factorization: --reuse-factorization on/off/auto -> True/False/"auto", precision, assembly)."""
    return {"threads": args.threads, "linear_solver": args.linear_solver, "precision": args.precision,
            "assembly": args.assembly,
            "reuse_factorization": {"on": True, "off": False}.get(args.reuse_factorization, args.reuse_factorization)}


def add_kinds(parser, dest: str, kinds: dict, extra=None) -> None:
    """Sub-subcommands ("fit compression", "design helix"): ``kinds`` maps a name to
    (help, add_args(p), run(args)); ``extra(p, kind)`` adds options shared by the kinds."""
    sub = parser.add_subparsers(dest=dest, metavar="KIND", required=True)
    for kind, (help_text, add, _run) in kinds.items():
        p = sub.add_parser(kind, help=help_text, description=help_text)
        add(p)
        if extra is not None:
            extra(p, kind)


def run_kind(args, dest: str, kinds: dict) -> int:
    """Run the sub-subcommand chosen on the command line (see :func:`add_kinds`)."""
    return kinds[getattr(args, dest)][2](args)


def print_json(obj) -> None:
    print(json.dumps(obj, indent=2, default=str))


def design_dim(design, dim=None) -> int:
    """``--dim`` as given, else what `mesh` and `simulate` take: 2 where the design has a 2D
    section (a rectangle with grooves across it), else 3."""
    from ..mesh import has_section

    return dim or (2 if has_section(design) else 3)


#: `mesh` and `simulate` refuse --groove-size in 2D with this
GROOVE_SIZE_2D = "--groove-size is for --dim 3 (in 2D, --min-size grades toward every exposed face)"


def warn_coarse_layers(size=None, min_size=None, option: str = "--min-size") -> None:
    """On stderr, :func:`groovemorph.mesh.mesh2d.coarse_layers_warning` if it has one (2D)."""
    import sys

    from ..mesh.mesh2d import coarse_layers_warning

    warning = coarse_layers_warning(size, min_size, option)
    if warning:
        print(warning, file=sys.stderr)


def warn_coarse_grooves(design, groove_size=None, size=None) -> None:
    """On stderr, :func:`groovemorph.mesh.mesh3d.coarse_grooves_warning` if it has one (3D)."""
    import sys

    from ..mesh.mesh3d import coarse_grooves_warning

    warning = coarse_grooves_warning(design, groove_size, size)
    if warning:
        print(warning, file=sys.stderr)

"""Command line: ``groovemorph SUBCOMMAND ...``.

Each subcommand is a module in this package that defines ``NAME``, ``HELP``,
``add_args(parser)`` and ``run(args) -> int``; modules are discovered, so adding a
subcommand touches no other file. ``main(argv)`` never lets a user-facing error escape
as a traceback: :class:`~groovemorph.errors.GroovemorphError` prints one line and returns 2.
"""
from __future__ import annotations

import argparse
import importlib
import os
import pkgutil
import sys

# One thread per process: on 2 cores one thread beat two (measured), and threaded BLAS inside
# the sparse direct solver oversubscribes. Set before NGSolve/numpy load; the user may override.
os.environ.setdefault("OMP_NUM_THREADS", "1")
# compiled coefficient functions find their compiler wrapper next to the interpreter
os.environ["PATH"] = os.path.dirname(sys.executable) + os.pathsep + os.environ.get("PATH", "")

from .. import __version__
from ..errors import GroovemorphError


def _subcommands():
    mods = []
    for info in pkgutil.iter_modules(__path__):
        if info.name.startswith("_"):
            continue
        mod = importlib.import_module(f"{__name__}.{info.name}")
        if hasattr(mod, "NAME") and hasattr(mod, "run"):
            mods.append(mod)
    return sorted(mods, key=lambda m: m.NAME)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="groovemorph",
                                     description="Groove-driven morphing of swelling sheets: design, simulate, analyse, design back.")
    parser.add_argument("--version", action="version", version=f"groovemorph {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for mod in _subcommands():
        p = sub.add_parser(mod.NAME, help=mod.HELP, description=getattr(mod, "DESCRIPTION", mod.HELP))
        mod.add_args(p)
        p.set_defaults(_run=mod.run)
    return parser


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "_run", None):
        parser.print_help()
        return 0
    try:
        return int(args._run(args) or 0)
    except GroovemorphError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # output piped into e.g. `head`
        sys.stderr.close()
        return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())

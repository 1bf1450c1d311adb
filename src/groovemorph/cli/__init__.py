"""Command line: ``groovemorph SUBCOMMAND ...``.

Each subcommand is a module in this package that defines ``NAME``, ``HELP``,
``add_args(parser)`` and ``run(args) -> int``; modules are discovered, so adding a
subcommand touches no other file. ``main(argv)`` never lets a user-facing error escape
as a traceback: :class:`~groovemorph.errors.GroovemorphError`, and a file that cannot be read
or written or parsed (OSError, a non-text, non-TOML or non-JSON file, an unreadable VTU),
print one line and return 2.
"""
from __future__ import annotations

import argparse
import importlib
import os
import pkgutil
import signal
import sys
import threading
import warnings

# One thread per process: on 2 cores one thread beat two (measured), and threaded BLAS inside
# the sparse direct solver oversubscribes. Set before NGSolve/numpy load; the user may override.
os.environ.setdefault("OMP_NUM_THREADS", "1")
# compiled coefficient functions find their compiler wrapper next to the interpreter
os.environ["PATH"] = os.path.dirname(sys.executable) + os.pathsep + os.environ.get("PATH", "")

from .. import __version__
from ..errors import GroovemorphError, MeshWarning


def _subcommands():
    mods = []
    for info in pkgutil.iter_modules(__path__):
        if info.name.startswith("_"):
            continue
        mod = importlib.import_module(f"{__name__}.{info.name}")
        if hasattr(mod, "NAME") and hasattr(mod, "run"):
            mods.append(mod)
    return sorted(mods, key=lambda m: m.NAME)


class _Parser(argparse.ArgumentParser):
    """argparse reads an argument starting with "-" as an option unless it is a plain number:
    ``--target -0.05/mm`` or ``--time -3min`` failed with "expected one argument" and the whole
    usage. Here anything that starts like a negative number ("-0.05/mm", "-3 min", "-.5mm") is
    a value (no option of ours starts with a digit); subparsers are made of this class too.
    Options are never abbreviated: argparse took ``model cone --angle 20deg`` for
    ``--angle-period`` (a groove period where a cone angle was meant: a silent wrong answer)."""

    def __init__(self, *args, **kwargs):
        import re

        kwargs.setdefault("allow_abbrev", False)
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = re.compile(r"^-(?:\.?\d|inf|nan)", re.I)

    def error(self, message):
        """A value an option refused ("argument --end: '60' has no unit ...") in one line, as
        our own checks report; argparse's usage stays for what is about the command line itself
        (a missing or unknown argument, an invalid choice)."""
        if message.startswith("argument ") and "invalid choice" not in message:
            self.exit(2, f"{self.prog}: error: {message} (every option: {self.prog} --help)\n")
        super().error(message)


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="groovemorph",
                                     description="Groove-driven morphing of swelling sheets: design, simulate, analyse, design back.")
    parser.add_argument("--version", action="version", version=f"groovemorph {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for mod in _subcommands():
        p = sub.add_parser(mod.NAME, help=mod.HELP, description=getattr(mod, "DESCRIPTION", mod.HELP),
                           aliases=getattr(mod, "ALIASES", ()))   # British/American spellings
        mod.add_args(p)
        p.set_defaults(_run=mod.run)
    return parser


def _io_message(exc) -> str | None:
    """One line for a file the user named that cannot be read or written (a missing or
    unreadable file, a folder where a file is wanted or the reverse, a file that is not text,
    TOML or JSON), or None for an exception that is not about files (a bug: it propagates)."""
    import json
    import tomllib

    if isinstance(exc, OSError):
        what = f"{exc.filename}: " if exc.filename else ""
        hint = {FileExistsError: " (a file where a folder is wanted?)",
                NotADirectoryError: " (a file where a folder is wanted?)",
                IsADirectoryError: " (a folder where a file is wanted?)"}.get(type(exc), "")
        return f"{what}{exc.strerror or exc}{hint}"
    if isinstance(exc, UnicodeDecodeError):
        return f"a file is not UTF-8 text ({exc.reason} at byte {exc.start})"
    if isinstance(exc, (tomllib.TOMLDecodeError, json.JSONDecodeError)):
        return f"a file is not valid {'TOML' if isinstance(exc, tomllib.TOMLDecodeError) else 'JSON'} ({exc})"
    if isinstance(exc, RecursionError):   # tomllib and json recurse per nesting level
        return "a file nests its tables or lists too deeply to be read"
    if type(exc).__name__ == "ReadError" and type(exc).__module__.startswith("meshio"):
        return f"cannot read a mesh/frame file ({exc})"
    return None


def _one_line_warnings(others):
    """A warnings.showwarning that prints our warnings (a too-coarse mesh) as the CLI's other
    warnings, one line on stderr, and hands the rest to ``others``."""
    def show(message, category, filename, lineno, file=None, line=None):
        if issubclass(category, MeshWarning):
            print(f"warning: {message}", file=sys.stderr)
        else:
            others(message, category, filename, lineno, file, line)

    return show


_TERMINATED = []   # SIGTERM seen (exit 143 instead of Ctrl-C's 130)


def _raise_interrupt(signum, frame):
    _TERMINATED.append(signum)
    raise KeyboardInterrupt


def _sigterm_as_interrupt():
    """SIGTERM (a batch system's or `timeout`'s stop) raised as KeyboardInterrupt, so a
    simulation writes what it computed before it stops; returns [the previous handler] to
    restore ([] off the main thread, where signals cannot be set; a handler installed from C
    comes back as None, which signal.signal cannot restore: SIG_DFL then)."""
    if threading.current_thread() is not threading.main_thread():
        return []
    return [signal.signal(signal.SIGTERM, _raise_interrupt)]


def main(argv=None) -> int:
    try:
        parser = build_parser()
        args = parser.parse_args(argv)
    except KeyboardInterrupt:   # Ctrl-C while the commands load (pint takes ~1 s): no traceback
        print("interrupted", file=sys.stderr)
        return 130
    if not getattr(args, "_run", None):
        parser.print_help()
        return 0
    previous = _sigterm_as_interrupt()
    _TERMINATED.clear()
    shown = warnings.showwarning
    warnings.showwarning = _one_line_warnings(shown)
    from ..provenance import command_line

    token = command_line.set(["groovemorph", *(sys.argv[1:] if argv is None else [str(a) for a in argv])])
    try:
        return int(args._run(args) or 0)
    except GroovemorphError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # output piped into e.g. `head`
        sys.stderr.close()
        return 0
    except Exception as exc:   # a file the user named: one line; anything else is a bug and propagates
        message = _io_message(exc)
        if message is None:
            raise
        print(f"error: {message}", file=sys.stderr)
        return 2
    except KeyboardInterrupt as exc:
        print(f"interrupted{': ' + str(exc) if str(exc) else ''}", file=sys.stderr)
        return 143 if _TERMINATED else 130
    finally:
        command_line.reset(token)
        warnings.showwarning = shown
        for handler in previous:
            signal.signal(signal.SIGTERM, signal.SIG_DFL if handler is None else handler)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())

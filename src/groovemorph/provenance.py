"""Who made a file: the package version, the checkout's revision, the numerical libraries,
the machine, and the command line when the CLI made it. Recorded in summary.json's
"provenance", mesh.json, analysis and verify reports, validation.json, fitted material files
and mould files, so a result can be traced to the code that made it."""
from __future__ import annotations

import contextvars
import os
import platform
from pathlib import Path

from . import __version__

#: the command line of the CLI invocation running (``groovemorph.cli.main`` sets it), else None
command_line: contextvars.ContextVar = contextvars.ContextVar("groovemorph_command_line", default=None)


def made_by() -> dict:
    """The short record: version, source revision, and the command line if the CLI runs."""
    return {"version": __version__, "source": source_revision(), **_command()}


def _command() -> dict:
    """{"command": [...]} while the CLI runs, else {} (a run of the Python API)."""
    return {} if command_line.get() is None else {"command": command_line.get()}


def provenance() -> dict:
    """The full record of summary.json: the libraries whose round-off a run carries, the
    thread setting, the machine, the source revision, and the command line if the CLI runs."""
    import ngsolve

    out = {"python": platform.python_version(), "ngsolve": ngsolve.__version__, **library_versions(),
           "omp_num_threads": os.environ.get("OMP_NUM_THREADS"), "machine": platform.machine(),
           "node": platform.node(), "source": source_revision(), **_command()}
    return out


def source_revision() -> str | None:
    """``git describe --always --dirty`` of the checkout the package runs from (a "-dirty" suffix:
    uncommitted changes, so the version alone does not name the code), or None when it is not a
    git checkout (an installed wheel) or git is missing."""
    import subprocess

    global _REVISION
    if _REVISION is False:
        _REVISION = None
        package = Path(__file__).resolve().parent
        try:
            def git(*args):
                done = subprocess.run(["git", "-C", str(package), *args], capture_output=True, text=True, timeout=10)
                return done.stdout.strip() if done.returncode == 0 else ""

            top = git("rev-parse", "--show-toplevel")
            # the checkout must be groovemorph's own (src layout), not a project the package sits in
            if top and (Path(top) / "src" / "groovemorph").resolve() == package:
                _REVISION = git("describe", "--always", "--dirty") or None
                if _REVISION and _REVISION.endswith("-dirty"):   # which uncommitted changes: a hash of the diff
                    import hashlib

                    diff = git("diff", "HEAD", "--no-ext-diff", "--", ":/src")   # (from the top: git -C is the package)
                    _REVISION += "+" + hashlib.sha256(diff.encode()).hexdigest()[:10]
        except (OSError, subprocess.SubprocessError):
            pass
    return _REVISION


_REVISION = False   # not looked up yet (once per process)


def library_versions() -> dict:
    """Versions of the numerical libraries whose round-off a run carries (None: not installed)."""
    from importlib.metadata import PackageNotFoundError, version

    out = {}
    for name in ("numpy", "scipy", "numba", "mkl"):
        try:
            out[name] = version(name)
        except PackageNotFoundError:
            out[name] = None
    return out

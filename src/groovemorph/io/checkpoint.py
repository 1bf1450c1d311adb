"""Checkpoints: the last three accepted states and the measure history, in one .npz file.

Written atomically (temporary file + rename), so a run killed at any moment leaves either
the previous or the new checkpoint, never a broken one.
"""
from __future__ import annotations

import dataclasses
import json
import os
from pathlib import Path

import numpy as np

from ..solve.stepping import State

FILE = "checkpoint.npz"


def _meta(state: State) -> dict:
    return {f.name: getattr(state, f.name) for f in dataclasses.fields(State) if f.name != "x"}


def save(out_dir, states: list, history: list, ndof: int, frames: list, identity: dict | None = None) -> None:
    """``states``: the last accepted states, newest first (None where there is none);
    ``identity``: what made the run (design, material, settings as JSON data), which a resume
    must match (:func:`mismatch`)."""
    out = Path(out_dir)
    states = [s for s in states if s is not None]
    arrays = {f"x{i}": s.x for i, s in enumerate(states)}
    arrays["meta"] = np.array(json.dumps({"states": [_meta(s) for s in states], "history": history,
                                          "ndof": ndof, "frames": frames, "identity": identity}, default=str))
    tmp = out / (FILE + ".tmp.npz")
    np.savez(tmp, **arrays)
    os.replace(tmp, out / FILE)


def load(out_dir):
    """(states newest first, history, ndof, frames, identity) or None if there is no
    checkpoint; identity is None in checkpoints written before groovemorph 0.6.3."""
    path = Path(out_dir) / FILE
    if not path.exists():
        return None
    try:
        with np.load(path) as data:
            meta = json.loads(str(data["meta"]))
            states = [State(x=data[f"x{i}"].copy(), **m) for i, m in enumerate(meta["states"])]
        return states, meta["history"], meta["ndof"], [tuple(f) for f in meta["frames"]], meta.get("identity")
    except Exception as exc:  # noqa: BLE001 -- truncated, empty or foreign: zipfile, EOF, key, value errors
        from ..errors import GroovemorphError

        raise GroovemorphError(f"{path}: not a readable checkpoint ({type(exc).__name__}: {exc}); remove it, or run "
                               "without --resume, to start the run afresh") from None


def differences(saved: dict | None, now: dict) -> list[tuple[str, object, object]]:
    """(dotted key, the checkpoint's value, the run's value) where a checkpoint's identity and
    the run's differ (leaves compared as JSON data); [] when they agree or the checkpoint has
    none (written before 0.6.3)."""
    if saved is None:
        return []
    now = json.loads(json.dumps(now, default=str))
    out = []

    def walk(a, b, path):
        if isinstance(a, dict) and isinstance(b, dict):
            for k in sorted(set(a) | set(b)):
                walk(a.get(k), b.get(k), f"{path}.{k}" if path else k)
        elif a != b:
            out.append((path, a, b))

    walk(saved, now, "")
    return out


def mismatch(saved: dict | None, now: dict) -> list[str]:
    """The dotted keys of :func:`differences`."""
    return [key for key, _, _ in differences(saved, now)]

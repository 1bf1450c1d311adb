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


def save(out_dir, states: list, history: list, ndof: int, frames: list) -> None:
    """``states``: the last accepted states, newest first (None where there is none)."""
    out = Path(out_dir)
    states = [s for s in states if s is not None]
    arrays = {f"x{i}": s.x for i, s in enumerate(states)}
    arrays["meta"] = np.array(json.dumps({"states": [_meta(s) for s in states], "history": history,
                                          "ndof": ndof, "frames": frames}))
    tmp = out / (FILE + ".tmp.npz")
    np.savez(tmp, **arrays)
    os.replace(tmp, out / FILE)


def load(out_dir):
    """(states newest first, history, ndof, frames) or None if there is no checkpoint."""
    path = Path(out_dir) / FILE
    if not path.exists():
        return None
    with np.load(path) as data:
        meta = json.loads(str(data["meta"]))
        states = [State(x=data[f"x{i}"].copy(), **m) for i, m in enumerate(meta["states"])]
    return states, meta["history"], meta["ndof"], [tuple(f) for f in meta["frames"]]

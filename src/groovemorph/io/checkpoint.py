"""Checkpoints: the last two accepted states and the measure history, in one .npz file.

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


def save(out_dir, state: State, previous: State | None, history: list, ndof: int, frames: list) -> None:
    out = Path(out_dir)
    arrays = {"x": state.x, "meta": np.array(json.dumps({
        "state": _meta(state), "previous": _meta(previous) if previous is not None else None,
        "history": history, "ndof": ndof, "frames": frames}))}
    if previous is not None:
        arrays["x_prev"] = previous.x
    tmp = out / (FILE + ".tmp.npz")
    np.savez(tmp, **arrays)
    os.replace(tmp, out / FILE)


def load(out_dir):
    """(state, previous, history, ndof, frames) or None if there is no checkpoint."""
    path = Path(out_dir) / FILE
    if not path.exists():
        return None
    with np.load(path) as data:
        meta = json.loads(str(data["meta"]))
        state = State(x=data["x"].copy(), **meta["state"])
        prev = State(x=data["x_prev"].copy(), **meta["previous"]) if meta["previous"] else None
    return state, prev, meta["history"], meta["ndof"], [tuple(f) for f in meta["frames"]]

"""The results folder: summary.json, design.toml, curvature.csv (+ frames and checkpoints
written by io.frames / io.checkpoint). Layout documented in docs/results.md."""
from __future__ import annotations

import csv
import json
import math
import os
from pathlib import Path

import numpy as np


class CurvatureLog:
    """Observer: curvature history (and solver counters) at every accepted step."""

    #: order: of the time scheme of the step (1 backward Euler, 2 BDF2; solve/stepping.py)
    columns = ("time_s", "curvature_per_mm", "curvature_fit_per_mm", "dt_s", "newton_iterations", "order")

    def __init__(self, rows=None):
        # rows of checkpoints written before the order column: backward Euler (order 1)
        self.rows = [list(r) + [1] * (len(self.columns) - len(r)) for r in (rows or [])]

    def append(self, t, k, kfit, state):
        self.rows.append([float(t), float(k), float(kfit), float(state.dt), int(state.newton_iterations),
                          int(state.order)])

    def arrays(self):
        a = np.array(self.rows, dtype=float).reshape(-1, len(self.columns))
        return a[:, 0], a[:, 1], a[:, 2]

    def orders(self) -> np.ndarray:
        """Order of the time scheme of each row's step (the first row, t = 0: 1)."""
        return np.array([int(r[5]) for r in self.rows], dtype=int)

    def measures(self) -> dict:
        t, k, kf = self.arrays()
        if len(t) == 0:
            return {"peak_curvature_per_mm": None, "time_of_peak_s": None, "final_curvature_per_mm": None,
                    "peak_curvature_fit_per_mm": None, "time_of_peak_fit_s": None,
                    "min_curvature_per_mm": None, "time_of_min_s": None}
        i, j, m = int(np.argmax(k)), int(np.argmax(kf)), int(np.argmin(k))
        return {"peak_curvature_per_mm": float(k[i]), "time_of_peak_s": float(t[i]),
                "final_curvature_per_mm": float(k[-1]),
                "peak_curvature_fit_per_mm": float(kf[j]), "time_of_peak_fit_s": float(t[j]),
                "min_curvature_per_mm": float(k[m]), "time_of_min_s": float(t[m])}

    def write(self, out):
        path = Path(out) / "curvature.csv"
        with open(path, "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(self.columns)
            for r in self.rows:
                w.writerow([f"{r[0]:.9g}", f"{r[1]:.9g}", f"{r[2]:.9g}", f"{r[3]:.6g}", r[4], r[5]])


def _clean(obj):
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    if isinstance(obj, dict):
        return {k: _clean(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_clean(v) for v in obj]
    if isinstance(obj, np.generic):
        return obj.item()
    return obj


def write_summary(out, summary: dict) -> None:
    tmp = Path(out) / "summary.json.tmp"
    tmp.write_text(json.dumps(_clean(summary), indent=2) + "\n")
    os.replace(tmp, Path(out) / "summary.json")


def summary_if_readable(out) -> dict | None:
    """``out``/summary.json as a dict, or None when it is missing, unreadable or not a JSON
    object (a run that never finished, or was killed while writing it)."""
    try:
        s = json.loads((Path(out) / "summary.json").read_text())
    except (OSError, ValueError):
        return None
    return s if isinstance(s, dict) else None


def write_design(out, design) -> None:
    from ..design.io import dumps

    (Path(out) / "design.toml").write_text(dumps(design))


def read_curvature(out):
    """(time_s, curvature_per_mm, curvature_fit_per_mm) arrays from curvature.csv."""
    data = np.genfromtxt(Path(out) / "curvature.csv", delimiter=",", names=True)
    return data["time_s"], data["curvature_per_mm"], data["curvature_fit_per_mm"]

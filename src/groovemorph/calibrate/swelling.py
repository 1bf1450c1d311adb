"""Fit D (and optionally t_d) to a measured disk swelling curve R/R0(t) (Fig. 2A, Eq. 7).

Each evaluation of the misfit runs the axisymmetric disk simulation (solve.disk); the fit is a
least-squares problem in log D (and log t_d), so the parameters stay positive.
"""
from __future__ import annotations

import csv
from dataclasses import dataclass

import numpy as np

from ..errors import GroovemorphError
from ..materials import Material
from ..solve.disk import disk_swelling


@dataclass(frozen=True)
class SwellingFit:
    material: Material        #: the material with the fitted parameters
    diffusivity: float        #: D [mm^2/s]
    t_d: float                #: [s]
    rms: float                #: root-mean-square misfit of R/R0
    evaluations: int


def read_swelling_csv(path):
    """(time_s, ratio) arrays from a CSV with columns time_s (or time_min) and radius_ratio."""
    try:
        with open(path, newline="", encoding="utf-8") as fh:
            rows = list(csv.DictReader(fh))
    except FileNotFoundError:
        raise GroovemorphError(f"{path}: not found") from None
    except (OSError, UnicodeDecodeError, csv.Error) as exc:
        raise GroovemorphError(f"{path}: not a readable CSV text file ({exc})") from None
    if not rows:
        raise GroovemorphError(f"{path}: no data rows")
    keys = rows[0].keys()
    tkey = "time_s" if "time_s" in keys else "time_min" if "time_min" in keys else None
    if tkey is None or "radius_ratio" not in keys:
        raise GroovemorphError(f"{path}: needs columns time_s (or time_min) and radius_ratio, found {', '.join(keys)}")
    for i, r in enumerate(rows, start=2):
        if r.get(tkey) in (None, "") or r.get("radius_ratio") in (None, ""):
            raise GroovemorphError(f"{path}: line {i} has no {tkey if r.get(tkey) in (None, '') else 'radius_ratio'} value")
    try:
        t = np.array([float(r[tkey]) for r in rows]) * (60.0 if tkey == "time_min" else 1.0)
        ratio = np.array([float(r["radius_ratio"]) for r in rows])
    except ValueError as exc:
        raise GroovemorphError(f"{path}: {exc}") from None
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(ratio))):
        raise GroovemorphError(f"{path}: NaN or infinite values")
    if np.any(ratio <= 0):
        raise GroovemorphError(f"{path}: radius_ratio R/R0 must be positive (found {ratio.min():g})")
    return t, ratio


def check_swelling_data(times, fit_t_d: bool = False) -> None:
    """Refuse data that cannot determine the fitted parameters: R/R0 = 1 at t = 0 whatever D
    is, so it takes one measurement at a distinct time t > 0 per parameter (D, and t_d)."""
    times = np.asarray(times, float)
    if np.any(times < 0):
        raise GroovemorphError(f"swelling fit: negative times ({times.min():g} s)")
    n_params = 2 if fit_t_d else 1
    n = len(np.unique(times[times > 0]))
    if n < n_params:
        what = "D and t_d" if fit_t_d else "D"
        raise GroovemorphError(f"swelling fit: {n} measurement(s) at t > 0; fitting {what} needs at least "
                               f"{n_params} (R/R0 at t = 0 is 1 whatever D is)")


def fit_swelling(times, ratio, material: Material, thickness: float, radius: float, fit_t_d: bool = False,
                 size=None, edge_size=None, progress=None) -> SwellingFit:
    """Least-squares fit of D (and t_d) so that the simulated R/R0 matches ``ratio`` at ``times``.
    Every evaluation runs one disk simulation to the last time; ``progress(k, D, t_d, rms, seconds)``,
    if given, is called after evaluation k (1, 2, ...)."""
    import time

    from scipy.optimize import least_squares

    from ..units import is_finite_real

    if isinstance(material, str):   # a preset's name, as free_swelling takes it
        from ..materials import preset

        material = preset(material)
    for key, value in (("thickness", thickness), ("radius", radius)):
        if not (is_finite_real(value) and value > 0):
            raise GroovemorphError(f"fit_swelling: {key} = {value!r}: a positive length in mm (the Python API "
                                   "takes numbers in mm)")
    times, ratio = np.asarray(times, float), np.asarray(ratio, float)
    check_swelling_data(times, fit_t_d)
    end = float(times.max())
    calls = [0]
    best = []   # (rms, D, t_d) of the best evaluation so far, for an interruption's message

    def simulate(theta):
        calls[0] += 1
        t0 = time.perf_counter()
        D = float(np.exp(theta[0]))
        td = float(np.exp(theta[1])) if fit_t_d else material.t_d
        try:
            r = disk_swelling(material.replace(diffusivity=D, t_d=td), radius, thickness, end, size=size,
                              edge_size=edge_size)
        except GroovemorphError as exc:   # say which evaluation, at which parameters
            raise GroovemorphError(f"swelling fit, evaluation {calls[0]} (D = {D * 1e-6:.4g} m^2/s"
                                   + (f", t_d = {td:.4g} s" if fit_t_d else "") + f"): {exc}") from None
        res = np.interp(times, r.times, r.radius_ratio) - ratio
        rms = float(np.sqrt(np.mean(res ** 2)))
        if not best or rms < best[0][0]:
            best[:] = [(rms, D, td)]
        if progress is not None:
            progress(calls[0], D, td, rms, time.perf_counter() - t0)
        return res

    x0 = [np.log(material.diffusivity)] + ([np.log(material.t_d)] if fit_t_d else [])
    try:
        sol = least_squares(simulate, x0, diff_step=1e-3, xtol=1e-4, ftol=1e-8)
    except KeyboardInterrupt:
        if not best:
            raise
        rms, D, td = best[0]
        raise KeyboardInterrupt(f"after {calls[0]} evaluations; the best so far: D = {D * 1e-6:.4g} m^2/s"
                                + (f", t_d = {td:.4g} s" if fit_t_d else "") + f" (rms misfit {rms:.3g})") from None
    D = float(np.exp(sol.x[0]))
    td = float(np.exp(sol.x[1])) if fit_t_d else material.t_d
    fitted = material.replace(name=f"{material.name}-fit", diffusivity=D, t_d=td)
    return SwellingFit(fitted, D, td, float(np.sqrt(np.mean(sol.fun ** 2))), calls[0])

"""A 2 x 2 secant model for the helix design loop: two knobs, two measures, fitted over all
verification runs so far.

Knobs z = (ln kappa_law, ln gamma_bar): the strip law's curvature the grooves were solved
for (the gap, through Eq. 2) and the ideal helix angle gamma_bar = 90 deg - beta of Eq. 1.
Measures y = (ln n, ln gamma): the loops and the helix angle of the verified helix. The pitch
target enters through the swollen frame: n p = lambda L sin(gamma) asks for gamma_t =
asin(n p / lambda L), lambda L the developed length of the last run (.loop.helix_correction).
Eq. 1 with proportional biases is y = const + z (J = identity: loops proportional to the
law curvature, gamma proportional to gamma_bar); around the last run (z_b, y_b) the model is
linear, y = y_b + J (z - z_b), and J is fitted to every other run i by weighted least squares
with a ridge towards the identity,

    min_J  sum_i w_i |y_i - y_b - J (z_i - z_b)|^2  +  RIDGE sum_c s_c^2 |(J - I) e_c|^2,

w_i = 1 / (1 + |(z_i - z_b)/s|^2 / RADIUS^2) (far runs count less). With one other run this
is close to Broyden's update of the identity, i.e. the power-law secants of
.verify.correction_scale, with several the cross terms are fitted too. Why: on the 60 mm
PDMS strip the loops depend on beta as strongly as on the gap (docs/inverse.md, session 7:
loops = 5.10 - 0.136 g/mm - 0.052 beta/deg), which two one-knob secants cannot follow.

The next design solves J dz = y* - y_b inside a trust region |dz_c| <= T s_c, T halved after
a run that did worse than the one before and doubled back (up to TRUST) after one that did
better.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

#: knob scales: 10 % of the law curvature, 10 % of the ideal helix angle
SCALES = np.array([0.1, 0.1])
#: runs further than this many scales from the last one count half
RADIUS = 3.0
#: weight of the Eq. 1 Jacobian (one pseudo-run per knob, relative to a run at the base)
RIDGE = 0.1
#: largest trust region, in knob scales (a factor e^0.5 = 1.65 on either knob)
TRUST = 5.0
#: beta stays inside this range [deg]
BETA_RANGE = (1.0, 89.5)


@dataclass(frozen=True)
class HelixRun:
    """One verification run: knobs (law curvature [1/mm], beta [deg]) and measures (loops,
    pitch [mm], helix angle [deg], developed length lambda L [mm])."""

    kappa_law: float
    beta_deg: float
    loops: float
    pitch: float
    gamma_deg: float
    developed: float

    @property
    def z(self) -> np.ndarray:
        return np.array([math.log(self.kappa_law), math.log(90.0 - self.beta_deg)])

    @property
    def y(self) -> np.ndarray:
        return np.array([math.log(self.loops), math.log(self.gamma_deg)])


def error(run: HelixRun, loops: float, pitch: float) -> float:
    """The loop's verdict measure: the larger relative error of loops and pitch."""
    return max(abs(run.loops / loops - 1.0), abs(run.pitch / pitch - 1.0))


def fit_jacobian(runs: list[HelixRun], base: int) -> np.ndarray:
    """J around ``runs[base]`` (module docstring)."""
    b = runs[base]
    jm = np.eye(2)
    prior = RIDGE * np.diag(SCALES ** 2)
    A = prior.copy()
    rhs = prior @ jm.T                  # columns: one per measure
    for i, r in enumerate(runs):
        if i == base:
            continue
        dz, dy = r.z - b.z, r.y - b.y
        w = 1.0 / (1.0 + float(np.sum((dz / SCALES) ** 2)) / RADIUS ** 2)
        A += w * np.outer(dz, dz)
        rhs += w * np.outer(dz, dy)
    return np.linalg.solve(A, rhs).T


def trust_radius(runs: list[HelixRun], loops: float, pitch: float) -> float:
    """TRUST, halved after every run that did worse than the one before and doubled (up to
    TRUST) after every run that did better."""
    radius = TRUST
    for before, after in zip(runs, runs[1:]):
        worse = error(after, loops, pitch) > error(before, loops, pitch)
        radius = radius / 2.0 if worse else min(TRUST, 2.0 * radius)
    return radius


def next_knobs(runs: list[HelixRun], loops: float, pitch: float) -> tuple[float, float, dict]:
    """(kappa_law [1/mm], beta [deg], info) for the next design towards ``loops`` and
    ``pitch`` [mm]. Raises ValueError when the fitted J is singular or the pitch is out of
    reach of the last run's developed length."""
    k = len(runs) - 1
    b = runs[k]
    sin_t = loops * pitch / b.developed
    if not 0.0 < sin_t < 1.0:
        raise ValueError(f"pitch out of reach: n p = {loops * pitch:.4g} mm, developed length {b.developed:.4g} mm")
    gamma_t = math.degrees(math.asin(sin_t))
    J = fit_jacobian(runs, k)
    if abs(np.linalg.det(J)) < 1e-3:
        raise ValueError(f"the fitted secant model is singular: J = {np.round(J, 4).tolist()}")
    goal = np.array([math.log(loops), math.log(gamma_t)])
    dz = np.linalg.solve(J, goal - b.y)
    radius = trust_radius(runs, loops, pitch)
    excess = float(np.max(np.abs(dz) / SCALES)) / radius
    if excess > 1.0:
        dz = dz / excess
    z = b.z + dz
    beta = float(np.clip(90.0 - math.exp(z[1]), *BETA_RANGE))
    info = {"base_run": k, "jacobian": J.tolist(), "trust_radius": radius, "step_limited": excess > 1.0,
            "target_helix_angle_deg": gamma_t, "predicted_loops": math.exp(b.y[0] + J[0] @ dz),
            "predicted_helix_angle_deg": math.exp(b.y[1] + J[1] @ dz)}
    return math.exp(z[0]), beta, info

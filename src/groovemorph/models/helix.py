"""Helix model of a strip with parallel inclined grooves (Results Eq. 1, Fig. 3).

Derivation (the "consistent geometry" behind Eq. 1)
---------------------------------------------------
A strip of length L has grooves along lines at angle beta to its long axis (Fig. 3A).
Assume, as the paper's geometry model does, that all bending happens about the groove
lines: moving a distance ds along the strip's centre line, the strip's cross-section
turns by kappa_b ds about an axis lying in the sheet along the groove direction, with
kappa_b the bending curvature of the same grooves on a beta = 90 deg strip (Fig. 3B).
The rotation rate (Darboux) vector of the centre-line frame is then constant in that
frame, of length |omega| = kappa_b, making the angle beta with the tangent t. Split it
along t and across t:

    torsion    tau   = kappa_b cos(beta)   (twist about the tangent)
    curvature  kappa = kappa_b sin(beta)   (bending about the in-plane normal)

A space curve with constant curvature and torsion is a circular helix whose axis is
along omega. Its geometry, with gamma = the angle between the tangent and the plane
normal to the axis (the helix angle of Fig. 3C, so the tangent makes pi/2 - gamma with
omega), follows from the standard helix relations kappa = r / (r^2 + c^2),
tau = c / (r^2 + c^2) with c = p / (2 pi):

    ideal helix angle   gamma_bar = pi/2 - beta                (Eq. 1)
    arc length per turn ell = 2 pi / |omega| = 2 pi / kappa_b
    loops               n = L / ell = L kappa_b / (2 pi)       (Eq. 1)
    pitch               p = ell sin(gamma) = (2 pi / kappa_b) sin(gamma)   (Eq. 1)
    radius              r = ell cos(gamma) / (2 pi) = cos(gamma) / kappa_b
    axial length        H = n p = L sin(gamma)

The simulated helix angle gamma differs from gamma_bar (Fig. 3C; the paper calls a law for
it future work); Eq. 1 then keeps |omega| = kappa_b and uses the simulated gamma in p,
and so do we: pass ``helix_angle`` and r, p, H follow from it while n does not change.

Reading of kappa_b: Eq. 1 equates the rotation per unit *strip length* with the curvature
of the beta = 90 deg strip. If instead each groove is a hinge with the spacing (g + w)
measured perpendicular to the lines, the rotation per unit strip length is
kappa_b sin(beta) and the strip wraps a cylinder of radius 1/kappa_b; pass
``kappa_b * sin(beta)`` to get that variant.

Sign: gamma (and with it the pitch and axial length) is signed; beta > 90 deg gives the
mirror-image helix. A negative kappa_b (the strip bends the other way, e.g. on deswelling)
reverses omega: the helix of |kappa_b| mirrored, same loops, pitch, radius and axial length,
opposite torsion (``bending_sign`` = -1). Which one is right-handed also depends on which face the grooves are
on and on swelling vs deswelling, so no handedness is claimed here.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from ..errors import GroovemorphError


@dataclass(frozen=True)
class HelixPrediction:
    """Helix of Eq. 1. Lengths in mm, angles in rad, curvatures in 1/mm."""

    length: float              #: strip length L [mm]
    groove_angle: float        #: beta, groove lines vs the strip axis [rad]
    kappa_b: float             #: |bending curvature| of the beta = 90 deg strip [1/mm]
    ideal_helix_angle: float   #: gamma_bar = pi/2 - beta [rad]
    helix_angle: float         #: gamma used for r, p (the simulated one if given) [rad]
    loops: float               #: n = L kappa_b / (2 pi) [-]
    pitch: float               #: p = (2 pi / kappa_b) sin(gamma) [mm]
    radius: float              #: r = cos(gamma) / kappa_b [mm]
    axial_length: float        #: H = n p = L sin(gamma) [mm]
    curvature: float           #: centre-line curvature kappa_b cos(gamma) [1/mm]
    torsion: float             #: centre-line torsion bending_sign kappa_b sin(gamma) [1/mm]
    bending_sign: int = 1      #: -1: kappa_b was negative, the mirror-image helix (winds the other way)

    def to_dict(self) -> dict:
        """Plain numbers with their units in the keys (as the CLI prints them)."""
        return {
            "length_mm": self.length,
            "groove_angle_deg": math.degrees(self.groove_angle),
            "kappa_b_per_mm": self.kappa_b,
            "ideal_helix_angle_deg": math.degrees(self.ideal_helix_angle),
            "helix_angle_deg": math.degrees(self.helix_angle),
            "loops": self.loops,
            "pitch_mm": self.pitch,
            "radius_mm": self.radius,
            "axial_length_mm": self.axial_length,
            "curvature_per_mm": self.curvature,
            "torsion_per_mm": self.torsion,
            "bending_sign": self.bending_sign,
        }


def ideal_helix_angle(groove_angle: float) -> float:
    """gamma_bar = pi/2 - beta (Eq. 1) [rad] for grooves at ``groove_angle`` beta [rad]."""
    return 0.5 * math.pi - groove_angle


def predict_helix(length: float, groove_angle: float, kappa_b: float,
                  helix_angle: float | None = None) -> HelixPrediction:
    """Eq. 1: the helix formed by a strip of ``length`` [mm] with grooves at ``groove_angle``
    beta [rad] to its axis that bend with curvature ``kappa_b`` [1/mm] (that of the same
    grooves at beta = 90 deg; negative: bent the other way, the mirror-image helix).
    ``helix_angle`` [rad]: the simulated gamma, else gamma_bar."""
    problems = []
    if not (math.isfinite(length) and length > 0):
        problems.append(f"length = {length!r} mm must be positive")
    if not (math.isfinite(groove_angle) and 0.0 <= groove_angle <= math.pi):
        problems.append(f"groove angle beta = {math.degrees(groove_angle):.6g} deg must lie in [0, 180] deg")
    elif abs(math.sin(groove_angle)) < 1e-9:
        problems.append(f"groove angle beta = {math.degrees(groove_angle):.6g} deg: grooves along the strip "
                        "make no helix (it twists about its own axis, radius 0); use 0 < beta < 180 deg")
    if not math.isfinite(kappa_b):
        problems.append(f"curvature kappa_b = {kappa_b!r} 1/mm is not a finite number")
    elif kappa_b == 0:
        problems.append(f"curvature kappa_b = {kappa_b!r} 1/mm must not be zero (a flat strip makes no helix)")
    elif not math.isfinite(2.0 * math.pi / abs(kappa_b)):
        problems.append(f"curvature kappa_b = {kappa_b!r} 1/mm is too small: the helix's radius and pitch "
                        "are beyond floating point (the strip stays straight)")
    if helix_angle is not None:
        if not (math.isfinite(helix_angle) and abs(helix_angle) <= 0.5 * math.pi):
            problems.append(f"helix angle gamma = {math.degrees(helix_angle):.6g} deg must lie in [-90, 90] deg")
        elif abs(math.cos(helix_angle)) < 1e-9:
            problems.append(f"helix angle gamma = {math.degrees(helix_angle):.6g} deg makes no helix "
                            "(radius 0: a straight twisted strip); use -90 < gamma < 90 deg")
    if problems:
        raise GroovemorphError("helix model: " + "; ".join(problems))
    sign = 1 if kappa_b > 0 else -1
    kappa_b = abs(kappa_b)  # the numbers of |kappa_b|; the sign mirrors the helix
    gamma_bar = ideal_helix_angle(groove_angle)
    gamma = gamma_bar if helix_angle is None else helix_angle
    turn_length = 2.0 * math.pi / kappa_b
    return HelixPrediction(
        length=length, groove_angle=groove_angle, kappa_b=kappa_b,
        ideal_helix_angle=gamma_bar, helix_angle=gamma,
        loops=length / turn_length,
        pitch=turn_length * math.sin(gamma),
        radius=math.cos(gamma) / kappa_b,
        axial_length=length * math.sin(gamma),
        curvature=kappa_b * math.cos(gamma),
        torsion=sign * kappa_b * math.sin(gamma),
        bending_sign=sign,
    )


def helix_centerline(prediction: HelixPrediction, n_points: int = 200):
    """Points (n_points, 3) [mm] of the predicted centre line, axis along z, starting at
    (r, 0, 0); for plotting and for cross-checks against simulated shapes. A mirrored helix
    (``bending_sign`` -1) turns the other way about the axis."""
    import numpy as np

    s = np.linspace(0.0, prediction.length, n_points)
    phi = prediction.bending_sign * s * prediction.kappa_b  # angle about the axis; 2 pi per turn length
    r = prediction.radius
    return np.column_stack([r * np.cos(phi), r * np.sin(phi), s * math.sin(prediction.helix_angle)])

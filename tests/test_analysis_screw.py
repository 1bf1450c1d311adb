"""The screw-motion helix measure on strips coiled exactly: a strip whose cross-sections follow
g(s) = exp(s xi) for a constant twist xi = (omega, v) (a rod with constant Darboux vector omega
per reference length and centre-line stretch |v|) is a helix of loops |omega| L / 2 pi, pitch
2 pi (omega . v) / |omega|^2 and radius |omega x v| / |omega|^2 (reference: these closed forms;
tolerance 1e-9), whatever rigid motion is added and however little of a turn it makes."""
import math

import numpy as np
import pytest
from scipy.linalg import expm
from scipy.spatial.transform import Rotation

from groovemorph.analysis.helix import fit_helix, strip_centreline
from groovemorph.analysis.screw import screw_helix


def _hat(w):
    return np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])


def _coiled_strip(omega, stretch, length=60.0, width=2.0, thick=1.5, nx=121, rigid=None):
    xs = np.linspace(0.0, length, nx)
    ys, zs = np.linspace(-width / 2, width / 2, 5), np.linspace(-thick / 2, thick / 2, 4)   # centred section
    xi = np.zeros((4, 4))
    xi[:3, :3] = _hat(omega)
    xi[:3, 3] = [stretch, 0.0, 0.0]
    ref, cur = [], []
    for s in xs:
        g = expm(s * xi)
        for y in ys:
            for z in zs:
                ref.append((s, y, z))
                cur.append(g[:3, :3] @ np.array([0.0, y, z]) + g[:3, 3])
    ref, cur = np.array(ref), np.array(cur)
    if rigid is not None:
        rot, shift = rigid
        cur = cur @ rot.T + shift
    return ref, cur - ref


def _expected(omega, stretch, length=60.0):
    w = np.asarray(omega, float)
    v = np.array([stretch, 0.0, 0.0])
    n2 = w @ w
    pitch = 2 * math.pi * abs(w @ v) / n2
    radius = np.linalg.norm(np.cross(w, v)) / n2
    gamma = math.atan2(pitch, 2 * math.pi * radius)
    return {"loops": math.sqrt(n2) * length / (2 * math.pi), "pitch": pitch, "radius": radius, "gamma": gamma,
            "kappa_b": math.cos(gamma) / radius}


@pytest.mark.parametrize("omega, stretch", [((0.015, 0.03, 0.0), 1.25),     # 0.32 turn, bend + twist
                                            ((0.05, 0.12, 0.0), 1.0),       # 1.25 turns
                                            ((0.02, -0.01, 0.03), 1.4)])   # bends about both axes
def test_screw_helix_recovers_the_coil(omega, stretch):
    rigid = (Rotation.from_rotvec([0.3, -1.1, 0.4]).as_matrix(), np.array([5.0, -2.0, 7.0]))
    ref, u = _coiled_strip(omega, stretch, rigid=rigid)
    h = screw_helix(ref, u, width=0.1)          # single columns of nodes: exact rigid sections
    exp = _expected(omega, stretch)
    for key, val in exp.items():
        assert getattr(h, key) == pytest.approx(val, rel=1e-9), key
    assert h.misfit < 1e-9 and h.coherence == pytest.approx(1.0, abs=1e-12)
    axis = rigid[0] @ (np.asarray(omega) / np.linalg.norm(omega))
    assert abs(abs(np.dot(h.axis, axis)) - 1.0) < 1e-9


def test_screw_and_centreline_fit_agree_on_a_full_turn():
    """Cross-check: over 1.25 turns the least-squares helix fit of the centre line and the
    screw measure (default sections, 1.2 mm thick: three columns) give the same pitch and
    loops (1e-3 relative)."""
    ref, u = _coiled_strip((0.05, 0.12, 0.0), 1.0)
    h = screw_helix(ref, u)
    f = fit_helix(strip_centreline(ref, u))
    assert f.pitch == pytest.approx(h.pitch, rel=1e-3) and f.loops == pytest.approx(h.loops, rel=1e-3)


def test_straight_strip_is_no_helix():
    """A straight, stretched strip, also turned and moved rigidly: no helix (loops 0, radius
    infinite), not a round-off axis with a 1e16 mm radius."""
    rigid = (Rotation.from_rotvec([0.7, 0.2, -0.4]).as_matrix(), np.array([1.0, 2.0, 3.0]))
    for r in (None, rigid):
        ref, u = _coiled_strip((0.0, 0.0, 0.0), 1.2, rigid=r)
        h = screw_helix(ref, u, width=0.1)
        assert h.loops == 0.0 and math.isinf(h.radius) and h.kappa_b == 0.0


def test_too_few_sections_for_the_turns_is_refused():
    """0.5 rad/mm: 9 sections over 48 mm are 6 mm apart, 3.0 rad per piece, near the half turn
    beyond which a piece's rotation would alias."""
    ref, u = _coiled_strip((0.0, 0.5, 0.0), 1.0)
    with pytest.raises(ValueError, match="0.9 pi"):
        screw_helix(ref, u, width=0.1, sections=9)
    assert screw_helix(ref, u, width=0.1, sections=33).loops == pytest.approx(0.5 * 60 / (2 * math.pi), rel=1e-9)


def test_bad_input_is_refused():
    ref, u = _coiled_strip((0.0, 0.02, 0.0), 1.0)
    with pytest.raises(ValueError, match="trim"):
        screw_helix(ref, u, trim=0.6)
    with pytest.raises(ValueError, match="shape"):
        screw_helix(ref, u[:-1])

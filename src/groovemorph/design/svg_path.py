"""SVG path data (tokenised) -> flattened subpaths (SVG 1.1 paths, implementation notes F.6
for elliptical arcs). Coordinates stay in SVG user units."""
from __future__ import annotations

import math

_ARGS = {"M": 2, "L": 2, "H": 1, "V": 1, "C": 6, "S": 4, "Q": 4, "T": 2, "A": 7, "Z": 0}


#: flattening tolerance in user units (set by :func:`flatten_path`)
_TOL = [0.01]


def _cubic(p0, p1, p2, p3):
    # Wang's bound: n segments keep the chord error below tol
    m = max(math.hypot(p0[0] - 2 * p1[0] + p2[0], p0[1] - 2 * p1[1] + p2[1]),
            math.hypot(p1[0] - 2 * p2[0] + p3[0], p1[1] - 2 * p2[1] + p3[1]))
    n = int(min(1000, max(4, math.ceil(math.sqrt(0.75 * m / _TOL[0])))))
    out = []
    for i in range(1, n + 1):
        t = i / n
        u = 1 - t
        out.append((u ** 3 * p0[0] + 3 * u * u * t * p1[0] + 3 * u * t * t * p2[0] + t ** 3 * p3[0],
                    u ** 3 * p0[1] + 3 * u * u * t * p1[1] + 3 * u * t * t * p2[1] + t ** 3 * p3[1]))
    return out


def _quad(p0, p1, p2):
    c1 = (p0[0] + 2 / 3 * (p1[0] - p0[0]), p0[1] + 2 / 3 * (p1[1] - p0[1]))
    c2 = (p2[0] + 2 / 3 * (p1[0] - p2[0]), p2[1] + 2 / 3 * (p1[1] - p2[1]))
    return _cubic(p0, c1, c2, p2)


def _angle(u, v):
    a = math.atan2(u[0] * v[1] - u[1] * v[0], u[0] * v[0] + u[1] * v[1])
    return a


def _arc(p1, rx, ry, phi_deg, large, sweep, p2):
    if p1 == p2:
        return []
    rx, ry = abs(rx), abs(ry)
    if rx == 0 or ry == 0:
        return [p2]
    phi = math.radians(phi_deg)
    cp, sp = math.cos(phi), math.sin(phi)
    dx, dy = (p1[0] - p2[0]) / 2, (p1[1] - p2[1]) / 2
    x1, y1 = cp * dx + sp * dy, -sp * dx + cp * dy
    lam = x1 * x1 / (rx * rx) + y1 * y1 / (ry * ry)
    if lam > 1:
        rx, ry = rx * math.sqrt(lam), ry * math.sqrt(lam)
    num = rx * rx * ry * ry - rx * rx * y1 * y1 - ry * ry * x1 * x1
    den = rx * rx * y1 * y1 + ry * ry * x1 * x1
    coef = math.sqrt(max(0.0, num / den)) * (1 if large != sweep else -1)
    cxp, cyp = coef * rx * y1 / ry, -coef * ry * x1 / rx
    cx = cp * cxp - sp * cyp + (p1[0] + p2[0]) / 2
    cy = sp * cxp + cp * cyp + (p1[1] + p2[1]) / 2
    u = ((x1 - cxp) / rx, (y1 - cyp) / ry)
    v = ((-x1 - cxp) / rx, (-y1 - cyp) / ry)
    th1, dth = _angle((1, 0), u), _angle(u, v)
    if not sweep and dth > 0:
        dth -= 2 * math.pi
    elif sweep and dth < 0:
        dth += 2 * math.pi
    r = max(rx, ry)
    step = 2 * math.acos(max(-1.0, 1 - _TOL[0] / r)) if r > _TOL[0] else math.pi / 2
    n = int(min(1000, max(4, math.ceil(abs(dth) / step))))
    out = []
    for i in range(1, n + 1):
        th = th1 + dth * i / n
        out.append((cx + rx * cp * math.cos(th) - ry * sp * math.sin(th),
                    cy + rx * sp * math.cos(th) + ry * cp * math.sin(th)))
    out[-1] = p2
    return out


def flatten_path(tokens, tol=0.01):
    """Tokens (commands and numbers as strings) -> [(points, closed), ...]; curves become
    chords within ``tol`` (user units)."""
    _TOL[0] = tol
    subpaths, pts = [], []
    cur = start = (0.0, 0.0)
    prev_ctrl, prev_cmd = None, ""
    i, cmd = 0, None

    def num():
        nonlocal i
        v = float(tokens[i])
        i += 1
        return v

    def flag():
        nonlocal i
        tok = tokens[i]
        if tok[0] in "01" and len(tok) > 1:  # compact flags "011" = 0, 1, then "1"
            tokens[i] = tok[1:]
            return int(tok[0])
        i += 1
        return int(float(tok))

    while i < len(tokens):
        tok = tokens[i]
        if tok.isalpha():
            cmd = tok
            i += 1
            if cmd in "Zz":
                if pts:
                    subpaths.append((pts, True))
                pts, cur, prev_cmd = [], start, "Z"
                continue
        elif cmd is None:
            raise ValueError(f"path data starts with {tok!r}, not a command")
        up, rel = cmd.upper(), cmd.islower()
        ox, oy = cur if rel else (0.0, 0.0)
        if up == "M":
            if pts:
                subpaths.append((pts, False))
            cur = start = (ox + num(), oy + num())
            pts = [cur]
            cmd = "l" if rel else "L"  # further pairs are line-tos
            prev_cmd = "M"
            continue
        if not pts:
            pts = [cur]
        if up == "L":
            new = [(ox + num(), oy + num())]
        elif up == "H":
            new = [(ox + num() if rel else num(), cur[1])]
        elif up == "V":
            new = [(cur[0], oy + num() if rel else num())]
        elif up in "CS":
            if up == "C":
                c1 = (ox + num(), oy + num())
            else:
                c1 = (2 * cur[0] - prev_ctrl[0], 2 * cur[1] - prev_ctrl[1]) if prev_cmd in "CS" else cur
            c2 = (ox + num(), oy + num())
            end = (ox + num(), oy + num())
            new, prev_ctrl = _cubic(cur, c1, c2, end), c2
        elif up in "QT":
            if up == "Q":
                c1 = (ox + num(), oy + num())
            else:
                c1 = (2 * cur[0] - prev_ctrl[0], 2 * cur[1] - prev_ctrl[1]) if prev_cmd in "QT" else cur
            end = (ox + num(), oy + num())
            new, prev_ctrl = _quad(cur, c1, end), c1
        elif up == "A":
            rx, ry, rot = num(), num(), num()
            large, sweep = flag(), flag()
            end = (ox + num(), oy + num())
            new = _arc(cur, rx, ry, rot, large, sweep, end)
        else:
            raise ValueError(f"unknown path command {cmd!r}")
        if new:
            pts.extend(new)
            cur = new[-1]
        prev_cmd = up
    if pts:
        subpaths.append((pts, False))
    return subpaths

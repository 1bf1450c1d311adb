"""Neo-Hookean fit of uniaxial compression data (Methods Eq. 1, Fig. S7, Table S2).

    sigma_eng = 2 C1 (lambda - 1 / lambda^2),   G = 2 C1,   E = 6 C1  (incompressible)

Data: a CSV with a header row. One strain column, ``strain`` (engineering, dimensionless)
or ``strain_percent`` / ``strain_%``; one stress column named ``stress_<unit>``,
``stress [<unit>]`` or ``stress (<unit>)``, e.g. ``stress_MPa``, ``stress [kPa]``
(engineering stress = force / initial area). Other columns are ignored.

Signs: compression may be written with negative strain and stress (the paper's convention,
strain 0 to -0.08) or as positive magnitudes. Each column's sign convention is taken from
the sign of its median, so both work, and the stretch is lambda = 1 - |strain| in the
majority direction (points of the other sign near zero, from noise, keep their sign).
Only points with |strain| <= ``max_strain`` (0.08 in the paper) are fitted.

The fit is linear least squares through the origin in the regressor
x = 2 (lambda - 1/lambda^2) with the signed (compressive < 0) stress y: C1 = sum(x y)/sum(x^2),
standard error s / sqrt(sum x^2) with s^2 = SS_res / (n - 1), and an exact t-based
confidence interval with n - 1 degrees of freedom (assuming independent, equal-variance
Gaussian stress errors). R^2 is the centred 1 - SS_res / SS_tot.
"""
from __future__ import annotations

import csv
import math
import re
from dataclasses import dataclass

import numpy as np

from ..errors import GroovemorphError, UnitError
from ..units import parse


@dataclass(frozen=True)
class CompressionData:
    """Compression test in internal units: engineering strain [-] and stress [MPa], signs
    as in the file; ``strain_sign``/``stress_sign`` say which sign the file uses for compression."""

    strain: tuple[float, ...]
    stress: tuple[float, ...]
    strain_sign: int    #: -1 if compressive strain is written negative, +1 if positive
    stress_sign: int    #: the same for the stress column
    source: str = ""

    def stretch(self) -> np.ndarray:
        """lambda = 1 - strain * strain_sign  (< 1 in compression)."""
        return 1.0 - np.asarray(self.strain) * self.strain_sign

    def signed_stress(self) -> np.ndarray:
        """Engineering stress [MPa], negative in compression (the sign of Eq. 1)."""
        return -np.asarray(self.stress) * self.stress_sign


@dataclass(frozen=True)
class CompressionFit:
    """Result of :func:`fit_compression`. Moduli in MPa."""

    C1: float
    C1_ci: tuple[float, float]     #: confidence interval of C1 [MPa]
    std_error: float               #: standard error of C1 [MPa]
    r2: float
    n_points: int
    max_strain: float              #: the fitted strain window |strain| <= max_strain [-]
    confidence: float              #: e.g. 0.95

    @property
    def shear_modulus(self) -> float:
        """G = 2 C1 [MPa]."""
        return 2.0 * self.C1

    @property
    def youngs_modulus(self) -> float:
        """E = 6 C1 [MPa] (incompressible, nu = 1/2)."""
        return 6.0 * self.C1

    def to_dict(self) -> dict:
        lo, hi = self.C1_ci
        return {
            "C1_MPa": self.C1, "C1_ci_MPa": [lo, hi],
            "G_MPa": self.shear_modulus, "G_ci_MPa": [2 * lo, 2 * hi],
            "E_MPa": self.youngs_modulus, "E_ci_MPa": [6 * lo, 6 * hi],
            "std_error_C1_MPa": self.std_error, "r2": self.r2, "n_points": self.n_points,
            "max_strain": self.max_strain, "confidence": self.confidence,
        }


_STRESS = re.compile(r"stress\s*(?:_|\[|\()\s*([^\]\)]+?)\s*[\]\)]?\s*", re.I)


def _column_scales(header, path):
    """Indices and scale factors (to internal units) of the strain and stress columns."""
    strain = stress = None
    for i, name in enumerate(h.strip() for h in header):
        low = name.lower()
        if low == "strain":
            strain = (i, 1.0)
        elif low in ("strain_percent", "strain_%", "strain [%]", "strain (%)"):
            strain = (i, 0.01)
        elif low.startswith("stress"):
            m = _STRESS.fullmatch(name)
            if not m:
                raise GroovemorphError(f"{path}: stress column {name!r} names no unit; "
                                       "call it e.g. 'stress_MPa' or 'stress [kPa]'")
            try:
                stress = (i, parse(f"1 {m.group(1)}", "stress", f"{path}: column {name!r}"))
            except UnitError as exc:
                raise GroovemorphError(str(exc)) from None
    if strain is None or stress is None:
        raise GroovemorphError(f"{path}: need a 'strain' (or 'strain_percent') column and a 'stress_<unit>' "
                               f"column; the header has {', '.join(map(repr, header))}")
    return strain, stress


def _sign(values, what, path):
    med = float(np.median(values))
    if med == 0.0:
        raise GroovemorphError(f"{path}: the {what} column is centred on zero; is this a compression test?")
    return -1 if med < 0 else 1


def read_compression_csv(path) -> CompressionData:
    """Read a compression-test CSV (see module docstring for columns, units and signs)."""
    try:
        with open(path, newline="", encoding="utf-8-sig") as fh:
            rows = [r for r in csv.reader(fh) if r and any(c.strip() for c in r)]
    except OSError as exc:
        raise GroovemorphError(f"{path}: cannot read ({exc.strerror})") from None
    except (UnicodeDecodeError, csv.Error) as exc:
        raise GroovemorphError(f"{path}: not a CSV text file ({exc})") from None
    if len(rows) < 3:
        raise GroovemorphError(f"{path}: need a header row and at least two data rows")
    (i_e, f_e), (i_s, f_s) = _column_scales(rows[0], path)
    strain, stress = [], []
    for line, row in enumerate(rows[1:], start=2):
        try:
            strain.append(float(row[i_e]) * f_e)
            stress.append(float(row[i_s]) * f_s)
        except (ValueError, IndexError):
            raise GroovemorphError(f"{path}: line {line}: cannot read strain/stress from {row!r}") from None
    e, s = np.asarray(strain), np.asarray(stress)
    if not (np.all(np.isfinite(e)) and np.all(np.isfinite(s))):
        raise GroovemorphError(f"{path}: strain and stress must be finite numbers")
    return CompressionData(tuple(strain), tuple(stress), _sign(e, "strain", path), _sign(s, "stress", path),
                           source=str(path))


def neo_hookean_stress(C1: float, stretch):
    """Methods Eq. 1: engineering stress [MPa] 2 C1 (lambda - 1/lambda^2) for ``C1`` [MPa]."""
    lam = np.asarray(stretch, float)
    return 2.0 * C1 * (lam - lam ** -2)


def fit_compression(data: CompressionData, max_strain: float = 0.08, confidence: float = 0.95) -> CompressionFit:
    """Fit C1 of Methods Eq. 1 to the points with |strain| <= ``max_strain`` [-]."""
    from scipy import stats

    if not 0 < max_strain < 1:
        raise GroovemorphError(f"max strain {max_strain!r} must lie in (0, 1)")
    if not 0 < confidence < 1:
        raise GroovemorphError(f"confidence {confidence!r} must lie in (0, 1)")
    lam = data.stretch()
    y = data.signed_stress()
    keep = np.abs(np.asarray(data.strain)) <= max_strain
    x, y = 2.0 * (lam[keep] - lam[keep] ** -2), y[keep]
    n = int(keep.sum())
    if n < 2 or not np.any(x != 0) or len(np.unique(x)) < 2:
        raise GroovemorphError(f"{data.source or 'compression data'}: {n} point(s) within {max_strain:g} strain, "
                               f"{len(np.unique(x))} distinct; need at least two distinct strains, not all zero "
                               "(repeated rows give no spread to judge a fit by)")
    with np.errstate(over="ignore", invalid="ignore"):   # absurd stresses: refused below, in one line
        sxx = float(x @ x)
        C1 = float(x @ y) / sxx
        resid = y - C1 * x
        ss_res = float(resid @ resid)
        ss_tot = float(np.sum((y - y.mean()) ** 2))
    se = math.sqrt(ss_res / (n - 1) / sxx) if math.isfinite(ss_res) else math.inf
    half = float(stats.t.ppf(0.5 + 0.5 * confidence, n - 1)) * se
    if not all(math.isfinite(v) for v in (C1, se, half, ss_tot)):
        raise GroovemorphError(f"{data.source or 'compression data'}: the fit overflows (stresses up to "
                               f"{float(np.max(np.abs(y))):.3g}: in MPa?)")
    return CompressionFit(C1=C1, C1_ci=(C1 - half, C1 + half), std_error=se,
                          r2=1.0 - ss_res / ss_tot if ss_tot > 0 else math.nan,
                          n_points=n, max_strain=max_strain, confidence=confidence)


def material_from_fit(fit: CompressionFit, base: str = "pasta", name: str | None = None):
    """A material with the fitted shear modulus G = 2 C1 and the bulk modulus K = 100 G, the
    K/G ratio of both Table S1 presets (so the near-incompressibility of the gel model is
    kept); every other parameter from preset ``base``."""
    from ..materials import preset

    if fit.C1 <= 0:
        raise GroovemorphError(f"fitted C1 = {fit.C1:g} MPa is not positive; cannot make a material from it")
    G = fit.shear_modulus
    return preset(base).replace(name=name or f"{base}-fit", shear_modulus=G, bulk_modulus=100.0 * G).check()


def plot_compression_fit(data: CompressionData, fit: CompressionFit, path) -> None:
    """PNG of the data (as compressive magnitudes: strain [-] and stress [kPa]) and the fit."""
    from matplotlib.figure import Figure

    lam = data.stretch()
    mag_e = 1.0 - lam                          # compressive strain, positive
    mag_s = -data.signed_stress() * 1e3        # compressive stress, positive, kPa
    inside = np.abs(np.asarray(data.strain)) <= fit.max_strain
    fig = Figure(figsize=(5.0, 3.6), dpi=120)
    ax = fig.add_subplot()
    ax.plot(mag_e[~inside], mag_s[~inside], ".", color="0.7", label="data (not fitted)")
    ax.plot(mag_e[inside], mag_s[inside], ".", color="C0", label="data (fitted)")
    e = np.linspace(0.0, fit.max_strain, 100)
    ax.plot(e, -neo_hookean_stress(fit.C1, 1.0 - e) * 1e3, "-", color="C3",
            label=f"neo-Hookean, C1 = {fit.C1 * 1e3:.4g} kPa")
    if mag_e.max() > fit.max_strain:          # extrapolation beyond the fitted window
        e = np.linspace(fit.max_strain, float(mag_e.max()), 100)
        ax.plot(e, -neo_hookean_stress(fit.C1, 1.0 - e) * 1e3, "--", color="C3", lw=1)
    ax.axvline(fit.max_strain, color="0.5", lw=0.8, ls="--")
    ax.set_xlabel("compressive engineering strain [-]")
    ax.set_ylabel("compressive engineering stress [kPa]")
    ax.set_title(f"G = 2C1 = {fit.shear_modulus * 1e3:.4g} kPa, E = 6C1 = {fit.youngs_modulus * 1e3:.4g} kPa, "
                 f"R² = {fit.r2:.4f}", fontsize=8)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path)

"""Materials: a frozen dataclass of Table S1 parameters, presets, and TOML load/save.

All fields are in the internal unit system (see :mod:`groovemorph.units`).
"""
from __future__ import annotations

import dataclasses
import difflib
import math
from dataclasses import dataclass

from ..errors import MaterialError, UnitError
from ..units import GAS_CONSTANT, exact_quantity, parse


@dataclass(frozen=True)
class Material:
    """Parameters of the polymeric gel model (Methods Eqs. 2-6, Table S1)."""

    name: str
    chi: float            #: Flory-Huggins interaction parameter [-]
    diffusivity: float    #: D [mm^2/s]
    phi0: float           #: as-made polymer volume fraction [-]
    molar_volume: float   #: Omega, volume of a mole of solvent [mm^3/mol]
    shear_modulus: float  #: G [MPa]
    bulk_modulus: float   #: K [MPa]
    t_d: float            #: surface time scale of the boundary potential, Eq. 6 [s]
    temperature: float    #: theta [K]

    @property
    def rt_over_omega(self) -> float:
        """R theta / Omega [MPa]: the scale of the chemical potential per solvent volume."""
        return GAS_CONSTANT * self.temperature / self.molar_volume

    def replace(self, **changes) -> "Material":
        return dataclasses.replace(self, **changes)

    def check(self) -> "Material":
        """Raise MaterialError unless every parameter is finite and in its physical range."""
        bad = []
        for f in dataclasses.fields(self):
            v = getattr(self, f.name)
            if f.name != "name" and not (isinstance(v, (int, float)) and math.isfinite(v)):
                bad.append(f"material {self.name!r}: {f.name} = {v!r} is not a finite number")
        if not bad:
            if not 0.0 < self.phi0 < 1.0:
                bad.append(f"material {self.name!r}: phi0 = {self.phi0} must lie strictly between 0 and 1")
            for key in ("diffusivity", "molar_volume", "shear_modulus", "bulk_modulus", "t_d", "temperature"):
                if getattr(self, key) <= 0:
                    bad.append(f"material {self.name!r}: {key} = {getattr(self, key)} must be positive")
        if bad:
            raise MaterialError("; ".join(bad))
        return self


# Table S1 of the paper. Temperatures are not given there; see docs/model.md:
# PDMS swells in diisopropylamine at room temperature (298 K); pasta cooks in water held
# at 85-90 C (Supplementary Text), so 363 K.
PRESETS = {
    "pdms": Material("pdms", chi=0.1, diffusivity=2.0e-3, phi0=0.99, molar_volume=1.0e5,
                     shear_modulus=1.0, bulk_modulus=100.0, t_d=16.0, temperature=298.0),
    "pasta": Material("pasta", chi=0.5, diffusivity=2.0e-3, phi0=0.9, molar_volume=1.0e5,
                      shear_modulus=0.045, bulk_modulus=4.5, t_d=60.0, temperature=363.0),
}

#: TOML key -> (dataclass field, quantity kind)
FIELDS = {
    "chi": ("chi", "dimensionless"),
    "diffusivity": ("diffusivity", "diffusivity"),
    "phi0": ("phi0", "dimensionless"),
    "molar_volume": ("molar_volume", "molar_volume"),
    "shear_modulus": ("shear_modulus", "stress"),
    "bulk_modulus": ("bulk_modulus", "stress"),
    "t_d": ("t_d", "time"),
    "temperature": ("temperature", "temperature"),
}


def closest_preset(material: Material) -> str:
    """The preset ``material`` is (by name) or is nearest to (a fitted or edited material:
    "pdms-fit"): the least sum of |ln| ratios of the positive parameters and of the solvent
    fractions 1 - phi0, plus |chi - chi_preset|. What defaults that depend on the kind of
    material (a strip law's thickness, end and grid) are taken from."""
    key = str(material.name).lower()
    if key in PRESETS:
        return key

    def distance(q: Material) -> float:
        logs = [(getattr(material, f), getattr(q, f)) for f in ("diffusivity", "molar_volume", "shear_modulus",
                                                                "bulk_modulus", "t_d", "temperature")]
        logs.append((1.0 - material.phi0, 1.0 - q.phi0))
        return sum(abs(math.log(a / b)) for a, b in logs) + abs(material.chi - q.chi)

    return min(PRESETS, key=lambda k: distance(PRESETS[k]))


def preset(name: str) -> Material:
    """The Table S1 preset ``name`` ("pdms" or "pasta")."""
    key = str(name).lower()
    if key not in PRESETS:
        hint = difflib.get_close_matches(key, PRESETS, n=1)
        more = f"; did you mean {hint[0]!r}?" if hint else ""
        raise MaterialError(f"unknown material {name!r} (presets: {', '.join(sorted(PRESETS))}){more}")
    return PRESETS[key]


def from_dict(table: dict, where: str = "material") -> Material:
    """Build a material from a TOML table: ``name`` (a preset, or a new name) plus any fields
    given with units, which override the preset's. A new name needs every field."""
    problems = []
    if not isinstance(table, dict):   # `material = "pdms"` in a material file, or a list
        raise MaterialError(f"{where}: a table of parameters ([material] with name = ... and values with "
                            f"units), got {type(table).__name__} {table!r:.60}")
    table = dict(table)
    name = table.pop("name", None)
    if name is None:
        raise MaterialError(f"{where}: missing 'name' (a preset: {', '.join(sorted(PRESETS))}, or a new name with all parameters)")
    base = PRESETS.get(str(name).lower())
    values = dataclasses.asdict(base) if base else {"name": str(name)}
    for key, raw in table.items():
        if key not in FIELDS:
            hint = difflib.get_close_matches(key, FIELDS, n=1)
            problems.append(f"{where}.{key}: unknown key" + (f"; did you mean {hint[0]!r}?" if hint else ""))
            continue
        field, kind = FIELDS[key]
        try:
            values[field] = parse(raw, kind, f"{where}.{key}")
        except UnitError as exc:
            problems.append(str(exc))
    missing = [k for k in FIELDS if FIELDS[k][0] not in values]
    if missing and not problems:
        hint = difflib.get_close_matches(str(name).lower(), PRESETS, n=1)
        if hint and len(missing) == len(FIELDS):
            raise MaterialError(f"unknown material {name!r}; did you mean {hint[0]!r}?")
        problems.append(f"{where}: material {name!r} is not a preset ({', '.join(sorted(PRESETS))}) "
                        f"and lacks {', '.join(missing)}")
    if problems:
        raise MaterialError("; ".join(problems))
    return Material(**values).check()


def to_dict(material: Material) -> dict:
    """Inverse of :func:`from_dict`: every field written with its unit."""
    out = {"name": material.name}
    for key, (field, kind) in FIELDS.items():
        v = getattr(material, field)
        # exactly: a fitted D re-read from the file is the fitted D, not its 12-digit neighbour
        out[key] = v if kind == "dimensionless" else exact_quantity(v, kind, _DISPLAY.get(kind))
    return out


_DISPLAY = {"diffusivity": "m**2/s", "molar_volume": "m**3/mol"}


def load(path) -> Material:
    """Read a material TOML file (a ``[material]`` table or a bare table)."""
    import tomllib

    try:
        with open(path, encoding="utf-8-sig") as fh:   # a byte-order mark (some Windows editors) is no TOML
            data = tomllib.loads(fh.read())
    except FileNotFoundError:
        raise MaterialError(f"material file {path} not found (or name a preset: {', '.join(PRESETS)})") from None
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError) as exc:
        raise MaterialError(f"material file {path} is not a readable TOML file ({exc})") from None
    return from_dict(data.get("material", data), where=f"{path}: material")


def save(material: Material, path) -> None:
    """Write ``material`` as a TOML file with a [material] table (every field with its unit,
    re-read exactly by :func:`load`)."""
    import tomli_w

    with open(path, "wb") as fh:
        tomli_w.dump({"material": to_dict(material)}, fh)

"""groovemorph equilibrium --material NAME: stress-free free-swelling equilibrium in the solvent."""
from __future__ import annotations

NAME = "equilibrium"
HELP = "free-swelling equilibrium of a material in its solvent (stretch, volume ratio, polymer fraction)"


def add_args(p):
    p.add_argument("--material", required=True, help="preset name (pdms, pasta) or a material TOML file")
    p.add_argument("--json", action="store_true")


def run(args) -> int:
    from pathlib import Path

    from .. import materials
    from ..physics.gel import as_made_potential, free_swelling
    from ._common import print_json

    m = materials.load(args.material) if Path(args.material).suffix == ".toml" else materials.preset(args.material)
    try:
        eq = free_swelling(m, 0.0)
    except ValueError as exc:   # an extreme (valid) parameter set: brentq finds no bracket
        raise materials.MaterialError(str(exc)) from None
    out = {"material": m.name, "stretch": eq.stretch, "volume_ratio": eq.volume_ratio,
           "swelling_ratio": eq.swelling_ratio, "polymer_fraction": eq.polymer_fraction,
           "as_made_chemical_potential_MPa": as_made_potential(m), "temperature_K": m.temperature}
    if args.json:
        print_json(out)
    else:
        print(f"{m.name}: free swelling in solvent at {m.temperature:g} K (mu = mu0, T = 0)\n"
              f"  stretch lambda      {eq.stretch:.6f}  (J^(1/3), relative to the as-made sheet)\n"
              f"  volume ratio J      {eq.volume_ratio:.6f}  (det F: volume / as-made volume)\n"
              f"  swelling ratio J^s  {eq.swelling_ratio:.6f}  (polymer + solvent volume per as-made volume, phi0 / phi; "
              f"J = J^s x J^e, J^e = {eq.volume_ratio / eq.swelling_ratio:.6f} the network's elastic part)\n"
              f"  polymer fraction    {eq.polymer_fraction:.6f}  (phi = phi0 / J^s; as made {m.phi0:g})")
    return 0

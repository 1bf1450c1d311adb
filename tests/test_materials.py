"""Materials: Table S1 presets, overrides, errors, TOML round trip."""
import math

import pytest

from groovemorph.errors import MaterialError
from groovemorph.materials import PRESETS, from_dict, load, preset, save, to_dict


def test_table_s1_presets():
    # Table S1: chi, D [m^2/s], phi0, Omega [m^3/mol], G, K [MPa], t_d [s]
    p, q = preset("pdms"), preset("pasta")
    assert (p.chi, p.diffusivity, p.phi0, p.molar_volume, p.shear_modulus, p.bulk_modulus, p.t_d) == \
        (0.1, 2e-3, 0.99, 1e5, 1.0, 100.0, 16.0)
    assert (q.chi, q.diffusivity, q.phi0, q.molar_volume, q.shear_modulus, q.bulk_modulus, q.t_d) == \
        (0.5, 2e-3, 0.9, 1e5, 0.045, 4.5, 60.0)
    # R theta / Omega at 298 K: 8314.46 * 298 / 1e5 = 24.777 MPa
    assert p.rt_over_omega == pytest.approx(8314.462618 * 298 / 1e5, rel=1e-12)
    # the temperatures the paper does not give, our documented choices (docs/model.md): PDMS in
    # solvent at room temperature, pasta in the water of 85-90 C the paper gives (363 K): 30.18 MPa
    assert (p.temperature, q.temperature) == (298.0, 363.0)
    assert q.rt_over_omega == pytest.approx(8314.462618 * 363 / 1e5, rel=1e-12)


def test_overrides_and_case():
    m = from_dict({"name": "PDMS", "shear_modulus": "2 MPa", "t_d": "0.5 min"})
    assert m.name == "pdms" and m.shear_modulus == 2.0 and m.t_d == 30.0 and m.chi == 0.1


def test_unknown_preset_suggests():
    with pytest.raises(MaterialError, match=r"unknown material 'psta'; did you mean 'pasta'\?"):
        from_dict({"name": "psta"})
    with pytest.raises(MaterialError, match="unknown material 'wood'"):
        preset("wood")


def test_new_material_needs_every_field():
    with pytest.raises(MaterialError, match="lacks diffusivity"):
        from_dict({"name": "gel", "chi": 0.3})
    full = {k: v for k, v in to_dict(preset("pasta")).items()}
    full["name"] = "my_dough"
    assert from_dict(full).name == "my_dough"


def test_unknown_key_and_unit_errors_collected():
    with pytest.raises(MaterialError) as info:
        from_dict({"name": "pdms", "chii": 0.2, "t_d": "16"})
    msg = str(info.value)
    assert "material.chii: unknown key; did you mean 'chi'?" in msg and "material.t_d: '16' has no unit" in msg


def test_check_rejects_unphysical():
    with pytest.raises(MaterialError, match="phi0 = 1.2 must lie strictly between 0 and 1"):
        from_dict({"name": "pdms", "phi0": 1.2})
    with pytest.raises(MaterialError, match="is not a finite number"):
        preset("pdms").replace(chi=math.nan).check()


def test_a_fitted_diffusivity_is_saved_exactly(tmp_path):
    # reference: exact equality; fit swelling's material file kept D to 12 digits
    # (2.42001493981e-10 for 2.420014939806178e-10 m^2/s), and 2.2e-3 mm^2/s is no m^2/s decimal's image
    for D in (2.420014939806178e-4, 2.2e-3, 1.9531939083047113e-3):
        m = preset("pdms").replace(diffusivity=D)
        save(m, tmp_path / "m.toml")
        assert load(tmp_path / "m.toml").diffusivity == D


@pytest.mark.parametrize("name", sorted(PRESETS))
def test_round_trip(name, tmp_path):
    m = preset(name)
    again = from_dict(to_dict(m))
    for field in ("chi", "diffusivity", "phi0", "molar_volume", "shear_modulus", "bulk_modulus", "t_d", "temperature"):
        assert getattr(again, field) == pytest.approx(getattr(m, field), rel=1e-12)
    save(m, tmp_path / "m.toml")
    assert load(tmp_path / "m.toml") == again

"""units.parse / format_quantity: the one place units are read; errors name the key."""
import math

import pytest

from groovemorph.errors import UnitError
from groovemorph.units import GAS_CONSTANT, format_quantity, parse


@pytest.mark.parametrize("text, kind, value", [
    ("1.5 mm", "length", 1.5), ("0.15 cm", "length", 1.5), ("1 inch", "length", 25.4),
    ("90 deg", "angle", math.pi / 2), ("1 rad", "angle", 1.0), ("10 min", "time", 600.0),
    ("2e-9 m^2/s", "diffusivity", 2e-3), ("45 kPa", "stress", 0.045), ("1e-4 m^3/mol", "molar_volume", 1e5),
    ("25 degC", "temperature", 298.15), ("0.078 1/mm", "curvature", 0.078), ("0.078/mm", "curvature", 0.078),
])
def test_parse_to_internal_units(text, kind, value):
    # internal system mm, s, MPa, mol, K, rad (exact conversions, tolerance 1e-12 relative)
    assert parse(text, kind, "k") == pytest.approx(value, rel=1e-12)


def test_dimensionless_accepts_numbers():
    assert parse(0.5, "dimensionless", "chi") == 0.5
    assert parse("0.9", "dimensionless", "phi0") == 0.9


@pytest.mark.parametrize("value, kind, message", [
    (1.5, "length", "sheet.width: 1.5 has no unit; write it with one, e.g. \"1.5 mm\""),
    ("1.5", "length", "sheet.width: '1.5' has no unit"),
    ("1.5 furlongz", "length", "sheet.width: cannot read '1.5 furlongz' as a quantity"),
    ("90 deg", "length", "sheet.width: '90 deg' is not a length (expected a unit like mm)"),
    ("2 mm", "angle", "sheet.width: '2 mm' is not an angle (expected a unit like deg)"),
    ("nan mm", "length", "sheet.width: value 'nan mm' is not finite"),
    (True, "length", "sheet.width: True has no unit"),
    ([1, "mm"], "length", "sheet.width: expected a quantity with a unit as a string"),
    # units are case-sensitive ("MM" is megamolar, "DEG" unknown): the message says what was meant
    ("15 MM", "length", "sheet.width: '15 MM' is not a length (expected a unit like mm; units are "
                        "case-sensitive: did you mean '15 mm'?)"),
    ("1 DEG", "angle", "sheet.width: cannot read '1 DEG' as a quantity (UndefinedUnitError"),
])
def test_errors_name_the_key(value, kind, message):
    with pytest.raises(UnitError) as info:
        parse(value, kind, "sheet.width")
    assert str(info.value).startswith(message)


def test_case_hint_only_where_lower_case_is_the_kind():
    with pytest.raises(UnitError, match=r"did you mean '1 deg'\?\)$"):
        parse("1 DEG", "angle", "a")
    with pytest.raises(UnitError) as info:     # "s" is no length: no hint
        parse("3 S", "length", "a")
    assert "case-sensitive" not in str(info.value)


def test_format_is_inverse_of_parse():
    for x, kind in ((1.5, "length"), (math.pi / 2, "angle"), (600.0, "time"), (0.045, "stress")):
        assert parse(format_quantity(x, kind), kind) == pytest.approx(x, rel=1e-12)
    assert format_quantity(math.pi / 2, "angle") == "90 deg"          # angles written in degrees
    assert format_quantity(2e-3, "diffusivity", "m**2/s") == "2e-09 m**2/s"


def test_gas_constant_in_internal_units():
    # R = 8.314462618 J/(mol K) = 8314.462618 mJ/(mol K) (CODATA 2018 exact)
    assert GAS_CONSTANT == pytest.approx(8.314462618e3, rel=1e-15)


@pytest.mark.parametrize("value, kind", [
    ("mm", "length"),          # pint read a unit alone as 1 of it
    ("a", "time"),             # ... and "a" as one year (31,557,600 s)
    ("1 mm\n/4", "length"),    # a second line was evaluated: 0.25 mm
    ("1 mm\n2", "length"),
    ("pi mm", "length"),       # an expression: 3.14 mm
    ("pi", "dimensionless"),
])
def test_a_quantity_needs_a_number_first(value, kind):
    with pytest.raises(UnitError, match="is not a"):
        parse(value, kind, "grooves[0].depth")


def test_negative_infinity_is_a_value_on_the_command_line(capsys):
    # argparse took "-inf" for an option and printed the whole usage; it is a value, refused
    # by the option's own check in one line
    from groovemorph.cli import main

    assert main(["model", "helix", "--length", "-inf mm", "--angle", "60deg", "--curvature", "0.05/mm"]) == 2
    err = capsys.readouterr().err
    assert "usage:" not in err and "error:" in err


def test_an_option_value_without_unit_is_one_line(tmp_path, capsys):
    """An option's value refused by its unit check (`--end 60`) is one line naming the option
    and pointing to --help, without argparse's usage (the user review: 12 lines of usage before
    the one that mattered); a missing argument keeps the usage."""
    from groovemorph.cli import main

    with pytest.raises(SystemExit) as exc:
        main(["simulate", "movie_s2_strip", "--out", str(tmp_path / "r"), "--end", "60"])
    err = capsys.readouterr().err
    assert exc.value.code == 2 and "usage:" not in err and len(err.strip().splitlines()) == 1
    assert "argument --end: '60' has no unit" in err and "groovemorph simulate --help" in err
    with pytest.raises(SystemExit):
        main(["simulate", "movie_s2_strip"])
    assert "usage:" in capsys.readouterr().err

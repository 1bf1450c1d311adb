"""Lengths below the smallest feature size the geometry kernel builds (validate.MIN_FEATURE,
1 um) are design problems naming the value and the minimum. A 1e-9 mm groove depth used to pass
`check`, then fail in `mesh` with an OCC traceback, hang the 2D mesher, and lose its ridges in
`mould --kind cast` without a word."""
import pytest

from groovemorph.cli import main
from groovemorph.design import loads, validate

from test_design_validate import BASE as VALIDATE_BASE, G0, problems

BASE = 'min_wall = "0 mm"\n' + VALIDATE_BASE
TAIL = "below the smallest feature size 0.001 mm (1 um) that the geometry kernel builds reliably"


@pytest.mark.parametrize("old, new, expected", [
    ('depth = "1 mm"', 'depth = "1e-9 mm"', f"{G0}: depth 1e-09 mm is {TAIL}"),
    ('width = "1.5 mm"', 'width = "0.0005 mm"', f"{G0}: width 0.0005 mm is {TAIL}"),
    ('gap = "1.5 mm"', 'gap = "1e-6 mm"', f"{G0}: gap 1e-06 mm is {TAIL}"),
    ('depth = "1 mm"', 'depth = "1.9999999 mm"',
     f"{G0}: depth 2 mm leaves a floor under the grooves of 1e-07 mm, {TAIL}"),
    ('depth = "1 mm"', 'depth = "1 mm"\nwall_tilt = "36.86989 deg"',
     f"{G0}: wall_tilt 36.8699 deg leaves a groove bottom w - 2 d tan(tilt) of"),
    ('depth = "1 mm"', 'depth = "1 mm"\nregion = { xmin = "5 mm", xmax = "5.0000001 mm" }',
     f"{G0}: region width xmax - xmin 1e-07 mm is {TAIL}"),
])
def test_groove_lengths_below_the_minimum(old, new, expected):
    text = BASE.replace(old, new, 1)
    assert any(p.startswith(expected) for p in problems(text)), problems(text)


@pytest.mark.parametrize("old, new, expected", [
    ('thickness = "2 mm"', 'thickness = "1e-4 mm"', f"sheet.thickness: 0.0001 mm is {TAIL}"),
    ('length = "25.5 mm"', 'length = "1e-9 mm"', f"sheet.length: 1e-09 mm is {TAIL}"),
    ('width = "5 mm"', 'width = "1e-9 mm"', f"sheet.width: 1e-09 mm is {TAIL}"),
])
def test_sheet_sizes_below_the_minimum(old, new, expected):
    assert expected in problems(BASE.replace(old, new, 1))


def test_tiny_polygon_edge_and_mesh_sizes():
    text = BASE.replace('length = "25.5 mm"\nwidth = "5 mm"',
                        'outline = "polygon"\npoints = [["0 mm", "0 mm"], ["25.5 mm", "0 mm"], '
                        '["25.5 mm", "5 mm"], ["25.5 mm", "5.0000001 mm"], ["0 mm", "5 mm"]]')
    text += '[mesh]\nsize = "1e-6 mm"\ncorner_radius = "1e-5 mm"\n'
    probs = problems(text)
    assert f"sheet.points: edge 2 (from point 2) 1e-07 mm is {TAIL}" in probs
    assert f"mesh.size: 1e-06 mm is {TAIL}" in probs
    assert f"mesh.corner_radius: 1e-05 mm is {TAIL} (0 = sharp corners)" in probs


def test_one_micrometre_itself_is_accepted():
    assert validate(loads(BASE)) == []
    assert validate(loads(BASE.replace('depth = "1 mm"', 'depth = "0.001 mm"'))) == []


def test_check_mesh_and_mould_refuse_a_near_zero_depth(tmp_path, capsys):
    f = tmp_path / "thin.toml"
    f.write_text(BASE.replace('depth = "1 mm"', 'depth = "1e-9 mm"'))   # BASE has its protocol
    for args in (["check", str(f)], ["mesh", str(f), "--dim", "3", "--out", str(tmp_path / "m")],
                 ["mould", str(f), "--kind", "cast", "--out", str(tmp_path / "c.stl")]):
        assert main(args) == 2, args
        assert f"{G0}: depth 1e-09 mm is {TAIL}" in capsys.readouterr().err
    assert not (tmp_path / "c.stl").exists()

"""Design files: TOML -> Design -> TOML -> Design round trips, unit and key errors that name
the key, every problem of a file collected, SVG/DXF outlines."""
import dataclasses
import math
import textwrap

import numpy as np
import pytest

from groovemorph.design import (AnnulusSector, Design, GrooveGroup, MeshSettings, Polygon, Protocol,
                                Rectangle, Region, Sheet, Stage, dumps, from_dict, load,
                                loads, save, to_dict)
from groovemorph.design.layout import analytic_volume
from groovemorph.errors import DesignError
from groovemorph.examples import example_path, list_examples
from groovemorph.materials import preset

S2 = """
[material]
name = "pdms"

[sheet]
outline = "rectangle"
length = "25.5 mm"
width = "5 mm"
thickness = "2 mm"

[[grooves]]
pattern = "parallel"
side = "top"
width = "1.5 mm"
gap = "1.5 mm"
depth = "1 mm"
angle = "90 deg"
wall_tilt = "0 deg"

[protocol]
stages = [ { kind = "swell", duration = "600 s" } ]
"""


def problems_of(text, base_dir=None):
    with pytest.raises(DesignError) as info:
        loads(textwrap.dedent(text), base_dir=base_dir)
    return info.value.problems


def test_issue_example_reads_in_internal_units():
    d = loads(S2)
    assert d.sheet == Sheet(Rectangle(25.5, 5.0), 2.0)
    g = d.grooves[0]
    assert (g.pattern, g.side, g.width, g.gap, g.depth) == ("parallel", "top", 1.5, 1.5, 1.0)
    assert g.angle == pytest.approx(math.pi / 2, rel=1e-15) and g.wall_tilt == 0.0
    assert d.protocol.stages == (Stage("swell", 600.0),)
    assert d.material == preset("pdms")


@pytest.mark.parametrize("name", list_examples())
def test_round_trip_every_example(name):
    d1 = load(example_path(name))
    d2 = loads(dumps(d1))
    assert d2 == d1                                  # exact: every float written so it re-reads equal
    assert dumps(d2) == dumps(d1)                    # and the text is a fixed point


def test_round_trip_awkward_values():
    # floats that 12 significant digits cannot carry, units other than the written ones,
    # infinite region bounds, every optional table: the round trip is still exact
    d1 = Design(material=preset("pasta").replace(diffusivity=2.1e-3 / 3.0, chi=0.4),
                sheet=Sheet(AnnulusSector(12.0 + 1e-13, 36.0, math.radians(137.3),
                                          ((0.0, 36.0), (24.0, 0.0), (-24.0, 0.0))), 0.1 + 0.2),
                grooves=(GrooveGroup("radial", "bottom", 1.0 / 3.0, 0.1, angular_period=math.radians(9.1),
                                     wall_tilt=0.01, count=3, offset=0.02, center=(0.0, 0.0),
                                     region=Region(xmin=-30.0, ymax=float("inf")), inner_radius=13.0),
                         GrooveGroup("parallel", "top", 0.5, 0.15, gap=0.7, angle=math.radians(33.3))),
                protocol=Protocol((Stage("swell", 100.0 / 7.0, t_d=5.5), Stage("deswell", 60.0)),
                                  switch_width=0.5),
                mesh=MeshSettings(0.25, 0.05, 0.07, corner_segments=12), name="awkward", min_wall=0.05)
    assert from_dict(to_dict(d1)) == d1
    assert loads(dumps(d1)) == d1
    assert to_dict(d1)["grooves"][0]["region"] == {"xmin": "-30 mm"}      # infinite bounds left out


def test_round_trip_through_files(tmp_path):
    d1 = load(example_path("wing"))
    save(d1, tmp_path / "w.toml")
    assert load(tmp_path / "w.toml") == d1


def test_non_preset_material_round_trips():
    text = S2.replace('name = "pdms"', 'name = "pdms"\nshear_modulus = "1.3 MPa"\ndiffusivity = "3e-9 m^2/s"')
    d1 = loads(text)
    assert d1.material.shear_modulus == 1.3 and d1.material.diffusivity == pytest.approx(3e-3, rel=1e-12)
    d2 = loads(dumps(d1))
    assert d2 == d1
    assert set(to_dict(d1)["material"]) == {"name", "shear_modulus", "diffusivity"}   # only the overrides


def test_material_as_preset_string():
    d = loads(S2.replace('[material]\nname = "pdms"', 'material = "pasta"'))
    assert d.material == preset("pasta")


def test_material_from_a_file_next_to_the_design(tmp_path):
    """[material] file = "fit.toml" reads a material file (as `fit --material-out` writes it) relative
    to the design file, its other keys overriding the file's; `material = "fit.toml"` is the same;
    a missing file is one of the design's problems; the design writes the material out whole, so
    a results folder's design.toml needs no file (equal after the round trip)."""
    from groovemorph import materials

    fitted = preset("pdms").replace(diffusivity=2.7e-3, t_d=21.0)
    materials.save(fitted, tmp_path / "fit.toml")
    text = S2.replace('[material]\nname = "pdms"', '[material]\nfile = "fit.toml"\nchi = "0.2"')
    (tmp_path / "d.toml").write_text(text)
    d = load(tmp_path / "d.toml")
    assert d.material == fitted.replace(chi=0.2)
    (tmp_path / "e.toml").write_text(S2.replace('[material]\nname = "pdms"', 'material = "fit.toml"'))
    assert load(tmp_path / "e.toml").material == fitted
    assert loads(dumps(d)) == d
    assert any("material file" in p and "nowhere.toml not found" in p
               for p in problems_of(S2.replace('name = "pdms"', 'file = "nowhere.toml"'), base_dir=tmp_path))


def test_name_defaults_to_file_stem(tmp_path):
    (tmp_path / "my_strip.toml").write_text(S2)
    assert load(tmp_path / "my_strip.toml").name == "my_strip"


# ---------------------------------------------------------------- unit errors name the key


@pytest.mark.parametrize("key, value, expected", [
    ("length", '"25.5"', "sheet.length: '25.5' has no unit"),
    ("length", "25.5", "sheet.length: 25.5 has no unit"),
    ("length", '"25.5 furlongz"', "sheet.length: cannot read '25.5 furlongz'"),
    ("length", '"25.5 deg"', "sheet.length: '25.5 deg' is not a length"),
    ("length", '"nan mm"', "sheet.length: value 'nan mm' is not finite"),
    ("length", '"inf mm"', "sheet.length: value 'inf mm' is not finite"),
])
def test_unit_errors_name_the_key(key, value, expected):
    probs = problems_of(S2.replace('length = "25.5 mm"', f"{key} = {value}"))
    assert any(p.startswith(expected) for p in probs), probs


def test_groove_angle_given_as_length():
    probs = problems_of(S2.replace('angle = "90 deg"', 'angle = "90 mm"'))
    assert probs == ["grooves[0].angle: '90 mm' is not an angle (expected a unit like deg)"]


def test_all_problems_of_a_file_are_collected():
    text = S2.replace('name = "pdms"', 'name = "pdsm"').replace('width = "5 mm"', 'width = "5"') \
        .replace('gap = "1.5 mm"', 'gap = "1.5 deg"').replace('"swell"', '"soak"') \
        .replace('depth = "1 mm"', 'depth = "1 mm"\ndepht = "1 mm"')
    text += '\n[[grooves]]\npattern = "parallel"\nwidth = "1 mm"\ngap = "1 mm"\ndepth = "2 mm"\n'
    probs = problems_of(text)
    expected = ["unknown material 'pdsm'; did you mean 'pdms'?",
                "sheet.width: '5' has no unit",
                "grooves[0].gap: '1.5 deg' is not a length",
                "grooves[0].depht: unknown key; did you mean 'depth'?",
                "protocol.stages[0].kind: 'soak' is not one of swell, deswell",
                "grooves[1] (top, parallel): depth 2 mm >= sheet thickness 2 mm"]
    for e in expected:
        assert any(e in p for p in probs), (e, probs)
    assert len(probs) == len(expected)
    assert "\n" not in "".join(probs)                # each problem one line


@pytest.mark.parametrize("old, new, expected", [
    ("[sheet]", "[sheeet]", "design.sheeet: unknown key; did you mean 'sheet'?"),
    ('outline = "rectangle"', 'outline = "rectangel"', "sheet.outline: 'rectangel' is not one of"),
    ('thickness = "2 mm"', 'thickness = "2 mm"\nthicknes = "2 mm"', "sheet.thicknes: unknown key; did you mean 'thickness'?"),
    ('wall_tilt = "0 deg"', 'wall_tilt = "0 deg"\nwall_tlit = "0 deg"', "grooves[0].wall_tlit: unknown key; did you mean 'wall_tilt'?"),
    ('pattern = "parallel"', 'pattern = "paralel"', "grooves[0].pattern: 'paralel' is not one of parallel, radial; did you mean 'parallel'?"),
    ('side = "top"', 'side = "tpo"', "grooves[0].side: 'tpo' is not one of top, bottom; did you mean 'top'?"),
    ('duration = "600 s"', 'duraton = "600 s"', "protocol.stages[0].duraton: unknown key; did you mean 'duration'?"),
    ('width = "5 mm"', 'width = "5 mm"\ninner_radius = "3 mm"', "sheet.inner_radius: not used by outline 'rectangle'"),
    ('angle = "90 deg"', 'angle = "90 deg"\ncenter = ["0 mm", "0 mm"]', "grooves[0].center: applies to radial grooves only"),
    ('depth = "1 mm"', 'depth = "1 mm"\nregion = { xmni = "1 mm" }', "grooves[0].region.xmni: unknown key; did you mean 'xmin'?"),
    ('name = "pdms"', 'name = "pdms"\nshear_modulos = "1 MPa"', "material.shear_modulos: unknown key; did you mean 'shear_modulus'?"),
    ('thickness = "2 mm"', '', "sheet.thickness: missing"),
    ('width = "1.5 mm"', '', "grooves[0].width: missing"),
])
def test_key_errors(old, new, expected):
    probs = problems_of(S2.replace(old, new, 1))
    assert any(expected in p for p in probs), probs


def test_radial_rejects_parallel_angle():
    text = S2.replace('pattern = "parallel"', 'pattern = "radial"').replace('gap = "1.5 mm"', 'gap = "1.5 mm"\ncenter = ["12 mm", "-20 mm"]')
    probs = problems_of(text)
    assert probs == ["grooves[0].angle: applies to parallel grooves only (radial grooves follow rays "
                     "from center; use angular_period or gap)"]


def test_invalid_toml_and_missing_file(tmp_path):
    with pytest.raises(DesignError, match="not valid TOML"):
        loads("[sheet\n")
    with pytest.raises(DesignError, match="no such file"):
        load(tmp_path / "nope.toml")


# ---------------------------------------------------------------- outlines from files

SVG = """<svg xmlns="http://www.w3.org/2000/svg" width="40mm" height="30mm" viewBox="0 0 20 15">
  <rect x="0" y="0" width="1" height="1"/>
  <g transform="translate(2,1)">
    <path d="M 0 0 h 10 v 4 H 0 z"/>
  </g>
  <polyline points="0,0 1,0 1,1"/>
</svg>"""


def file_design(tmp_path, svg_text, name="shape.svg", extra=""):
    (tmp_path / name).write_text(svg_text)
    return loads(S2.replace('outline = "rectangle"\nlength = "25.5 mm"\nwidth = "5 mm"',
                            f'outline = "file"\npath = "{name}"\n{extra}'), base_dir=tmp_path)


def test_svg_outline_units_flip_and_largest_shape(tmp_path):
    d = file_design(tmp_path, SVG)
    poly = d.sheet.outline
    assert isinstance(poly, Polygon) and poly.source == "shape.svg"
    # the 10 x 4 user-unit rectangle at (2, 1) (largest shape), 2 mm per user unit (40 mm / 20),
    # y flipped about the viewBox bottom (15): x 4..24 mm, y (15-5)*2..(15-1)*2 = 20..28 mm
    xs, ys = zip(*poly.points)
    assert (min(xs), max(xs), min(ys), max(ys)) == pytest.approx((4.0, 24.0, 20.0, 28.0), abs=1e-12)
    assert analytic_volume(d) == pytest.approx(20 * 8 * 2 - 6 * 1.5 * 1.0 * 8, rel=1e-12)  # 6 grooves fit 20 mm
    d2 = loads(dumps(d))                             # written as a polygon: no file needed any more
    assert d2 == d


def test_svg_path_commands_and_arcs(tmp_path):
    # a 20 x 10 stadium: two half-circle arcs (A, a) joined by lines (L, l), relative and absolute,
    # area 20*10 - (10*10 - pi*5^2) = 100 + 25 pi; with scale 0.5 every length halves
    svg = ('<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 40 40" width="40mm">'
           '<path d="M5,10 L15,10 a5,5 0 0,1 0,10 l-10,0 A5 5 0 015,10 Z"/></svg>')
    d = file_design(tmp_path, svg, extra="scale = 0.5")
    from shapely.geometry import Polygon as P

    pts = d.sheet.outline.points
    exact = 0.25 * (100 + 25 * math.pi)
    # chords of sagitta <= 0.01 mm lose at most 2/3 * sagitta * arc length = 0.1 mm^2 here
    assert exact - 0.1 <= P(pts).area <= exact
    # every point lies on the stadium: y = 10 or 15 mm after the flip (40 - y, times 0.5) on the
    # straight parts, else on a half circle of radius 2.5 mm about (2.5, 7.5) or (7.5, 7.5)
    for x, y in pts:
        on_line = 2.5 - 1e-9 <= x <= 7.5 + 1e-9 and min(abs(y - 10.0), abs(y - 15.0)) < 1e-9
        on_arc = min(abs(math.hypot(x - cx, y - 12.5) - 2.5) for cx in (2.5, 7.5)) < 1e-9
        assert on_line or on_arc, (x, y)


def test_svg_without_closed_shape(tmp_path):
    (tmp_path / "open.svg").write_text('<svg xmlns="http://www.w3.org/2000/svg">'
                                       '<polyline points="0,0 10,0 10,10"/></svg>')
    probs = problems_of(S2.replace('outline = "rectangle"\nlength = "25.5 mm"\nwidth = "5 mm"',
                                   'outline = "file"\npath = "open.svg"'), base_dir=tmp_path)
    assert len(probs) == 1 and probs[0].startswith("sheet.path: ") and "no closed path" in probs[0]


def test_outline_file_missing(tmp_path):
    probs = problems_of(S2.replace('outline = "rectangle"\nlength = "25.5 mm"\nwidth = "5 mm"',
                                   'outline = "file"\npath = "petal.svg"'), base_dir=tmp_path)
    assert len(probs) == 1 and "petal.svg: no such file" in probs[0]


def test_dxf_outline(tmp_path):
    ezdxf = pytest.importorskip("ezdxf")
    doc = ezdxf.new()
    doc.header["$INSUNITS"] = 5                        # centimetres
    doc.modelspace().add_lwpolyline([(0, 0), (3, 0), (3, 0.5), (0, 0.5)], close=True)
    doc.saveas(tmp_path / "strip.dxf")
    d = loads(S2.replace('outline = "rectangle"\nlength = "25.5 mm"\nwidth = "5 mm"',
                         'outline = "file"\npath = "strip.dxf"'), base_dir=tmp_path)
    xs, ys = zip(*d.sheet.outline.points)
    assert (max(xs) - min(xs), max(ys) - min(ys)) == pytest.approx((30.0, 5.0), abs=1e-9)
    # 30 x 5 x 2 mm with 9 grooves (9*3 + 1.5 <= 30): 300 - 9 * 1.5 * 1 * 5
    assert analytic_volume(d) == pytest.approx(300.0 - 9 * 7.5, rel=1e-12)


def test_dxf_without_ezdxf_says_how_to_install(tmp_path, monkeypatch):
    import sys

    monkeypatch.setitem(sys.modules, "ezdxf", None)   # import ezdxf now raises ImportError
    (tmp_path / "a.dxf").write_text("0\nEOF\n")
    probs = problems_of(S2.replace('outline = "rectangle"\nlength = "25.5 mm"\nwidth = "5 mm"',
                                   'outline = "file"\npath = "a.dxf"'), base_dir=tmp_path)
    assert len(probs) == 1 and "pip install ezdxf" in probs[0]


def test_svg_with_a_hole_or_an_unreadable_attribute_is_refused(tmp_path):
    # a ring drawn as an outer and an inner square read as the solid outer one (600 instead of
    # 450 mm^3): refused; attributes that crashed the reader are one clear problem each
    ring = ('<svg xmlns="http://www.w3.org/2000/svg" width="20mm" viewBox="0 0 20 20">'
            '<path d="M0,0 H20 V20 H0 Z M5,5 H15 V15 H5 Z"/></svg>')
    with pytest.raises(DesignError, match=r"1 closed shape\(s\) inside the outline"):
        file_design(tmp_path, ring)
    for bad in ('width="10mm" viewBox="0 0 0 10"', 'viewBox="a b c d"', 'width="1.2.3mm" viewBox="0 0 10 4"'):
        svg = f'<svg xmlns="http://www.w3.org/2000/svg" {bad}><rect width="10" height="4"/></svg>'
        with pytest.raises(DesignError, match="cannot read the drawing"):
            file_design(tmp_path, svg, name="bad.svg")
    with pytest.raises(DesignError, match="cannot read the drawing"):
        file_design(tmp_path, '<svg xmlns="http://www.w3.org/2000/svg"><g transform="translate()">'
                    '<rect width="10" height="4"/></g></svg>', name="t.svg")
    for bad in ('width="10em"', 'height="4ex"', 'width="10 mmm"'):   # read as 1 mm per user unit before 0.8.5
        svg = f'<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 10 4" {bad}><rect width="10" height="4"/></svg>'
        with pytest.raises(DesignError, match=r"a unit groovemorph does not read as a length"):
            file_design(tmp_path, svg, name="u.svg")
    pct = file_design(tmp_path, '<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 20 8" width="100%">'
                      '<rect width="20" height="8"/></svg>', name="p.svg")   # no physical size: user units as mm
    xs, ys = zip(*pct.sheet.outline.points)
    assert (max(xs) - min(xs), max(ys) - min(ys)) == pytest.approx((20.0, 8.0), abs=1e-12)


def test_dxf_with_an_unknown_drawing_unit_is_refused(tmp_path):
    ezdxf = pytest.importorskip("ezdxf")
    doc = ezdxf.new()
    doc.header["$INSUNITS"] = 7   # kilometres: read as mm before 0.8.2
    doc.modelspace().add_lwpolyline([(0, 0), (10, 0), (10, 5), (0, 5)], close=True)
    doc.saveas(tmp_path / "km.dxf")
    with pytest.raises(DesignError, match=r"\$INSUNITS = 7"):
        loads(S2.replace('outline = "rectangle"\nlength = "25.5 mm"\nwidth = "5 mm"',
                         'outline = "file"\npath = "km.dxf"'), base_dir=tmp_path)


def test_values_no_decimal_in_the_written_unit_converts_back_to_are_still_exact():
    """Reference: exact equality after a write and a read. A D of 2.2e-3 mm^2/s written as
    "2.2e-09 m**2/s" read back as 0.0021999999999999997 (the conversion's rounding; no m^2/s
    decimal maps to it): 1 in 4 random diffusivities and 1 in 8 angles changed by an ulp per
    rerun of a results folder's design.toml. Such values go in the internal unit."""
    rng = np.random.default_rng(3)
    d0 = load(example_path("helix_strip"))
    for D, angle in zip(np.append(rng.uniform(1e-4, 1e-2, 200), 2.2e-3), np.append(rng.uniform(0.1, 3.0, 200), 0.5)):
        d1 = dataclasses.replace(d0, material=d0.material.replace(diffusivity=float(D)),
                                 grooves=(dataclasses.replace(d0.grooves[0], angle=float(angle)),))
        d2 = loads(dumps(d1))
        assert (d2.material.diffusivity, d2.grooves[0].angle) == (d1.material.diffusivity, d1.grooves[0].angle)
        assert dumps(d2) == dumps(d1)
    assert to_dict(d1)["material"]["diffusivity"] == "0.0022 mm**2/s"

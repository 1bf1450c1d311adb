"""Polygon outlines run either way in design files (TOML points, SVG, DXF): reading turns them
counter-clockwise, the orientation the 3D geometry needs (a clockwise square used to fail with
"OCC-Triangulation could not be built"); a clockwise Polygon built in Python is a validation
problem, not a meshing failure."""
import pytest

from groovemorph.design import Design, Polygon, Sheet, loads, validate
from groovemorph.design.shapes import counter_clockwise, signed_area
from groovemorph.errors import DesignError
from groovemorph.materials import preset

CCW = (("0 mm", "0 mm"), ("10 mm", "0 mm"), ("10 mm", "10 mm"), ("0 mm", "10 mm"))
CW = (("0 mm", "0 mm"), ("0 mm", "10 mm"), ("10 mm", "10 mm"), ("10 mm", "0 mm"))


def square(points, name="square"):
    pts = ", ".join(f'["{x}", "{y}"]' for x, y in points)
    return f"""name = "{name}"
[material]
name = "pdms"
[sheet]
outline = "polygon"
thickness = "1 mm"
points = [{pts}]
[[grooves]]
pattern = "parallel"
width = "0.5 mm"
gap = "1 mm"
depth = "0.5 mm"
"""


def test_clockwise_square_reads_as_the_counter_clockwise_one():
    ccw, cw = loads(square(CCW)), loads(square(CW))
    assert signed_area(cw.sheet.outline.points) > 0
    assert cw == ccw                         # same points in the same order, first point kept
    assert cw.sheet.outline.points[0] == (0.0, 0.0)


def test_closing_point_stays_last_when_turned():
    closed = CW + (CW[0],)
    d = loads(square(closed))
    pts = d.sheet.outline.points
    assert pts == ((0.0, 0.0), (10.0, 0.0), (10.0, 10.0), (0.0, 10.0), (0.0, 0.0))


def test_counter_clockwise_leaves_ccw_and_degenerate_rings_alone():
    ring = ((0.0, 0.0), (1.0, 0.0), (0.0, 1.0))
    assert counter_clockwise(ring) == ring
    assert counter_clockwise(ring[::-1]) == ((0.0, 1.0), (0.0, 0.0), (1.0, 0.0))
    flat = ((0.0, 0.0), (1.0, 0.0), (2.0, 0.0))
    assert counter_clockwise(flat) == flat   # no area: validate reports it, nothing to turn


def test_clockwise_svg_outline_is_turned(tmp_path):
    # SVG y points down and is flipped on reading: this square, clockwise as drawn on the page,
    # comes out clockwise in the sheet plane too (0,10 -> 10,10 -> 10,0 -> 0,0)
    svg = ('<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 10 10" width="10mm">'
           '<polygon points="0,0 10,0 10,10 0,10"/></svg>')
    (tmp_path / "sq.svg").write_text(svg)
    text = square(CCW).replace('outline = "polygon"', 'outline = "file"\npath = "sq.svg"')
    text = text.replace(text[text.index("points ="):text.index("\n[[grooves]]")], "")
    d = loads(text, base_dir=tmp_path)
    assert signed_area(d.sheet.outline.points) == pytest.approx(100.0)


def test_clockwise_dxf_outline_is_turned(tmp_path):
    ezdxf = pytest.importorskip("ezdxf")
    doc = ezdxf.new()
    doc.header["$INSUNITS"] = 4                        # millimetres
    doc.modelspace().add_lwpolyline([(0, 0), (0, 10), (10, 10), (10, 0)], close=True)
    doc.saveas(tmp_path / "sq.dxf")
    text = square(CCW).replace('outline = "polygon"', 'outline = "file"\npath = "sq.dxf"')
    text = text.replace(text[text.index("points ="):text.index("\n[[grooves]]")], "")
    d = loads(text, base_dir=tmp_path)
    assert signed_area(d.sheet.outline.points) == pytest.approx(100.0)


def test_clockwise_polygon_from_python_is_a_validation_problem():
    pts = ((0.0, 0.0), (0.0, 10.0), (10.0, 10.0), (10.0, 0.0))
    d = Design(material=preset("pdms"), sheet=Sheet(Polygon(pts), 1.0))
    (msg,) = validate(d)
    assert msg.startswith("sheet.points: the points run clockwise; list them counter-clockwise")
    assert validate(Design(material=preset("pdms"), sheet=Sheet(Polygon(counter_clockwise(pts)), 1.0))) == []


def test_clockwise_square_meshes_in_3d():
    from groovemorph.mesh import mesh_3d

    mesh = mesh_3d(loads(square(CW, name="cw")), size=2.0, groove_size=0.5)
    assert mesh.ne > 0 and set(mesh.GetBoundaries()) == {"exposed"}


def test_clockwise_is_told_beside_other_sheet_problems():
    """A thickness problem must not hide the orientation one (both are the user's to fix)."""
    pts = ((0.0, 0.0), (0.0, 10.0), (10.0, 10.0), (10.0, 0.0))
    msgs = validate(Design(material=preset("pdms"), sheet=Sheet(Polygon(pts), -1.0)))
    assert any("thickness" in m for m in msgs) and any("run clockwise" in m for m in msgs), msgs


def test_repeated_point_is_a_problem():
    """A zero-length edge (a point listed twice in a row) is named, as a 1e-9 mm one is."""
    pts = CCW[:2] + CCW[1:2] + CCW[2:]
    with pytest.raises(DesignError) as info:
        loads(square(pts))
    assert "point 2 repeats point 1 (a zero-length edge)" in str(info.value), info.value

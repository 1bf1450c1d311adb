"""Stamp and casting moulds: watertight 2-manifolds whose volume equals the hand-computed
plate + stoppers + ridges (or block - cavity + ridges), and ridges where the grooves go."""
import json
import math
import zipfile
import xml.etree.ElementTree as ET

import numpy as np
import pytest
import trimesh

import groovemorph

from groovemorph.design import AnnulusSector, Design, GrooveGroup, Rectangle, Sheet
from groovemorph.design.layout import grooves
from groovemorph.errors import DesignError, GroovemorphError
from groovemorph.fabricate.mould import cast_mould, cast_volume, save_mould, stamp_mould, stamp_volume
from groovemorph.materials import preset

# Movie S2 strip: 25.5 x 5 x 2 mm, w = g = 1.5 mm, d = 1 mm -> 8 grooves at x = 1.5..3, 4.5..6, ...
S2 = Design(material=preset("pdms"), sheet=Sheet(Rectangle(25.5, 5.0), 2.0),
            grooves=(GrooveGroup("parallel", "top", 1.5, 1.0, gap=1.5),), name="movie-s2")


def tilted(side="top", count=4):
    # Fig. 3-like strip: 80 x 5 x 1.5 mm, grooves at beta = 30 deg, w = 1, d = 0.75, walls tilted 10 deg
    return Design(material=preset("pdms"), sheet=Sheet(Rectangle(80.0, 5.0), 1.5),
                  grooves=(GrooveGroup("parallel", side, 1.0, 0.75, gap=1.5, angle=math.radians(30),
                                       wall_tilt=math.radians(10), count=count),), name="tilted")


def assert_solid(mesh):
    assert mesh.is_watertight and mesh.is_winding_consistent and mesh.is_volume
    assert mesh.euler_number == 2            # one closed genus-0 body
    assert len(mesh.split(only_watertight=False)) == 1


def test_movie_s2_stamp_volume_by_hand():
    mesh = stamp_mould(S2, plate_thickness=3.0, margin=2.0, stopper_width=3.0, corner_radius=0.0)
    assert_solid(mesh)
    # plate (25.5 + 2*2) x (5 + 2*(2 + 3)) x 3 = 1327.5; stoppers 2 x 29.5 x 3 x 2 (sheet h) = 354;
    # ridges 8 x 1.5 x 1 x 5 = 60  ->  1741.5 mm^3 (tolerance 1e-6 relative)
    assert mesh.volume == pytest.approx(1327.5 + 354.0 + 60.0, rel=1e-6)
    assert stamp_volume(S2, corner_radius=0.0) == pytest.approx(1741.5, rel=1e-12)
    # stoppers stand h = 2 mm above the plate face; ridges d = 1 mm
    assert mesh.extents == pytest.approx((29.5, 15.0, 3.0 + 2.0), rel=1e-12)
    tips = mesh.vertices[np.isclose(mesh.vertices[:, 2], 3.0 + 1.0)]
    # grooves at x = 1.5..3, 4.5..6, ... in the design = plate x - margin
    xs = np.unique(np.round(tips[:, 0] - 2.0, 9))
    assert xs == pytest.approx(np.sort(np.concatenate([1.5 + 3 * np.arange(8), 3.0 + 3 * np.arange(8)])))


def test_movie_s2_cast_volume_by_hand():
    mesh = cast_mould(S2, wall=3.0, floor=2.0, corner_radius=0.0)
    assert_solid(mesh)
    # block (25.5 + 6) x (5 + 6) x (2 + 2) ... floor 2 + cavity depth 2: 31.5 x 11 x 4 = 1386;
    # cavity 25.5 x 5 x 2 = 255; ridges 60  ->  1191 mm^3
    assert mesh.volume == pytest.approx(1386.0 - 255.0 + 60.0, rel=1e-6)
    assert cast_volume(S2, wall=3.0, floor=2.0, corner_radius=0.0) == pytest.approx(1191.0, rel=1e-12)


#: what one rounded tip corner takes off the Movie S2 ridges [mm^2]: a 90 deg corner rounded by
#: r = 0.1 mm (the 2D section's default) as a polyline of 6 segments, r^2 (1 - 3 sin 15 deg)
CORNER = 0.1 ** 2 * (1 - 3 * math.sin(math.radians(15)))


def test_ridge_tips_are_rounded_as_the_section_is_simulated():
    # reference: the sharp mould's volume by hand less 8 ridges x 2 corners x 5 mm x CORNER
    # (1e-9 relative), and the tip's cross-section: the corner points of the simulated
    # section's fillet (mesh/section2d.py), here on every ridge at its full height
    from groovemorph.fabricate.mould import simulated_corner_radius

    assert simulated_corner_radius(S2) == 0.1
    mesh = stamp_mould(S2)
    assert_solid(mesh)
    assert mesh.metadata["corner_radius"] == 0.1
    assert mesh.volume == pytest.approx(1741.5 - 16 * 5.0 * CORNER, rel=1e-9)
    assert stamp_volume(S2) == pytest.approx(mesh.volume, rel=1e-12)
    assert cast_mould(S2, wall=3.0, floor=2.0).volume == pytest.approx(1191.0 - 16 * 5.0 * CORNER, rel=1e-9)
    tips = mesh.vertices[np.isclose(mesh.vertices[:, 2], 3.0 + 1.0)]
    xs = np.unique(np.round(tips[:, 0] - 2.0, 9))     # the flat tip now ends r inside the groove's edges
    assert xs == pytest.approx(np.sort(np.concatenate([1.6 + 3 * np.arange(8), 2.9 + 3 * np.arange(8)])))
    # a design meshed in 3D has sharp corners, and so has its mould; a radius that does not fit is refused
    assert simulated_corner_radius(tilted()) == 0.0
    with pytest.raises(GroovemorphError, match="does not fit"):
        stamp_mould(S2, corner_radius=0.8)


def test_tilted_trapezoid_ridges_by_hand():
    d = tilted()
    mesh = stamp_mould(d, plate_thickness=2.0, margin=1.0, stopper_width=2.0)
    assert_solid(mesh)
    w, depth = 1.0, 0.75
    b = w - 2 * depth * math.tan(math.radians(10))
    # each ridge: trapezoid (w + b)/2 * d swept across the 5 mm strip at 30 deg: length 5 / sin 30 = 10 mm
    ridges = 4 * 0.5 * (w + b) * depth * 5.0 / math.sin(math.radians(30))
    plate = (80 + 2) * (5 + 2 * 3) * 2.0
    stoppers = 2 * 82 * 2.0 * 1.5
    assert mesh.volume == pytest.approx(plate + stoppers + ridges, rel=1e-6)


@pytest.mark.parametrize("side", ["top", "bottom"])
def test_ridge_tips_land_on_the_grooves(side):
    # handedness: a top stamp is printed mirrored in y and pressed face down; a bottom stamp is
    # used as printed. Map the tip vertices back to design coordinates; each must lie within
    # bottom_width/2 (+1e-9) of a groove centre line at 30 deg
    d = tilted(side, count=None)
    mesh = stamp_mould(d, plate_thickness=2.0, margin=1.0, stopper_width=2.0)
    assert_solid(mesh)
    tips = mesh.vertices[np.isclose(mesh.vertices[:, 2], 2.0 + 0.75)]
    x = tips[:, 0] - 1.0
    y = (5.0 + 1.0 + 2.0 - tips[:, 1]) if side == "top" else tips[:, 1] - 3.0
    gs = grooves(d)
    n = np.array(gs[0].normal)
    s_tip = x * n[0] + y * n[1]
    s_lines = np.array([g.origin[0] * n[0] + g.origin[1] * n[1] for g in gs])
    dist = np.min(np.abs(s_tip[:, None] - s_lines[None, :]), axis=1)
    assert np.all(dist <= gs[0].bottom_width / 2 + 1e-9)
    assert np.all((x > -1e-9) & (x < 80 + 1e-9) & (y > -1e-9) & (y < 5 + 1e-9))


def test_radial_sector_cast():
    # Fig. 4 sector: s1 = 10, s2 = 30 mm, 120 deg, radial bottom grooves every 10 deg
    d = Design(material=preset("pdms"), sheet=Sheet(AnnulusSector(10.0, 30.0, math.radians(120)), 1.5),
               grooves=(GrooveGroup("radial", "bottom", 1.0, 0.75, angular_period=math.radians(10)),))
    mesh = cast_mould(d)
    assert_solid(mesh)
    # arcs are polygons within 1e-3 mm in the mould, exact in cast_volume: agree to 1e-6
    assert mesh.volume == pytest.approx(cast_volume(d), rel=1e-6)
    assert mesh.metadata["mirrored_y"] is False


def test_double_sided_and_too_deep():
    both = Design(material=preset("pasta"), sheet=Sheet(Rectangle(40.0, 20.0), 2.0),
                  grooves=(GrooveGroup("parallel", "top", 0.5, 1.0, gap=1.5),
                           GrooveGroup("parallel", "bottom", 0.5, 1.0, gap=1.5, angle=0.0)))
    with pytest.raises(DesignError, match="both faces"):
        stamp_mould(both)
    with pytest.raises(DesignError, match="both faces"):
        cast_mould(both)
    assert_solid(stamp_mould(both, side="bottom"))
    deep = Design(material=preset("pasta"), sheet=Sheet(Rectangle(20.0, 5.0), 1.0),
                  grooves=(GrooveGroup("parallel", "top", 0.5, 1.0, gap=1.5),))
    with pytest.raises(DesignError, match="less than the sheet thickness"):
        stamp_mould(deep)


def test_stl_and_3mf_files(tmp_path):
    mesh = stamp_mould(S2, corner_radius=0.0)
    save_mould(mesh, tmp_path / "m.stl")
    header = (tmp_path / "m.stl").read_bytes()[:80].decode("ascii")   # what made it (was empty)
    assert header.startswith(f"groovemorph {groovemorph.__version__} stamp mould of {S2.name!r} (top-face grooves)")
    back = trimesh.load(tmp_path / "m.stl")
    assert back.is_watertight
    assert back.volume == pytest.approx(1741.5, rel=1e-6)        # float32 STL coordinates
    save_mould(mesh, tmp_path / "m.3mf")
    with zipfile.ZipFile(tmp_path / "m.3mf") as z:
        root = ET.fromstring(z.read("3D/3dmodel.model"))
        about = root.find("{http://schemas.microsoft.com/3dmanufacturing/core/2015/02}metadata")
        assert about.get("name") == "Application" and about.text.startswith(f"groovemorph {groovemorph.__version__} stamp")
        assert "3D/3dmodel.model" in z.read("_rels/.rels").decode()
    ns = {"m": "http://schemas.microsoft.com/3dmanufacturing/core/2015/02"}
    assert root.get("unit") == "millimeter"
    v = np.array([[float(e.get(k)) for k in "xyz"] for e in root.iterfind(".//m:vertex", ns)])
    f = np.array([[int(e.get(k)) for k in ("v1", "v2", "v3")] for e in root.iterfind(".//m:triangle", ns)])
    again = trimesh.Trimesh(v, f)
    assert again.is_watertight and again.volume == pytest.approx(1741.5, rel=1e-6)


def test_cli_mould(tmp_path, capsys):
    io = pytest.importorskip("groovemorph.design.io")
    from groovemorph.cli import main

    path = tmp_path / "s2.toml"
    path.write_text(io.dumps(S2))
    out = tmp_path / "cast.stl"
    assert main(["mould", str(path), "--out", str(out), "--kind", "cast", "--wall", "3mm", "--floor", "2mm",
                 "--corner-radius", "0 mm", "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["volume_mm3"] == pytest.approx(1191.0, rel=1e-6) and info["watertight"]
    assert trimesh.load(out).volume == pytest.approx(1191.0, rel=1e-6)
    assert main(["mould", str(path), "--out", str(tmp_path / "m.obj")]) == 2
    assert "unknown mould format" in capsys.readouterr().err

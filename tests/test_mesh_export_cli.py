"""VTU export (read back with meshio), the design picture and ``groovemorph mesh``."""
import math
from pathlib import Path

import meshio
import numpy as np
import pytest

from groovemorph.cli import main
from groovemorph.design import Design, GrooveGroup, Rectangle, Sheet, Symmetry, load
from groovemorph.materials import preset
from groovemorph.mesh import section_area, dof_count, mesh_2d, mesh_3d, write_vtu
from groovemorph.mesh.export import REGION_TAGS
from groovemorph.viz.design_plot import plot_design, section_profile

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
STRIP = EXAMPLES / "movie_s2_strip.toml"


def strip(half=False, tilt=0.0):
    return Design(material=preset("pdms"), sheet=Sheet(Rectangle(25.5, 5.0), 2.0),
                  grooves=(GrooveGroup("parallel", "top", 1.5, 1.0, gap=1.5, wall_tilt=tilt),),
                  symmetry=Symmetry(x=half), name="strip")


def _cells(m, kind):
    return [(c.data, r) for c, r in zip(m.cells, m.cell_data["region"]) if c.type == kind]


def test_vtu_2d_section_points_are_x_z_0(tmp_path):
    mesh = mesh_2d(strip(half=True), size=0.5, min_size=1 / 32)
    back = meshio.read(write_vtu(mesh, tmp_path / "m.vtu"))
    assert back.points.shape == (mesh.nv, 3)
    assert np.all(back.points[:, 2] == 0.0)        # (x, z, 0) convention
    assert back.points[:, 0].max() == pytest.approx(12.75)   # half model x <= L/2
    assert back.points[:, 1].max() == pytest.approx(2.0)     # second coordinate = thickness
    (tri, reg), = _cells(back, "triangle")
    assert len(tri) == mesh.ne and set(reg) == {REGION_TAGS["sheet"]}
    (lines, lreg), = _cells(back, "line")
    assert set(lreg) == {REGION_TAGS["exposed"], REGION_TAGS["symmetry_x"]}
    # triangle areas add up to the exact section area (sharp: (L T - 8 w d) / 2 = 19.5 mm^2,
    # plus the rounded groove-bottom corners)
    p = back.points[tri]
    area = 0.5 * np.abs((p[:, 1, 0] - p[:, 0, 0]) * (p[:, 2, 1] - p[:, 0, 1])
                        - (p[:, 1, 1] - p[:, 0, 1]) * (p[:, 2, 0] - p[:, 0, 0]))
    assert area.sum() == pytest.approx(section_area(strip(half=True)), rel=1e-9)
    assert section_area(strip(half=True)) > 19.5


def test_vtu_3d_tetra_volume(tmp_path):
    mesh = mesh_3d(strip(), size=1.0, groove_size=0.5)
    back = meshio.read(write_vtu(mesh, tmp_path / "m.vtu"))
    (tets, reg), = _cells(back, "tetra")
    assert len(tets) == mesh.ne
    p = back.points[tets]
    vol = np.abs(np.einsum("ij,ij->i", np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), p[:, 3] - p[:, 0])) / 6
    assert vol.sum() == pytest.approx(195.0, rel=1e-9)  # 25.5*5*2 - 8*1.5*1*5
    (tris, treg), = _cells(back, "triangle")
    assert set(treg) == {REGION_TAGS["exposed"]}


def test_section_profile_of_tilted_strip():
    # the picture's section: solid between z_bottom and z_top; its area is the exact section
    # area L T - 8 (w + b)/2 d (b = w - 2 d tan 20 deg), up to the sampling of the slopes
    tilt = math.radians(20)
    (xs, bot, top), = section_profile(strip(tilt=tilt), 2.5, n=4000)
    area = np.trapezoid(top - bot, xs)
    b = 1.5 - 2 * math.tan(tilt)
    assert area == pytest.approx(25.5 * 2 - 8 * (1.5 + b) / 2, rel=1e-6)


def test_design_png_shows_grooves(tmp_path):
    import matplotlib.image as mpimg

    path = plot_design(load(STRIP), tmp_path / "design.png")
    img = mpimg.imread(path)
    # the top grooves are drawn in tab:blue (alpha 0.55 on grey): some strongly blue pixels
    blue = (img[..., 2] - img[..., 0] > 0.2)
    assert blue.mean() > 0.01


def test_cli_mesh_2d_writes_files_and_reports_dofs(tmp_path, capsys):
    out = tmp_path / "out"
    rc = main(["mesh", str(STRIP), "--out", str(out), "--size", "0.5mm", "--min-size", "0.05 mm"])
    assert rc == 0
    text = capsys.readouterr().out
    assert (out / "mesh.vtu").is_file() and (out / "design.png").is_file()
    assert "2D mesh" in text
    # the DOFs printed are those of the same mesh built through the API
    mesh = mesh_2d(load(STRIP), size=0.5, min_size=0.05)
    assert f"DOFs (P2 displacement + P1 + P1): {dof_count(mesh)}" in text
    back = meshio.read(out / "mesh.vtu")
    assert len(back.points) == mesh.nv


def test_cli_mesh_errors_are_one_line(tmp_path, capsys):
    rc = main(["mesh", str(STRIP), "--out", str(tmp_path), "--size", "0.25"])
    assert rc == 2
    assert "--size" in capsys.readouterr().err
    rc = main(["mesh", str(EXAMPLES / "cone_sector.toml"), "--out", str(tmp_path), "--dim", "2"])
    err = capsys.readouterr().err
    assert rc == 2 and "rectangle" in err and "Traceback" not in err


def test_the_mesh_folder_says_what_made_it(tmp_path):
    # reference: the design re-read from mesh.json is the example; the options as given
    # (None: the mesher's default), the version, and the counts that were printed
    import json

    from groovemorph import __version__
    from groovemorph.cli import main
    from groovemorph.design.io import from_dict, load_design

    assert main(["mesh", "movie_s2_strip", "--out", str(tmp_path / "m"), "--size", "1mm", "--json"]) == 0
    rec = json.loads((tmp_path / "m" / "mesh.json").read_text())
    assert from_dict(rec["design"]) == load_design("movie_s2_strip")
    assert rec["options"]["size"] == 1.0 and rec["options"]["min_size"] is None and rec["options"]["dim"] == 2
    assert rec["version"] == __version__ and rec["dofs_p2p1p1"] > 0
    assert rec["command"] == ["groovemorph", "mesh", "movie_s2_strip", "--out", str(tmp_path / "m"), "--size", "1mm",
                              "--json"]   # the options as typed, not only as read

"""mesh warns (stderr, one line) when the mesh has more dofs than simulate handles on a small machine."""
import json

import pytest

import groovemorph.mesh
from groovemorph.cli import main
from groovemorph.cli.mesh import LARGE_DOFS


def test_large_mesh_warns(tmp_path, capsys, monkeypatch):
    # the 2D strip meshes in a second; its dof count is replaced by a 3D saddle's
    monkeypatch.setattr(groovemorph.mesh, "dof_count", lambda mesh: 1_410_000)
    assert main(["mesh", "movie_s2_strip", "--out", str(tmp_path), "--json"]) == 0
    cap = capsys.readouterr()
    assert json.loads(cap.out)["dofs_p2p1p1"] == 1_410_000          # JSON unharmed
    warning = cap.err.strip()
    assert warning.count("\n") == 0 and "1,410,000 dofs" in warning and "--size" in warning
    # in 3D the advice is the groove zone's size, which sets most of the mesh (--size barely does)
    assert main(["mesh", "movie_s2_strip", "--out", str(tmp_path / "3d"), "--dim", "3", "--size", "2mm", "--json"]) == 0
    warning = capsys.readouterr().err.strip()
    assert warning.count("\n") == 0 and "--groove-size or [mesh] groove_size" in warning


def test_small_mesh_is_quiet(tmp_path, capsys):
    assert main(["mesh", "movie_s2_strip", "--out", str(tmp_path), "--size", "1mm"]) == 0
    cap = capsys.readouterr()
    assert "warning" not in cap.err
    dofs = int(next(l for l in cap.out.splitlines() if "DOFs" in l).rsplit(":", 1)[1])
    assert dofs < LARGE_DOFS


def test_layer_growth_must_exceed_one(tmp_path, capsys):
    """growth is a ratio of successive layer heights (no unit): 0 and 1 are refused as such."""
    for g in ("0", "1"):
        assert main(["mesh", "movie_s2_strip", "--out", str(tmp_path), "--growth", g]) == 2
        err = capsys.readouterr().err
        assert "growth" in err and "> 1" in err and " mm" not in err, err


def test_geometric_order_is_checked(tmp_path, capsys):
    """--order is the 3D mesh's geometric order: 0 is refused, and so is anything but 1 in 2D
    (where it used to be accepted and ignored)."""
    for argv in (["--order", "0", "--dim", "3"], ["--order", "2", "--dim", "2"]):
        assert main(["mesh", "movie_s2_strip", "--out", str(tmp_path), *argv]) == 2
        assert "--order" in capsys.readouterr().err


def test_simulate_groove_size_sets_the_designs_mesh(tmp_path, monkeypatch):
    """`simulate --groove-size` reaches the 3D mesher as the design's [mesh] groove_size (so the
    results folder's design.toml records it); in 2D it is refused as `mesh` refuses it."""
    import groovemorph.cli.run_design as rd
    from groovemorph.mesh.mesh3d import default_groove_size

    seen = {}

    def fake_run_design(design, out, **kw):
        seen["design"] = design
        raise SystemExit(0)
    monkeypatch.setattr(rd, "run_design", fake_run_design)
    with pytest.raises(SystemExit):
        main(["simulate", "movie_s2_strip", "--dim", "3", "--groove-size", "0.3mm", "--out", str(tmp_path / "r")])
    design = seen["design"]
    assert design.mesh.groove_size == pytest.approx(0.3, rel=1e-12)
    assert default_groove_size(design, 1.0) == pytest.approx(0.3, rel=1e-12)   # what mesh_3d uses


def test_simulate_groove_size_refused_in_2d_and_below_a_micron(tmp_path, capsys):
    assert main(["simulate", "movie_s2_strip", "--groove-size", "0.3mm", "--out", str(tmp_path / "r")]) == 2
    assert "--groove-size is for --dim 3" in capsys.readouterr().err
    assert not (tmp_path / "r").exists()
    with pytest.raises(SystemExit) as exc:   # argparse's usage error, exit status 2
        main(["simulate", "movie_s2_strip", "--dim", "3", "--groove-size", "0.1um", "--out", str(tmp_path / "r")])
    assert exc.value.code == 2
    assert "smallest feature size" in capsys.readouterr().err


def test_coarse_groove_zone_is_warned_about(tmp_path, capsys):
    """A groove size above half the grooves' smallest width or depth (Movie S2: d = 1 mm, so
    0.5 mm) warns: on such a mesh the 3D strip barely bent (0.0007 against 0.019 /mm)."""
    import dataclasses

    from groovemorph.design import load
    from groovemorph.examples import example_path
    from groovemorph.mesh.mesh3d import coarse_grooves_warning

    design = load(example_path("movie_s2_strip"))
    assert coarse_grooves_warning(design) is None          # the automatic size never warns
    assert coarse_grooves_warning(design, 0.5) is None
    assert "fewer than 2 elements" in coarse_grooves_warning(design, 0.75, size=2.0)
    assert coarse_grooves_warning(design, 0.75, size=0.4) is None    # mesh_3d meshes the grooves at min(0.75, 0.4)
    ds = dataclasses.replace(design, mesh=dataclasses.replace(design.mesh, groove_size=0.75))
    assert "groove size 0.75 mm" in coarse_grooves_warning(ds, size=1.0)
    assert main(["mesh", "movie_s2_strip", "--dim", "3", "--size", "2mm", "--groove-size", "0.75mm",
                 "--out", str(tmp_path / "m")]) == 0
    assert "fewer than 2 elements" in capsys.readouterr().err


def test_coarse_2d_layers_are_warned_about(tmp_path, capsys):
    """A 2D section whose exposed-face elements exceed 1/32 mm warns (the pasta strip on a
    uniform 0.5 mm section peaked at 3x the default mesh's, its ends through each other); the
    default grading (size/32) and explicit fine layers do not."""
    from groovemorph.mesh.mesh2d import coarse_layers_warning

    assert coarse_layers_warning() is None and coarse_layers_warning(0.5) is None    # 0.5/32 mm layers
    assert coarse_layers_warning(0.75, 1 / 64) is None and coarse_layers_warning(1.0) is None
    assert "0.5 mm elements at the exposed faces" in coarse_layers_warning(0.5, 0.5)
    assert "0.25 mm elements" in coarse_layers_warning(0.25, 0.5)     # min_size >= size: no layers
    assert "0.0625 mm elements" in coarse_layers_warning(2.0)
    assert main(["mesh", "movie_s2_strip", "--out", str(tmp_path / "m"), "--size", "0.5mm", "--min-size", "0.5mm"]) == 0
    assert "not resolved" in capsys.readouterr().err


def test_a_dip_within_five_percent_of_the_peak_is_not_a_reversal():
    from groovemorph.analysis.results import bending_reversed
    from groovemorph.cli.run_design import _most_negative

    barely = {"peak_curvature_per_mm": 7e-4, "min_curvature_per_mm": -2e-5, "time_of_min_s": 12.2}
    demo = {"peak_curvature_per_mm": 0.0514, "min_curvature_per_mm": -0.0162, "time_of_min_s": 410.1}
    assert not bending_reversed(barely) and bending_reversed(demo)
    assert "noise, not a reversal" in _most_negative(barely)
    assert "noise" not in _most_negative(demo)
    assert not bending_reversed({"peak_curvature_per_mm": 0.05, "min_curvature_per_mm": 0.0})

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

"""mesh warns (stderr, one line) when the mesh has more dofs than simulate handles on a small machine."""
import json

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

"""Flat-pack savings on shapes with known volumes: a plate vs the same plate rolled into a
half cylinder (analytic boxes and hull), a rotated box (OBB), and a synthetic results folder."""
import json
import math

import meshio
import numpy as np
import pytest

from groovemorph.cli import main
from groovemorph.design import Design, GrooveGroup, Rectangle, Sheet, Symmetry
from groovemorph.design.io import dumps
from groovemorph.errors import GroovemorphError
from groovemorph.materials import preset
from groovemorph.fabricate.pack import pack_results, pack_saving, packing_volumes

L, W, H = 60.0, 5.0, 2.0       # plate length, width, thickness [mm]
N = 60                         # arc segments of the rolled plate (even: a node at the top)
R = L / math.pi                # mid-surface radius: the half circumference is L
RO = R + H / 2


def plate_points():
    g = np.meshgrid(np.linspace(0, L, 31), [0.0, W], [0.0, H], indexing="ij")
    return np.column_stack([a.ravel() for a in g])


def half_cylinder_points():
    th = np.linspace(0.0, math.pi, N + 1)
    pts = [(-r * math.cos(t), y, r * math.sin(t)) for r in (R - H / 2, RO) for y in (0.0, W) for t in th]
    return np.array(pts)


# analytic: aabb = obb = 2 Ro x Ro x W; hull = inscribed N-gon half disk, N/2 Ro^2 sin(pi/N), times W
AABB_ROLLED = 2 * RO * RO * W
HULL_ROLLED = 0.5 * N * RO ** 2 * math.sin(math.pi / N) * W


def test_plate_volumes_are_the_plate():
    v = packing_volumes(plate_points())
    for m in ("aabb", "obb", "hull"):
        assert getattr(v, m) == pytest.approx(L * W * H, rel=1e-9), m   # a box is its own box and hull
    assert v.aabb_extents == pytest.approx((L, W, H))


def test_half_cylinder_saving():
    res = pack_saving(plate_points(), half_cylinder_points())
    assert res.morphed.aabb == pytest.approx(AABB_ROLLED, rel=1e-9)
    assert res.morphed.obb == pytest.approx(AABB_ROLLED, rel=1e-9)
    assert res.morphed.hull == pytest.approx(HULL_ROLLED, rel=1e-9)
    # saving = 1 - V_flat / V_morphed; here 1 - 600 / 4039.5 = 85.1 %, within the paper's 59-86 %
    assert res.saving["aabb"] == pytest.approx(1 - L * W * H / AABB_ROLLED, rel=1e-9)
    assert res.saving["hull"] == pytest.approx(1 - L * W * H / HULL_ROLLED, rel=1e-9)
    assert 0.59 < res.saving["aabb"] < 0.86
    assert res.volume_ratio is None and res.saving_equal_volume == {}


def test_swelling_alone_saves_nothing_at_equal_volume():
    # a plate swollen uniformly by lambda = 1.75 (PDMS's free swelling) without morphing: its
    # boxes and hull grow by J = lambda^3, so the plain saving is 1 - 1/J = 81 % -- all swelling --
    # and the saving at equal volume is 0 (both to 1e-9); rolled after swelling, the equal-volume
    # saving is the unswollen half cylinder's
    lam = 1.75
    res = pack_saving(plate_points(), lam * plate_points(), volume_ratio=lam ** 3)
    for m in ("aabb", "obb", "hull"):
        assert res.saving[m] == pytest.approx(1 - lam ** -3, rel=1e-9)
        assert res.saving_equal_volume[m] == pytest.approx(0.0, abs=1e-9)
    rolled = pack_saving(plate_points(), lam * half_cylinder_points(), volume_ratio=lam ** 3)
    assert rolled.saving_equal_volume["aabb"] == pytest.approx(1 - L * W * H / AABB_ROLLED, rel=1e-9)
    with pytest.raises(GroovemorphError, match="volume ratio"):
        pack_saving(plate_points(), plate_points(), volume_ratio=float("nan"))


def test_oriented_box_of_a_rotated_box():
    # a 40 x 10 x 2 box turned 30 deg about z and 20 deg about x: the aabb grows, the obb and
    # the hull stay 800 mm^3 (to 1e-9 relative)
    g = np.meshgrid([0, 40.0], [0, 10.0], [0, 2.0], indexing="ij")
    box = np.column_stack([a.ravel() for a in g])
    a, b = math.radians(30), math.radians(20)
    rz = np.array([[math.cos(a), -math.sin(a), 0], [math.sin(a), math.cos(a), 0], [0, 0, 1]])
    rx = np.array([[1, 0, 0], [0, math.cos(b), -math.sin(b)], [0, math.sin(b), math.cos(b)]])
    v = packing_volumes(box @ (rx @ rz).T)
    assert v.obb == pytest.approx(800.0, rel=1e-9) and v.hull == pytest.approx(800.0, rel=1e-9)
    assert v.aabb > 1.5 * 800.0
    assert v.obb_extents == pytest.approx((40.0, 10.0, 2.0), rel=1e-9)


def _write_results(out, symmetric=False):
    """A 2D plane-strain results folder: a structured triangle mesh of the section [0, L] x [0, H]
    (or its half [0, L/2] with symmetry x), rolled into the half cylinder in its last frame."""
    out.mkdir()
    length = L / 2 if symmetric else L
    nx = N // 2 if symmetric else N
    xs, zs = np.linspace(0, length, nx + 1), np.array([0.0, H])
    X, Z = np.meshgrid(xs, zs, indexing="ij")
    pts = np.column_stack([X.ravel(), Z.ravel(), np.zeros(X.size)])
    idx = np.arange(X.size).reshape(X.shape)
    tri = [(idx[i, 0], idx[i + 1, 0], idx[i + 1, 1]) for i in range(nx)]
    tri += [(idx[i, 0], idx[i + 1, 1], idx[i, 1]) for i in range(nx)]
    theta = math.pi * pts[:, 0] / L
    r = R + H / 2 - pts[:, 1]          # top face (z = H) inside, as grooves on top bend it
    rolled = np.column_stack([L / 2 - r * np.cos(theta), r * np.sin(theta), np.zeros(len(pts))])
    frames = []
    for k, (t, disp) in enumerate([(0.0, np.zeros_like(pts)), (300.0, 0.5 * (rolled - pts)), (600.0, rolled - pts)]):
        name = f"fields_{k:05d}.vtu"
        meshio.write(out / name, meshio.Mesh(pts, [("triangle", np.array(tri))], point_data={"displacement": disp}))
        frames.append(f'    <DataSet timestep="{t:.9g}" group="" part="0" file="{name}"/>')
    (out / "fields.pvd").write_text('<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1">\n'
                                    "  <Collection>\n" + "\n".join(frames) + "\n  </Collection>\n</VTKFile>\n")
    (out / "summary.json").write_text(json.dumps({"status": "ok", "dim": 2, "time_of_peak_s": 290.0}))
    design = Design(material=preset("pdms"), sheet=Sheet(Rectangle(L, W), H),
                    grooves=(GrooveGroup("parallel", "top", 1.0, 1.0, gap=1.5),), symmetry=Symmetry(x=symmetric))
    (out / "design.toml").write_text(dumps(design))


@pytest.mark.parametrize("symmetric", [False, True])
def test_results_folder_2d_section(tmp_path, symmetric):
    # the 2D section is extruded by W; a half model (symmetry x) is mirrored about x = L/2;
    # either way the analytic half cylinder of test_half_cylinder_saving comes back (1e-9)
    out = tmp_path / "res"
    _write_results(out, symmetric)
    res = pack_results(out)                                   # width, symmetry from design.toml
    assert res.flat.aabb == pytest.approx(L * W * H, rel=1e-9)
    assert res.morphed.aabb == pytest.approx(AABB_ROLLED, rel=1e-9)
    assert res.morphed.hull == pytest.approx(HULL_ROLLED, rel=1e-9)
    assert res.source["morphed_time_s"] == 600.0 and res.source["mirrored"]["x"] is symmetric
    assert res.source["width_mm"] == W
    # material volume: the rolled section's straight-sided cells cover N sin(pi/N)/pi of L x H
    ratio = N * math.sin(math.pi / N) / math.pi
    assert res.volume_ratio == pytest.approx(ratio, rel=1e-9)
    assert res.saving_equal_volume["aabb"] == pytest.approx(1 - L * W * H * ratio / AABB_ROLLED, rel=1e-9)
    peak = pack_results(out, frame="peak", width=W)          # nearest frame to 290 s is the 300 s one
    assert peak.source["morphed_frame"] == "fields_00001.vtu"
    assert 0 < peak.saving["aabb"] < res.saving["aabb"]
    # a time with its unit: the nearest frame (as analyze --time); outside the frames an error
    assert pack_results(out, frame="4 min", width=W).source["morphed_frame"] == "fields_00001.vtu"
    assert pack_results(out, frame="590s", width=W).source["morphed_time_s"] == 600.0
    with pytest.raises(GroovemorphError, match="frame '11 min': t = 660 s is outside the run's frames, t = 0 s to 600 s"):
        pack_results(out, frame="11 min", width=W)
    with pytest.raises(GroovemorphError, match="or a time with its unit"):
        pack_results(out, frame="middle", width=W)


def test_cli_pack(tmp_path, capsys):
    out = tmp_path / "res"
    _write_results(out)
    assert main(["pack", str(out), "--json", "--width", "5mm"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["saving_percent"]["aabb"] == pytest.approx(100 * (1 - L * W * H / AABB_ROLLED), rel=1e-9)
    assert main(["pack", str(out)]) == 0                      # width from design.toml
    text = capsys.readouterr().out
    assert f"{100 * (1 - L * W * H / AABB_ROLLED):.1f}%" in text
    assert main(["pack", str(tmp_path / "nothing")]) == 2
    assert "not a results folder" in capsys.readouterr().err


def test_results_folder_3d_quarter_model(tmp_path):
    # a 3D quarter model (symmetry x and y): mirrored about x = L/2 and y = W/2 it is the
    # full rolled plate again, so the analytic half-cylinder volumes hold (1e-9)
    out = tmp_path / "res3d"
    out.mkdir()
    g = np.meshgrid(np.linspace(0, L / 2, N // 2 + 1), [0.0, W / 2], [0.0, H], indexing="ij")
    pts = np.column_stack([a.ravel() for a in g])
    theta = math.pi * pts[:, 0] / L
    r = R + H / 2 - pts[:, 2]
    rolled = np.column_stack([L / 2 - r * np.cos(theta), pts[:, 1], r * np.sin(theta)])
    tets = np.array([[0, 1, 2, 4]])          # connectivity is not used by the packing measures
    for k, disp in enumerate([np.zeros_like(pts), rolled - pts]):
        meshio.write(out / f"fields_{k:05d}.vtu", meshio.Mesh(pts, [("tetra", tets)], point_data={"displacement": disp}))
    (out / "summary.json").write_text(json.dumps({"status": "ok", "dim": 3}))
    design = Design(material=preset("pdms"), sheet=Sheet(Rectangle(L, W), H),
                    grooves=(GrooveGroup("parallel", "top", 1.0, 1.0, gap=1.5),), symmetry=Symmetry(x=True, y=True))
    (out / "design.toml").write_text(dumps(design))
    res = pack_results(out)                                   # no .pvd: frames by file name
    assert res.source["mirrored"] == {"x": True, "y": True} and res.source["morphed_time_s"] is None
    assert res.flat.aabb == pytest.approx(L * W * H, rel=1e-9)
    assert res.morphed.aabb == pytest.approx(AABB_ROLLED, rel=1e-9)
    assert res.morphed.hull == pytest.approx(HULL_ROLLED, rel=1e-9)


def test_free_width_section_is_extruded_by_its_stretch(tmp_path):
    """A free-width 2D run's frames carry F33 (``width_stretch``): pack extrudes each point by
    W F33 and counts F33 in the material volume. A section swollen uniformly by lambda in
    plane and across the width: the box grows by lambda^3 = J, so the plain saving is
    1 - 1/lambda^3 and the equal-volume one 0 (1e-9); plane strain would have said lambda^2."""
    out = tmp_path / "res"
    _write_results(out)
    lam = 1.5
    frames = sorted(out.glob("fields_*.vtu"))
    for f in frames:
        m = meshio.read(f)
        pts = np.asarray(m.points)
        last = f == frames[-1]
        disp = (lam - 1.0) * pts if last else np.zeros_like(pts)
        stretch = np.full(len(pts), lam if last else 1.0)
        meshio.write(f, meshio.Mesh(pts, m.cells, point_data={"displacement": disp, "width_stretch": stretch}))
    res = pack_results(out)
    assert res.morphed.aabb == pytest.approx(lam ** 3 * L * W * H, rel=1e-9)
    assert res.volume_ratio == pytest.approx(lam ** 3, rel=1e-9)
    assert res.saving["aabb"] == pytest.approx(1 - lam ** -3, rel=1e-9)
    assert res.saving_equal_volume["aabb"] == pytest.approx(0.0, abs=1e-9)


def test_free_width_folder_without_the_stretch_is_refused(tmp_path):
    """A free-width run's frames made before 0.8.1 lack width_stretch: packing them as plane
    strain would be wrong by the width stretch, so it is one line saying so."""
    out = tmp_path / "res"
    _write_results(out)
    s = json.loads((out / "summary.json").read_text())
    (out / "summary.json").write_text(json.dumps({**s, "solver": {"discretization": {"width": "free"}}}))
    with pytest.raises(GroovemorphError, match="made before groovemorph 0.8.1"):
        pack_results(out)

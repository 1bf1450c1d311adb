"""``groovemorph analyze`` and the results reader on synthetic results folders (format of
docs/results.md) that this test writes itself, with exactly known shapes: a 2D strip bent into
circular arcs of known curvature over time, a 3D strip wrapped helically (known pitch and
loops), an annulus sector wrapped onto cones of known angle."""
import json
import math

import meshio
import numpy as np
import pytest

from _meshes import grid_tets
from groovemorph.analysis.results import open_results
from groovemorph.cli import main



def write_results(d, points, cell_type, cells, frames, *, dim, design, curvature=None):
    """frames: [(time, displacement (N, 3), extra point_data)]"""
    d.mkdir(parents=True, exist_ok=True)
    entries = []
    for n, (t, u, extra) in enumerate(frames):
        name = f"fields_{n:05d}.vtu"
        data = {"displacement": u, **extra}
        meshio.write(d / name, meshio.Mesh(points, [(cell_type, cells)], point_data=data))
        entries.append(f'    <DataSet timestep="{t!r}" part="0" file="{name}"/>')
    (d / "fields.pvd").write_text('<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1">\n'
                                  "  <Collection>\n" + "\n".join(entries) + "\n  </Collection>\n</VTKFile>\n")
    (d / "summary.json").write_text(json.dumps({"status": "ok", "error": None, "dim": dim, "version": "0.1.0"}))
    (d / "design.toml").write_text(design)
    if curvature is not None:
        rows = ["time_s,curvature_per_mm,curvature_fit_per_mm"] + [f"{t!r},{k!r},{k!r}" for t, k in curvature]
        (d / "curvature.csv").write_text("\n".join(rows) + "\n")


STRIP_TOML = """
[material]
name = "pdms"
[sheet]
outline = "rectangle"
length = "20 mm"
width = "5 mm"
thickness = "2 mm"
[[grooves]]
pattern = "parallel"
side = "top"
width = "1 mm"
gap = "1 mm"
depth = "1 mm"
angle = "{angle}"
"""

L2, T2 = 20.0, 2.0


def bend_section(pts, kappa):
    """Bottom line -> arc of curvature kappa about its middle, z along the inward normal."""
    x, z = pts[:, 0], pts[:, 1]
    if kappa == 0:
        return np.zeros((len(x), 3))
    phi = (x - L2 / 2) * kappa
    X = L2 / 2 + np.sin(phi) / kappa - z * np.sin(phi)
    Z = 2 * np.sin(phi / 2) ** 2 / kappa + z * np.cos(phi)     # stable for tiny kappa
    return np.column_stack([X - x, Z - z, np.zeros(len(x))])


def kappa_of(t):
    return 0.12 * math.sin(2 * math.pi * t / 150.0)   # rises, returns, reverses (Fig. 1D shape)


@pytest.fixture
def strip2d(tmp_path):
    nx, nz = 80, 4
    X, Z = np.meshgrid(np.linspace(0, L2, nx + 1), np.linspace(0, T2, nz + 1), indexing="ij")
    pts = np.column_stack([X.ravel(), Z.ravel(), np.zeros(X.size)])
    nid = lambda i, k: i * (nz + 1) + k  # noqa: E731
    tri = np.array([t for i in range(nx) for k in range(nz) for t in
                    ([nid(i, k), nid(i + 1, k), nid(i + 1, k + 1)], [nid(i, k), nid(i + 1, k + 1), nid(i, k + 1)])])
    times = [7.5 * n for n in range(21)]
    phi = 0.9 + 0.01 * pts[:, 1]
    frames = [(t, bend_section(pts, kappa_of(t)), {"polymer_fraction": phi}) for t in times]
    d = tmp_path / "strip2d"
    write_results(d, pts, "triangle", tri, frames, dim=2, design=STRIP_TOML.format(angle="90 deg"),
                  curvature=[(t, float(_paper_measure(pts, u).curvature)) for t, u, _ in frames])
    return d, times


def _paper_measure(pts, u):
    """The end-tangent measure of the bent bottom outline (z = 0, the 81 nodes by x): what
    the solver writes to curvature.csv for this frame."""
    from groovemorph.analysis.curvature import end_tangent_measure

    edge = np.flatnonzero(np.abs(pts[:, 1]) < 1e-12)
    edge = edge[np.argsort(pts[edge, 0])]
    return end_tangent_measure((pts[edge] + u[edge])[:, :2])


def test_results_reader(strip2d):
    d, times = strip2d
    res = open_results(d)
    assert res.dim == 2 and len(res.frames) == 21
    assert np.allclose(res.times, times)
    fr = res.frame(time=40.0)                       # nearest frame
    assert fr.time == 37.5 and fr.points.shape == (405, 3) and fr.cells["triangle"].shape == (640, 3)
    assert fr.displacement.shape == (405, 3)


def test_analyze_2d_strip(strip2d, capsys):
    # Reference: kappa(t) = 0.12 sin(2 pi t / 150) /mm imposed exactly (circular arcs), 81 evenly
    # spaced outline nodes: the mean curvature between the end lines and the circle fit within
    # 1e-9 /mm of kappa; the paper's angle over the length 0.95 of it (the 5 % windows' lines
    # are the tangents 2.5 % of the length in from each end), peak 0.114 at t = 37.5 s,
    # reversal -0.114 at 112.5 s; agreement with curvature.csv (the same measure of the exact
    # outline) 1e-9.
    d, times = strip2d
    assert main(["analyze", str(d)]) == 0
    text = capsys.readouterr().out
    assert "peak over the frames 0.114 1/mm at 37.5 s" in text
    rep = json.loads((d / "analysis.json").read_text())
    sc = rep["measures"]["strip_curvature"]
    assert np.allclose(sc["mean_curvature_per_mm"], [kappa_of(t) for t in times], atol=1e-9)
    assert np.allclose(sc["curvature_per_mm"], [0.95 * kappa_of(t) for t in times], atol=1e-9)
    assert np.allclose(sc["curvature_fit_per_mm"], [kappa_of(t) for t in times], atol=1e-9)
    assert sc["peak_curvature_per_mm"] == pytest.approx(0.114, abs=1e-9)
    assert sc["time_of_peak_s"] == 37.5          # the largest signed value, as summary.json's
    assert sc["min_curvature_per_mm"] == pytest.approx(-0.114, abs=1e-9) and sc["time_of_min_s"] == 112.5
    assert sc["max_abs_diff_vs_curvature_csv_per_mm"] < 1e-9
    assert sc["peak_curvature_csv_per_mm"] == pytest.approx(0.114, abs=1e-9) and sc["time_of_peak_csv_s"] == 37.5
    # Fig. 1E regions of a linear field phi = 0.9 + 0.01 z: top 0.92, bottom 0.90 (exact)
    rg = rep["measures"]["regions"]["polymer_fraction"]
    assert rg["top"][-1] == pytest.approx(0.92) and rg["bottom"][-1] == pytest.approx(0.90)
    assert rg["protrusion_centre"][-1] == pytest.approx(0.915)   # z = T - d/2 = 1.5 mm
    assert (d / "curvature_vs_time.png").stat().st_size > 1000
    assert (d / "regions_polymer_fraction.png").exists()
    assert "surface" not in rep["measures"] and "helix" not in rep["measures"]


def test_analyze_json_output(strip2d, capsys):
    d, _ = strip2d
    (d / "cone_height_vs_time.png").write_bytes(b"an earlier analysis's plot")
    assert main(["analyze", str(d), "--json", "--time", "0.5 min", "--no-plots"]) == 0
    rep = json.loads(capsys.readouterr().out)
    assert rep["selected_time_s"] == 30.0 and rep["dim"] == 2
    # no plot of an earlier analysis outlives this one (its files list only analysis.json)
    assert rep["files"] == ["analysis.json"] and not list(d.glob("*_vs_time.png"))


HELIX_TOML = STRIP_TOML.replace('length = "20 mm"', 'length = "40 mm"').replace('width = "5 mm"', 'width = "4 mm"') \
    .replace('thickness = "2 mm"', 'thickness = "1 mm"').replace('depth = "1 mm"', 'depth = "0.5 mm"')


def test_analyze_3d_helix_strip(tmp_path, capsys):
    # Strip 40 x 4 x 1 mm, grooves at beta = 60 deg, wrapped isometrically (bottom face) around a
    # cylinder of radius R(t) with generators along the grooves: exact helix, pitch
    # 2 pi R cot(beta), loops L sin(beta) / (2 pi R) (rel 1e-6, screw-motion argument, see
    # test_analysis_helix). The mid-surface at the base-layer middle z = (T - d)/2 = 0.25 mm lies
    # on the cylinder of radius R - 0.25: K = 0 (|mean| < 1e-4 /mm^2), H = -1/(2 (R - 0.25))
    # (normals to the concave top face) within 2 %.
    beta, Lh, W, T = math.radians(60), 40.0, 4.0, 1.0
    ijk, tets = grid_tets(40, 2, 4)
    pts = ijk * np.array([Lh / 40, W / 2, T / 4])

    def wrap(R):
        if R is None:
            return np.zeros_like(pts)
        a = pts[:, 0] * math.cos(beta) + pts[:, 1] * math.sin(beta)
        b = -pts[:, 0] * math.sin(beta) + pts[:, 1] * math.cos(beta)
        rho = R - pts[:, 2]
        return np.column_stack([rho * np.cos(b / R), rho * np.sin(b / R), a]) - pts

    radii = {0.0: None, 50.0: 16.0, 100.0: 8.0}
    d = tmp_path / "helix"
    write_results(d, pts, "tetra", tets, [(t, wrap(R), {}) for t, R in radii.items()], dim=3,
                  design=HELIX_TOML.format(angle="60 deg"))
    assert main(["analyze", str(d)]) == 0
    out = capsys.readouterr().out
    assert "helix at t = 100 s" in out
    rep = json.loads((d / "analysis.json").read_text())
    hx = rep["measures"]["helix"]
    assert hx["fit"]["pitch"] == pytest.approx(2 * math.pi * 8 / math.tan(beta), rel=1e-6)
    assert hx["fit"]["loops"] == pytest.approx(Lh * math.sin(beta) / (2 * math.pi * 8), rel=1e-6)
    assert hx["eq1"]["gamma_bar_rad"] == pytest.approx(math.pi / 2 - beta)
    # the screw measure (analysis.screw) of the same helically symmetric strip: same pitch and
    # loops to 5e-4 (its sections interpolate the wrap linearly inside 1 mm tetrahedra: 1.6e-4)
    assert hx["screw"]["pitch"] == pytest.approx(2 * math.pi * 8 / math.tan(beta), rel=5e-4)
    assert hx["screw"]["loops"] == pytest.approx(Lh * math.sin(beta) / (2 * math.pi * 8), rel=5e-4)
    assert hx["series"]["pitch_mm"][0] is None                 # flat at t = 0: no helix
    assert hx["series"]["pitch_mm"][1] == pytest.approx(2 * math.pi * 16 / math.tan(beta), rel=1e-6)
    sf = rep["measures"]["surface"]
    assert sf["z_mid_mm"] == pytest.approx(0.25)
    assert abs(sf["gaussian_curvature_per_mm2"]["mean"]) < 1e-4
    assert sf["mean_curvature_per_mm"]["mean"] == pytest.approx(-1 / (2 * 7.75), rel=0.02)
    assert (d / "analysis_surface.vtu").exists() and (d / "helix_pitch_vs_time.png").exists()
    assert "strip_curvature" not in rep["measures"]
    # --time picks the frame of the single-frame measures
    assert main(["analyze", str(d), "--time", "50 s", "--no-plots"]) == 0
    assert main(["analyze", str(d), "--time", "50", "--no-plots"]) == 2   # a time needs its unit
    rep = json.loads((d / "analysis.json").read_text())
    assert rep["measures"]["helix"]["fit"]["pitch"] == pytest.approx(2 * math.pi * 16 / math.tan(beta), rel=1e-6)


CONE_TOML = """
[material]
name = "pdms"
[sheet]
outline = "annulus_sector"
inner_radius = "10 mm"
outer_radius = "25 mm"
angle = "90 deg"
thickness = "1 mm"
[[grooves]]
pattern = "radial"
side = "top"
width = "1 mm"
depth = "0.5 mm"
angular_period = "10 deg"
"""


def test_analyze_annulus_sector_cone(tmp_path, capsys):
    # Sector s in [10, 25] mm over 90 deg wrapped isometrically (bottom face) onto a cone of
    # angle alpha(t); thickness along the cone normal. Eq. 6: heights at the centre and the edge
    # (s2 - s1) sin(alpha) = 15 sin(alpha) (rel 1e-9); fitted cone angle alpha (1e-9); K ~ 0.
    ta = math.pi / 2
    ijk, tets = grid_tets(6, 12, 2)
    s = 10 + 15 * ijk[:, 0] / 6
    th = ta * ijk[:, 1] / 12
    z = ijk[:, 2] / 2.0
    psi = math.pi / 2 - ta / 2 + th
    pts = np.column_stack([s * np.cos(psi), s * np.sin(psi), z])

    def wrap(alpha):
        phi = (th - ta / 2) / math.cos(alpha)
        P = np.column_stack([s * math.cos(alpha) * np.sin(phi), s * math.cos(alpha) * np.cos(phi), s * math.sin(alpha)])
        n = np.column_stack([-math.sin(alpha) * np.sin(phi), -math.sin(alpha) * np.cos(phi),
                             np.full(len(s), math.cos(alpha))])
        return P + z[:, None] * n - pts

    alphas = {0.0: 0.0, 50.0: 0.15, 100.0: 0.3}
    d = tmp_path / "cone"
    write_results(d, pts, "tetra", tets, [(t, wrap(a), {}) for t, a in alphas.items()], dim=3, design=CONE_TOML)
    assert main(["analyze", str(d)]) == 0
    assert "cone at t = 100 s" in capsys.readouterr().out
    rep = json.loads((d / "analysis.json").read_text())
    cn = rep["measures"]["cone"]
    assert cn["measures"]["height_centre"] == pytest.approx(15 * math.sin(0.3), rel=1e-9)
    assert cn["measures"]["height_edge"] == pytest.approx(15 * math.sin(0.3), rel=1e-9)
    assert cn["measures"]["cone"]["alpha"] == pytest.approx(0.3, rel=1e-9)
    assert np.allclose(cn["series"]["height_centre_mm"], [15 * math.sin(a) for a in alphas.values()], atol=1e-9)
    assert abs(rep["measures"]["surface"]["gaussian_curvature_per_mm2"]["mean"]) < 1e-4
    assert (d / "cone_height_vs_time.png").exists()


def test_analyze_errors_are_one_line(tmp_path, capsys):
    assert main(["analyze", str(tmp_path / "nope")]) == 2
    assert "error:" in capsys.readouterr().err
    (tmp_path / "empty").mkdir()
    assert main(["analyze", str(tmp_path / "empty")]) == 2
    assert "no frames" in capsys.readouterr().err
    (tmp_path / "bad").mkdir()
    (tmp_path / "bad" / "fields.pvd").write_text('<VTKFile><Collection><DataSet timestep="0" file="x.vtu"/>'
                                                 "</Collection></VTKFile>")
    assert main(["analyze", str(tmp_path / "bad")]) == 2
    assert "missing frame" in capsys.readouterr().err


def test_analyze_disk_swelling(tmp_path, capsys):
    # Fig. 2A disk (PDMS, H = 0.9 mm, a 24-gon outline of radius 9 mm), uniform swelling
    # lambda(t) = 1 + 0.2 t / 810: R/R0 = lambda (exact, shape-independent, so a square mesh
    # centred on the axis serves); tau = H^2 / D = 405 s (Eq. 7), t/tau = 0, 1, 2.
    ijk, tets = grid_tets(6, 6, 1)
    pts = ijk * np.array([3.0, 3.0, 0.9]) - np.array([9.0, 9.0, 0.0])
    ring = ", ".join(f"[{9 * math.cos(a)!r}, {9 * math.sin(a)!r}]" for a in np.linspace(0, 2 * math.pi, 24, endpoint=False))
    toml = f'[material]\nname = "pdms"\n[sheet]\noutline = "polygon"\nthickness = "0.9 mm"\npoints = [{ring}]\n'
    times = [0.0, 405.0, 810.0]
    d = tmp_path / "disk"
    write_results(d, pts, "tetra", tets, [(t, 0.2 * t / 810 * pts, {}) for t in times], dim=3, design=toml)
    assert main(["analyze", str(d)]) == 0
    assert "tau = H^2/D = 405 s" in capsys.readouterr().out
    dk = json.loads((d / "analysis.json").read_text())["measures"]["disk_swelling"]
    assert dk["tau_s"] == pytest.approx(405.0, rel=1e-12)
    assert np.allclose(dk["t_over_tau"], [0, 1, 2]) and np.allclose(dk["R_over_R0"], [1.0, 1.1, 1.2], rtol=1e-12)
    assert (d / "disk_swelling.png").exists()


def test_analyze_a_read_only_folder_prints_its_report(strip2d, capsys, monkeypatch):
    # a results folder on a read-only mount: the analysis is printed (the same peak as from a
    # writable one) and says nothing was written (it failed on deleting the old plots)
    import pathlib

    d, _ = strip2d

    def read_only(self, *args, **kwargs):
        raise OSError(30, "Read-only file system", str(self))

    monkeypatch.setattr(pathlib.Path, "unlink", read_only)
    monkeypatch.setattr(pathlib.Path, "write_text", read_only)
    assert main(["analyze", str(d), "--json"]) == 0
    rep = json.loads(capsys.readouterr().out)
    assert rep["files"] == [] and any("nothing written" in n for n in rep["notes"])
    assert rep["measures"]["strip_curvature"]["peak_curvature_per_mm"] == pytest.approx(0.114, abs=1e-9)


def test_a_3d_surface_file_that_does_not_fit_is_noted_and_analysed_once(tmp_path, capsys, monkeypatch):
    # a full disk at the mid-surface file: the report keeps its K/H measures, says which file
    # could not be written and that nothing was written, and the analysis runs once (it ran a
    # second time without the file before)
    import meshio

    import groovemorph.analysis.report as report

    ijk, tets = grid_tets(4, 2, 1)
    pts = ijk * np.array([2.0, 2.0, 1.0])
    toml = '[material]\nname = "pdms"\n[sheet]\noutline = "rectangle"\nlength = "8 mm"\nwidth = "4 mm"\nthickness = "1 mm"\n'
    d = tmp_path / "slab"
    write_results(d, pts, "tetra", tets, [(t, 0.01 * t * pts, {}) for t in (0.0, 10.0)], dim=3, design=toml)
    real_write, calls = meshio.write, []

    def full_disk(path, *args, **kwargs):
        if str(path).endswith("analysis_surface.vtu"):
            raise OSError(28, "No space left on device")
        return real_write(path, *args, **kwargs)

    real_block = report._surface_block
    monkeypatch.setattr(meshio, "write", full_disk)
    monkeypatch.setattr(report, "_surface_block", lambda *a: calls.append(1) or real_block(*a))
    assert main(["analyze", str(d), "--json", "--no-plots"]) == 0
    rep = json.loads(capsys.readouterr().out)
    assert len(calls) == 1
    assert rep["measures"]["surface"]["file_error"] == "analysis_surface.vtu: No space left on device"
    assert abs(rep["measures"]["surface"]["gaussian_curvature_per_mm2"]["mean"]) < 1e-9   # a uniformly stretched slab is flat
    assert any("mid-surface file could not be written" in n for n in rep["notes"])
    assert any("nothing written" in n for n in rep["notes"]) and rep["files"] == []
    assert not (d / "analysis_surface.vtu").exists() and not (d / "analysis.json").exists()


def test_frames_and_snapshots_refuse_times_and_fields_they_do_not_have(strip2d, tmp_path):
    # reference: the fixture's frames, t = 0 to 150 s every 7.5 s, with polymer_fraction and
    # displacement: a time outside them, an index past them, an unknown field and a folder that
    # is none are one-line ResultsErrors (they clamped silently, or were IndexError / KeyError /
    # FileNotFoundError); a time between frames draws the nearest and says so
    from groovemorph.analysis.results import ResultsError
    from groovemorph.viz.snapshots import snapshot_sheet

    d, _ = strip2d
    res = open_results(d)
    with pytest.raises(ResultsError, match=r"t = 1e\+06 s is outside the run's frames, t = 0 s to 150 s"):
        res.frame(time=1e6)
    with pytest.raises(ResultsError, match=r"frame 100: the folder has 21 frames \(0 to 20\)"):
        res.frame(100)
    with pytest.raises(ResultsError, match="a number of seconds"):
        res.frame(time="10 s")
    assert res.frame(-1).time == 150.0
    with pytest.raises(ResultsError, match="outside the run's frames"):
        snapshot_sheet(d, times=[500.0])
    with pytest.raises(ResultsError, match=r"snapshot field 'phi' is not in the frames: .*polymer_fraction"):
        snapshot_sheet(d, field="phi")
    with pytest.raises(ResultsError, match="not a results folder"):
        snapshot_sheet(tmp_path / "nodir")
    fig = snapshot_sheet(d, times=[40.0, 75.0])
    titles = [ax.get_title() for ax in fig.axes if ax.get_title()]
    assert titles[:2] == ["t = 37.5 s (the frame nearest 40 s)", "t = 75.0 s"]


def test_analyze_says_which_helix_measure_to_read():
    """Below a full turn the centre-line fit and the screw motion can disagree (a user's 45 deg
    strip: fit radius 46.9 mm, pitch 865 mm, 0.028 loops; screw 2.99 mm, 94 mm, 0.31 loops):
    analyze then says to read the screw (docs/results.md); over a turn, or when the two agree
    within 20 %, it adds nothing."""
    from groovemorph.cli.analyze import _which_helix

    screw = {"radius": 2.99, "pitch": 94.0, "loops": 0.31}
    hint = _which_helix({"radius": 46.9, "pitch": 865.0, "loops": 0.028}, screw)
    assert hint and "read the screw" in hint and "0.028 loops" in hint
    assert _which_helix({"radius": 46.9, "pitch": 865.0, "loops": 1.5}, screw) is None
    assert _which_helix({"radius": 3.1, "pitch": 90.0, "loops": 0.3}, screw) is None

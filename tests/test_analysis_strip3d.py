"""``groovemorph analyze`` on 3D strips: the curvature series is the solver's own measure
(curvature.csv, solve/measure.py): the flat face's edge y = min seen from the side, P2 sampled
densely, mirrored for half/quarter models. Until 0.6.2 (fixed in 0.6.3) analyze measured the x-binned mean of
the whole face projected on its least-squares plane, which on an unstructured (here: jittered)
mesh is the face itself while the strip is nearly flat: -0.009 1/mm on a flat frame 0 with a
sign set by round-off. Also: ``--time`` reports every per-frame quantity at the selected frame
and refuses times outside the run."""
import dataclasses
import json
import math

import numpy as np
import pytest

from _meshes import grid_tets
from test_analysis_cli import STRIP_TOML, write_results
from groovemorph.cli import main

L, W, T = 20.0, 5.0, 2.0
TIMES = (0.0, 50.0, 100.0)
KAPPAS = (0.0, 1e-3, 0.02)     # flat, nearly flat (the failing case), clearly bent [1/mm]


def jittered_box(nx=40, ny=5, nz=2, seed=3):
    """Box [0,L]x[0,W]x[0,T] of Kuhn tetrahedra with its nodes moved by up to 0.2 cells in x
    and y (not off the faces): bin means of the face scatter across the width as on an
    unstructured mesh."""
    ijk, tets = grid_tets(nx, ny, nz)
    rng = np.random.default_rng(seed)
    h = np.array([L / nx, W / ny, T / nz])
    jit = rng.uniform(-0.2, 0.2, (len(ijk), 3)) * h
    jit[:, 2] = 0.0
    jit[(ijk[:, 0] == 0) | (ijk[:, 0] == nx), 0] = 0.0
    jit[(ijk[:, 1] == 0) | (ijk[:, 1] == ny), 1] = 0.0
    return ijk * h + jit, tets


def bend(pts, kappa):
    """Bend about the y axis: the bottom face z = 0 onto a circle of curvature kappa about
    x = L/2 (ends rise: the grooved top face concave, kappa > 0), z along the inward normal."""
    if kappa == 0:
        return np.zeros_like(pts)
    x, z = pts[:, 0], pts[:, 2]
    phi = (x - L / 2) * kappa
    X = L / 2 + np.sin(phi) / kappa - z * np.sin(phi)
    Z = 2 * np.sin(phi / 2) ** 2 / kappa + z * np.cos(phi)
    return np.column_stack([X - x, np.zeros(len(x)), Z - z])


def paper_measure(pts, kappa):
    """The end-tangent measure (the paper's angle over the length, analysis.curvature) of the
    exactly bent measurement line, the bottom face's edge y = 0, z = 0: what the solver writes
    to curvature.csv for these frames (on an arc 0.95 kappa)."""
    from groovemorph.analysis.curvature import end_tangent_measure

    u = bend(pts, kappa)
    edge = np.flatnonzero((np.abs(pts[:, 1]) < 1e-12) & (np.abs(pts[:, 2]) < 1e-12))
    edge = edge[np.argsort(pts[edge, 0])]
    return end_tangent_measure((pts[edge] + u[edge])[:, [0, 2]])


def measured_kappas(pts):
    return tuple(float(paper_measure(pts, k).curvature) for k in KAPPAS)


def write_folder(d, pts, tets, csv_kappas):
    frames = [(t, bend(pts, k), {"polymer_fraction": np.full(len(pts), 0.9 + 0.01 * n)})
              for n, (t, k) in enumerate(zip(TIMES, KAPPAS))]
    write_results(d, pts, "tetra", tets, frames, dim=3, design=STRIP_TOML.format(angle="90 deg"),
                  curvature=list(zip(TIMES, csv_kappas)))


@pytest.fixture
def strip3d(tmp_path):
    pts, tets = jittered_box()
    d = tmp_path / "strip3d"
    write_folder(d, pts, tets, measured_kappas(pts))
    return d, pts, tets


def test_3d_strip_series_is_the_solvers_measure(strip3d, capsys):
    # The measured line (bottom face, y = 0) lies exactly on circles of curvature 0, 1e-3 and
    # 0.02 1/mm; the mean curvature between the end lines and the circle fit are exact for a
    # circular arc (vertex polyline here: linear cells) up to the O(a^4) arc correction of the
    # end-tangent length (3.4e-8 relative at a = 0.4 rad): rel 1e-7; the paper's angle over
    # the length is 0.95 of it on an arc (the same measure of the exact line, rel 1e-7); the
    # flat frame 0 reads 0 with bending angle 0.
    # (The measure before 0.6.2: -0.00027 1/mm on all three frames.)
    d, pts, _ = strip3d
    assert main(["analyze", str(d), "--no-plots"]) == 0
    text = capsys.readouterr().out
    sc = json.loads((d / "analysis.json").read_text())["measures"]["strip_curvature"]
    assert sc["curvature_per_mm"][0] == 0.0 and sc["bending_angle_rad"][0] == 0.0
    assert np.allclose(sc["mean_curvature_per_mm"], KAPPAS, rtol=1e-7, atol=1e-15)
    assert np.allclose(sc["curvature_per_mm"], measured_kappas(pts), rtol=1e-7, atol=1e-15)
    assert np.allclose(sc["curvature_fit_per_mm"], KAPPAS, rtol=1e-7, atol=1e-15)
    m = paper_measure(pts, 0.02)
    assert 0.9 < m.window_distance / m.length < 1.0 and m.length == pytest.approx(L, rel=1e-7)   # the arc keeps its length
    assert sc["bending_angle_rad"][2] == pytest.approx(0.02 * m.window_distance, rel=1e-7)
    assert sc["peak_curvature_per_mm"] == pytest.approx(0.02 * 0.95, rel=1e-7)
    assert sc["time_of_peak_s"] == 100.0
    assert sc["agrees_with_curvature_csv"] and sc["frames_compared_with_curvature_csv"] == 3
    assert sc["max_abs_diff_vs_curvature_csv_per_mm"] < sc["curvature_csv_tolerance_per_mm"]
    assert "vs curvature.csv: agrees" in text and "WARNING" not in text


def test_disagreement_with_curvature_csv_is_a_warning(tmp_path, capsys):
    # curvature.csv off by 1e-5 1/mm at t = 50 s (10^4 times the tolerance): a visible warning
    # line in the text, agrees_with_curvature_csv false in the JSON, and a stderr line with --json.
    pts, tets = jittered_box()
    d = tmp_path / "off"
    k = measured_kappas(pts)
    write_folder(d, pts, tets, (k[0], k[1] + 1e-5, k[2]))
    assert main(["analyze", str(d), "--no-plots"]) == 0
    text = capsys.readouterr().out
    assert "vs curvature.csv: DISAGREES" in text
    assert "  WARNING: analyze's curvature differs from curvature.csv" in text and "1e-05 1/mm" in text
    assert main(["analyze", str(d), "--no-plots", "--json"]) == 0
    cap = capsys.readouterr()
    sc = json.loads(cap.out)["measures"]["strip_curvature"]
    assert sc["agrees_with_curvature_csv"] is False
    assert sc["max_abs_diff_vs_curvature_csv_per_mm"] == pytest.approx(1e-5, rel=1e-6)
    assert "warning: analyze's curvature differs" in cap.err


def test_time_selects_the_frame_of_every_per_frame_quantity(strip3d, capsys):
    # frames at 0, 50, 100 s with polymer fraction 0.90, 0.91, 0.92: '0.7 min' = 42 s picks the
    # nearest frame, 50 s, says so, and reports the curvature and the regions there
    d, pts, _ = strip3d
    assert main(["analyze", str(d), "--no-plots", "--time", "0.7 min"]) == 0
    text = capsys.readouterr().out
    assert "selected frame: t = 50 s (frame 1); no frame at t = 42 s: the nearest one, t = 50 s" in text
    assert f"at t = 50 s {paper_measure(pts, 1e-3).curvature:.4g} 1/mm" in text
    assert "polymer fraction at t = 50 s: top 0.91, bottom 0.91" in text
    assert "mid-surface (z = 0.5 mm) at t = 50 s" in text and "last frame" not in text
    rep = json.loads((d / "analysis.json").read_text())
    assert rep["selected_frame"] == 1 and rep["selected_time_s"] == 50.0 and rep["requested_time_s"] == 42.0
    assert main(["analyze", str(d), "--no-plots", "--time", "100 s"]) == 0
    text = capsys.readouterr().out
    assert "selected frame: t = 100 s (frame 2)" in text and "nearest" not in text
    assert "polymer fraction at t = 100 s: top 0.92" in text


@pytest.mark.parametrize("value", ["9999 s", "-5 s", "100.5 s"])
def test_time_outside_the_run_is_an_error(strip3d, capsys, value):
    d, _, _ = strip3d
    assert main(["analyze", str(d), "--no-plots", f"--time={value}"]) == 2
    err = capsys.readouterr().err
    assert "outside the run's frames, t = 0 s to 100 s" in err and len(err.strip().splitlines()) == 1


def test_quarter_model_3d_run_analyzes_like_the_solver(tmp_path, capsys):
    """A coarse quarter model (symmetry x and y: grooves across the strip) of the Movie S2
    strip, 3D P2, 4 s of swelling, ~20 s: analyze's series (P2 sampled densely along the edge
    y = min of the bottom face, mirrored at x = L/2) is 0 at t = 0 and reproduces
    curvature.csv within its 9-digit rounding (tolerance 1e-9 + 1e-8 |kappa| 1/mm; measured
    ~5e-13), on a signal that grows to ~3e-4 1/mm."""
    from groovemorph.design import load
    from groovemorph.design.model import Protocol, Stage, Symmetry
    from groovemorph.examples import example_path
    from groovemorph.solve.simulate import SolverSettings, simulate

    d = load(example_path("movie_s2_strip"))
    d = dataclasses.replace(d, protocol=Protocol((Stage("swell", 4.0),)), symmetry=Symmetry(x=True, y=True),
                            mesh=dataclasses.replace(d.mesh, corner_radius=0.0))
    r = simulate(d, SolverSettings(dim=3, size=2.0, frames=4), out=tmp_path / "q")
    assert r.ok
    capsys.readouterr()
    assert main(["analyze", str(tmp_path / "q"), "--json", "--no-plots"]) == 0
    sc = json.loads(capsys.readouterr().out)["measures"]["strip_curvature"]
    assert "P2 sampled densely" in sc["outline"] and "mirrored" in sc["outline"]
    assert sc["curvature_per_mm"][0] == 0.0 and sc["bending_angle_rad"][0] == 0.0
    assert len(sc["time_s"]) >= 3 and all(k > 0 for k in sc["curvature_per_mm"][1:])
    assert sc["final_curvature_per_mm"] == pytest.approx(r.summary["final_curvature_per_mm"], rel=1e-8)
    assert sc["agrees_with_curvature_csv"] and sc["max_abs_diff_vs_curvature_csv_per_mm"] < 1e-9
    assert math.isclose(sc["time_s"][-1], 4.0)


def test_results_of_the_old_measure_are_cross_checked_in_it(tmp_path, capsys):
    """A results folder written by 0.4-0.7 (summary's curvature_measure 3): its curvature.csv
    holds the mean curvature between the end lines (on these exact arcs KAPPAS itself), which
    analyze compares with its own mean curvature (agrees to the csv tolerance) and says so,
    instead of reporting a 5 % disagreement; its own curvature is 0.8's (0.95 of the arcs')."""
    pts, tets = jittered_box()
    d = tmp_path / "old"
    write_folder(d, pts, tets, KAPPAS)
    summary = json.loads((d / "summary.json").read_text())
    (d / "summary.json").write_text(json.dumps({**summary, "solver": {"curvature_measure": 3}}))
    assert main(["analyze", str(d), "--no-plots", "--json"]) == 0
    rep = json.loads(capsys.readouterr().out)
    sc = rep["measures"]["strip_curvature"]
    assert sc["agrees_with_curvature_csv"] and sc["curvature_csv_measure"] == 3
    assert any("curvature measure 3" in n for n in rep["notes"])
    assert sc["peak_curvature_csv_per_mm"] == pytest.approx(0.02, rel=1e-12)
    assert sc["peak_curvature_per_mm"] == pytest.approx(0.95 * 0.02, rel=1e-7)


def test_3d_snapshots(strip3d, tmp_path):
    """snapshots.png of a 3D results folder (since 0.8): one 3D panel per default frame (this
    folder's summary names no peak: the end, 100 s), the deformed boundary's triangles (those
    of one tetrahedron only: 2 (nx ny + ny nz + nx nz) x 2 on this structured box) coloured by
    the polymer fraction; seen as a quarter model, the boundary is mirrored about both
    symmetry planes without its cut faces there: 4 x (the faces off those planes)."""
    from groovemorph.viz.snapshots import _boundary_faces, snapshot_sheet

    d, pts, tets = strip3d
    faces = _boundary_faces(np.asarray(tets)[:, :4])
    assert len(faces) == 2 * 2 * (40 * 5 + 5 * 2 + 40 * 2)
    fig = snapshot_sheet(d, path=tmp_path / "s.png")
    axes3d = [a for a in fig.axes if a.name == "3d"]
    assert len(axes3d) == 1 and (tmp_path / "s.png").stat().st_size > 10_000
    assert axes3d[0].get_title() == "t = 100.0 s (end)"
    assert len(axes3d[0].collections[0].get_facecolors()) == len(faces)
    summary = json.loads((d / "summary.json").read_text())
    (d / "summary.json").write_text(json.dumps({**summary, "design": {"symmetry": {"x": True, "y": True}}}))
    fig = snapshot_sheet(d)
    cut = sum(np.all(np.abs(pts[faces][:, :, axis] - pts[:, axis].max()) < 1e-9, axis=1) for axis in (0, 1))
    drawn = [a for a in fig.axes if a.name == "3d"][0].collections[0]
    assert cut.sum() > 0 and len(drawn.get_facecolors()) == 4 * (len(faces) - int(cut.sum()))


def test_3d_snapshots_side_by_side(strip3d):
    """Two chosen frames make two 3D panels side by side, not overlapping (a loop variable once
    reused the panel count, so the second panel took the middle third of a two-panel figure)."""
    from groovemorph.viz.snapshots import snapshot_sheet

    d, _, _ = strip3d
    fig = snapshot_sheet(d, times=[0.0, 100.0])
    a, b = [ax.get_position() for ax in fig.axes if ax.name == "3d"]
    assert a.x1 <= b.x0 + 1e-9

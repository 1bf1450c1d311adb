"""fit swelling: too few points is an error (not the start value shown as a fit); one progress
line per disk simulation on stderr unless --quiet."""
import json
from types import SimpleNamespace

import numpy as np
import pytest

import groovemorph.calibrate.swelling as sw
from groovemorph.cli import main

ARGS = ["--material", "pdms", "--thickness", "1mm"]


def _csv(tmp_path, rows):
    p = tmp_path / "d.csv"
    p.write_text("time_s,radius_ratio\n" + "\n".join(f"{t},{r}" for t, r in rows))
    return str(p)


@pytest.mark.parametrize("rows, extra, msg", [
    ([(0, 1)], [], "0 measurement(s) at t > 0; fitting D needs at least 1"),
    ([(0, 1), (60, 1.1)], ["--fit-td"], "1 measurement(s) at t > 0; fitting D and t_d needs at least 2"),
    ([(-5, 1), (60, 1.1)], [], "negative times"),
])
def test_too_few_points_refused(tmp_path, capsys, monkeypatch, rows, extra, msg):
    monkeypatch.setattr(sw, "disk_swelling", lambda *a, **k: pytest.fail("no simulation may run"))
    assert main(["fit", "swelling", _csv(tmp_path, rows), *ARGS, *extra]) == 2
    assert msg in capsys.readouterr().err


def _fake_disk(material, radius, thickness, end, **kw):
    # a quick stand-in for the disk simulation: R/R0 = 1 + 0.2 (1 - exp(-t D / H^2))
    t = np.linspace(0.0, end, 200)
    return SimpleNamespace(times=t, radius_ratio=1 + 0.2 * (1 - np.exp(-t * material.diffusivity / thickness ** 2)))


@pytest.fixture
def data(tmp_path, monkeypatch):
    monkeypatch.setattr(sw, "disk_swelling", _fake_disk)
    t = np.linspace(60, 600, 5)
    return _csv(tmp_path, zip(t, 1 + 0.2 * (1 - np.exp(-t * 3e-3 / 1.0))))   # true D = 3e-3 mm^2/s


def test_progress_line_per_evaluation(data, capsys):
    assert main(["fit", "swelling", data, *ARGS, "--json"]) == 0
    cap = capsys.readouterr()
    out = json.loads(cap.out)                            # stdout stays valid JSON
    assert out["diffusivity_m2_per_s"] == pytest.approx(3e-9, rel=1e-3)
    assert "each evaluation runs one disk simulation" in cap.err
    assert cap.err.count("  evaluation ") == out["evaluations"] > 1


def test_quiet_has_no_progress(data, capsys):
    assert main(["fit", "swelling", data, *ARGS, "--quiet"]) == 0
    cap = capsys.readouterr()
    assert cap.err == "" and "D = 3e-09 m^2/s" in cap.out


def test_the_fitted_material_file_says_what_made_it_and_keeps_d_exactly(data, tmp_path, capsys):
    # reference: the fit's own D (exact equality after the file is read back) and the command's
    # inputs in the file's comments (it kept D to 12 digits and said nothing of its origin)
    from groovemorph import __version__, materials

    out = tmp_path / "fitted.toml"
    assert main(["fit", "swelling", data, *ARGS, "--json", "--material-out", str(out)]) == 0
    fitted = json.loads(capsys.readouterr().out)["diffusivity_m2_per_s"]
    text = out.read_text()
    assert text.startswith(f"# fitted by groovemorph {__version__} ") and f"fit swelling {data}" in text
    assert "--thickness 1 mm --radius" in text and "rms misfit" in text
    assert materials.load(out).diffusivity * 1e-6 == pytest.approx(fitted, rel=1e-15)

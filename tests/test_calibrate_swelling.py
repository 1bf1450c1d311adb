"""fit swelling: synthetic R/R0(t) made by our own disk simulation with a known D is recovered."""
import numpy as np
import pytest

from groovemorph.calibrate.swelling import fit_swelling
from groovemorph.cli import main
from groovemorph.materials import PRESETS
from groovemorph.solve.disk import disk_swelling

H, R, SIZE, EDGE = 0.9, 3.0, 0.45, 0.15


@pytest.fixture(scope="module")
def synthetic(tmp_path_factory):
    true = PRESETS["pdms"]  # D = 2e-3 mm^2/s
    r = disk_swelling(true, R, H, 600.0, size=SIZE, edge_size=EDGE)
    t = np.linspace(30.0, 600.0, 12)
    ratio = np.interp(t, r.times, r.radius_ratio) * (1 + 1e-4 * np.sin(np.arange(12)))  # slight "noise"
    path = tmp_path_factory.mktemp("sw") / "disk.csv"
    path.write_text("time_s,radius_ratio\n" + "\n".join(f"{a},{b}" for a, b in zip(t, ratio)))
    return t, ratio, path


@pytest.mark.slow
def test_fit_recovers_diffusivity(synthetic):
    """Reference: the D that made the data (2e-3 mm^2/s); tolerance 5 % from a 50 % wrong start."""
    t, ratio, _ = synthetic
    start = PRESETS["pdms"].replace(diffusivity=3e-3)
    fit = fit_swelling(t, ratio, start, H, R, size=SIZE, edge_size=EDGE)
    assert fit.diffusivity == pytest.approx(2e-3, rel=0.05)
    assert fit.rms < 1e-3


def test_cli_fit_swelling_bad_csv(tmp_path, capsys):
    bad = tmp_path / "bad.csv"
    bad.write_text("t,r\n1,2\n")
    assert main(["fit", "swelling", str(bad), "--material", "pdms", "--thickness", "0.9mm"]) == 2
    assert "needs columns time_s" in capsys.readouterr().err

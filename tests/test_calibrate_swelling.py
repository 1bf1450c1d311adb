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


def test_an_interrupted_or_failing_fit_says_how_far_it_got(monkeypatch):
    # a stand-in for the disk runs (R/R0 = 1 + sqrt(D t)/10, no finite elements): interrupted at
    # the third evaluation the fit names the best of the first two; a failing run names its
    # evaluation and parameters
    from types import SimpleNamespace

    import groovemorph.calibrate.swelling as cs
    from groovemorph.calibrate.swelling import fit_swelling
    from groovemorph.errors import GroovemorphError
    from groovemorph.materials import preset

    times = np.linspace(0.0, 600.0, 13)
    calls = []

    def fake(material, radius, thickness, end, size=None, edge_size=None):
        calls.append(material.diffusivity)
        if len(calls) == 3:
            raise KeyboardInterrupt
        return SimpleNamespace(times=times, radius_ratio=1 + np.sqrt(material.diffusivity * times) / 10)

    monkeypatch.setattr(cs, "disk_swelling", fake)
    data = 1 + np.sqrt(1.5e-3 * times) / 10
    with pytest.raises(KeyboardInterrupt, match="after 3 evaluations; the best so far: D = "):
        fit_swelling(times, data, preset("pdms"), 0.9, 5.0)

    def failing(*args, **kwargs):
        raise GroovemorphError("solver gave up at t = 0.558 s")

    monkeypatch.setattr(cs, "disk_swelling", failing)
    with pytest.raises(GroovemorphError, match=r"evaluation 1 \(D = 2e-09 m\^2/s\): solver gave up"):
        fit_swelling(times, data, preset("pdms"), 0.9, 5.0)

"""A verification run finished in the results folder is reused when the design and the
solver settings are the same (a design loop interrupted after hours of 3D resumes), and
recomputed when anything that changes the numbers differs. Reference: the reused run gives
the same measurement without simulating (the frames' analysis bit for bit; the per-step
curvature to the 9 digits of curvature.csv)."""
import dataclasses

import pytest

from _interrupt import interrupting_measure_line

from groovemorph.inverse import verify
from groovemorph.inverse.strip_law import StripSpec, strip_design
from groovemorph.materials import preset
from groovemorph.solve.problem import Discretization
from groovemorph.solve.simulate import SolverSettings

SETTINGS = SolverSettings(dim=2, size=0.6, min_size=1 / 16, frames=2, checkpoint_every=0)


@pytest.fixture(scope="module")
def design():
    sp = StripSpec(material=preset("pdms"), thickness=1.5, end_time=20.0, n_grooves=2)
    return strip_design(sp, 1.0, 1.5, 0.75, name="resume", end_time=20.0, half=False)


def test_finished_run_is_reused_and_changes_are_not(design, tmp_path, monkeypatch):
    out = tmp_path / "iter_0"
    first, run0 = verify.measure_curvature(design, SETTINGS, out, time=20.0)
    assert not run0["reused"]
    import groovemorph.solve.simulate as sim

    def boom(*a, **k):
        raise AssertionError("simulated again")

    monkeypatch.setattr(sim, "simulate", boom)
    # same design, other threads / linear solver (round-off only): reused, identical numbers
    again, run1 = verify.measure_curvature(design, dataclasses.replace(
        SETTINGS, discretization=Discretization(threads=2, linear_solver="umfpack")), out, time=20.0)
    per_step = "kappa_b_per_step_per_mm"
    assert run1["reused"] and {k: v for k, v in again.items() if k != per_step} == {
        k: v for k, v in first.items() if k != per_step}
    assert again[per_step] == pytest.approx(first[per_step], rel=1e-8)
    # anything else differs: not reused
    longer = dataclasses.replace(design, protocol=dataclasses.replace(
        design.protocol, stages=(dataclasses.replace(design.protocol.stages[0], duration=25.0),)))
    assert verify.finished_run(longer, SETTINGS, out) is None
    assert verify.finished_run(design, dataclasses.replace(SETTINGS, size=0.5), out) is None


def test_an_interrupted_verification_continues_from_its_checkpoint(design, tmp_path, monkeypatch):
    # a verification run stopped part way (Ctrl-C) leaves a checkpoint; the same command
    # continues it (until 0.8.3 it started the run again from t = 0): reference, the
    # uninterrupted run's measurement to the 9 digits of curvature.csv
    import groovemorph.solve.simulate as sim

    settings = dataclasses.replace(SETTINGS, checkpoint_every=1)
    whole, _ = verify.measure_curvature(design, settings, tmp_path / "whole", time=20.0)

    Stop = interrupting_measure_line(6)

    out = tmp_path / "iter_0"
    monkeypatch.setattr(sim, "MeasureLine", Stop)
    with pytest.raises(KeyboardInterrupt):
        verify.measure_curvature(design, settings, out, time=20.0)
    monkeypatch.undo()
    asked = []
    real = sim.simulate

    def spy(*args, **kwargs):
        asked.append(kwargs.get("resume"))
        return real(*args, **kwargs)

    monkeypatch.setattr(sim, "simulate", spy)
    again, run = verify.measure_curvature(design, settings, out, time=20.0)
    assert asked == [True] and not run["reused"]
    assert again["kappa_b_per_mm"] == pytest.approx(whole["kappa_b_per_mm"], rel=1e-8)

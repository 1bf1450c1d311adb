"""A results folder belongs to one run: --resume refuses a checkpoint made by another design,
material or solver settings (it would continue one gel's state with another's model), and a
fresh run into an old folder leaves none of the old run's frames or checkpoint behind."""
import dataclasses
import re

import pytest

from groovemorph.errors import GroovemorphError, ResumeMismatch
from groovemorph.io import checkpoint as ckpt
from groovemorph.materials import preset
from groovemorph.solve.simulate import simulate

from test_solve_strip import COARSE, killed_run, strip

SHORT = dataclasses.replace(COARSE, checkpoint_every=2, frames=4)


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    out = tmp_path_factory.mktemp("run") / "pdms"
    simulate(strip("pdms", (("swell", 10.0),)), SHORT, out=out)
    return out


def test_resume_with_another_material_is_refused_and_keeps_the_folder(folder):
    design_before = (folder / "design.toml").read_text()
    other = dataclasses.replace(strip("pdms", (("swell", 10.0),)), material=preset("pasta"))
    # its own type: design --verify starts such a folder afresh by catching it, not by its text
    with pytest.raises(ResumeMismatch, match=r"cannot resume .*different design\.material"):
        simulate(other, SHORT, out=folder, resume=True)
    assert (folder / "design.toml").read_text() == design_before, "the refused resume must not rewrite the design"


def test_resume_with_other_settings_or_end_is_refused(folder):
    with pytest.raises(GroovemorphError, match=r"settings\.size"):
        simulate(strip("pdms", (("swell", 10.0),)), dataclasses.replace(SHORT, size=0.4), out=folder, resume=True)
    with pytest.raises(GroovemorphError, match=r"design\.protocol"):
        simulate(strip("pdms", (("swell", 12.0),)), SHORT, out=folder, resume=True)


def test_a_killed_run_resumes_on_other_threads_outputs_and_name(tmp_path, monkeypatch):
    """threads change results by round-off only (ROUNDOFF_ONLY), frames and checkpoint_every
    only what is written, the name nothing (sweeps leave it out of case ids): a killed run
    resumes with all three changed and goes on from its checkpoint, not from the start."""
    from groovemorph.io import results as results_mod

    design = strip("pdms", (("swell", 10.0),))
    killed_run(monkeypatch, design, SHORT, tmp_path, at_step=7, signal=SystemExit)   # hard: the checkpoint only
    orig = results_mod.CurvatureLog.append
    saved = ckpt.load(tmp_path)[0][0]
    assert 0 < saved.t < 10.0
    steps = {"n": 0}

    def counter(self, *a, **k):
        steps["n"] += 1
        return orig(self, *a, **k)

    monkeypatch.setattr(results_mod.CurvatureLog, "append", counter)
    other = dataclasses.replace(SHORT, frames=7, checkpoint_every=3,
                                discretization=dataclasses.replace(SHORT.discretization, threads=2))
    r = simulate(dataclasses.replace(design, name="renamed"), other, out=tmp_path, resume=True)
    assert r.ok and r.times[-1] == pytest.approx(10.0)
    assert r.times[0] == pytest.approx(0.0), "the history before the checkpoint is kept"
    assert steps["n"] == r.final_state.step - saved.step, "the run went on from its checkpoint, not from t = 0"


def test_mismatch_names_the_differing_keys():
    assert ckpt.mismatch({"a": {"b": 1, "c": 2}}, {"a": {"b": 1, "c": 3}}) == ["a.c"]
    assert ckpt.mismatch(None, {"a": 1}) == [], "checkpoints from before 0.6.3 carry no identity"


def test_fresh_run_clears_an_old_runs_outputs(tmp_path):
    out = tmp_path / "reused"
    out.mkdir()
    for name in ("fields_00099.vtu", "checkpoint.npz", "summary.json"):
        (out / name).write_text("stale")
    (out / "notes.txt").write_text("mine")
    simulate(strip("pdms", (("swell", 4.0),)), dataclasses.replace(SHORT, frames=2, checkpoint_every=0), out=out)
    assert not (out / "fields_00099.vtu").exists(), "an old run's frame outlived the new run"
    assert ckpt.load(out)[0][0].t == pytest.approx(4.0), "the checkpoint is the new run's last state"
    assert (out / "summary.json").read_text() != "stale"
    assert (out / "notes.txt").read_text() == "mine", "files that are not run outputs stay"


def test_a_checkpoint_of_another_version_is_not_continued(folder, monkeypatch):
    """Reproducibility: a run continued by another version would be neither's, and its summary
    would name only the second: refused, naming both versions (the checkpoint records the one
    that made it since 0.8.4)."""
    import groovemorph.solve.simulate as sim

    made_by = ckpt.load(folder)[4]["version"]
    monkeypatch.setattr(sim, "__version__", "9.9.9")
    with pytest.raises(ResumeMismatch, match=rf"made by groovemorph {re.escape(made_by)}, this is 9\.9\.9"):
        simulate(strip("pdms", (("swell", 10.0),)), SHORT, out=folder, resume=True)


def test_a_resumed_run_says_from_when(tmp_path, monkeypatch):
    """summary.json's resumed_from_s: the checkpoint's time for a resumed run, null for a run
    from t = 0; resume=True needs a folder to continue (it silently started afresh)."""
    design = strip("pdms", (("swell", 10.0),))
    killed_run(monkeypatch, design, SHORT, tmp_path, at_step=7, signal=SystemExit)
    saved = ckpt.load(tmp_path)[0][0].t
    r = simulate(design, SHORT, out=tmp_path, resume=True)
    assert r.summary["resumed_from_s"] == saved and 0 < saved < 10.0
    assert simulate(design, dataclasses.replace(SHORT, checkpoint_every=0), out=tmp_path / "b").summary["resumed_from_s"] is None
    with pytest.raises(GroovemorphError, match="resume=True continues a results folder: give it as out="):
        simulate(design, SHORT, resume=True)

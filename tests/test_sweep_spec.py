"""SWEEP.toml reading, case expansion and case ids (no simulation)."""
from pathlib import Path

import numpy as np
import pytest

from groovemorph.cli import main
from groovemorph.design import load
from groovemorph.examples import example_path
from groovemorph.solve.simulate import SolverSettings
from groovemorph.sweep import SweepError, case_id, column_name, expand, load_sweep, sweep_from_dict

REPO = Path(__file__).resolve().parents[1]


def spec(vary, run=None, **extra):
    return sweep_from_dict({"base": "builtin:pasta_strip", "vary": vary, "run": run or {"dim": 2}, **extra})


def test_minimal_form_from_the_issue(tmp_path):
    """The issue's minimal SWEEP.toml: base relative to the file, two lists -> 3 x 2 product,
    last key fastest; columns carry internal-unit floats (reference: the values written)."""
    (tmp_path / "strip.toml").write_text(example_path("pasta_strip").read_text())
    (tmp_path / "s.toml").write_text('base = "strip.toml"\n[vary]\n'
                                     '"grooves.0.width" = ["0.5 mm", "1.0 mm", "1.5 mm"]\n'
                                     '"grooves.0.gap" = ["1.5 mm", "2.5 mm"]\n[run]\ndim = 2\n')
    s = load_sweep(tmp_path / "s.toml")
    cases = expand(s)
    assert s.name == "s"
    assert [(c.columns["grooves.0.width_mm"], c.columns["grooves.0.gap_mm"]) for c in cases] == \
        [(0.5, 1.5), (0.5, 2.5), (1.0, 1.5), (1.0, 2.5), (1.5, 1.5), (1.5, 2.5)]
    assert all(c.error is None for c in cases)
    assert len({c.case_id for c in cases}) == 6
    assert cases[2].design.grooves[0].width == 1.0 and cases[2].design.grooves[0].gap == 1.5


def test_ranges_num_and_step():
    """{start, stop, num} is linspace with the stop included; {start, stop, step} includes the
    stop when a step lands on it (reference: the arithmetic sequences, exact to 1e-12 mm)."""
    s = spec({"grooves.0.width": {"start": "1 mm", "stop": "2 mm", "num": 3},
              "grooves.0.depth": {"start": "500 um", "stop": "1 mm", "step": "0.25 mm"}})
    cols = [c.columns for c in expand(s)]
    widths = sorted({c["grooves.0.width_mm"] for c in cols})
    depths = sorted({c["grooves.0.depth_mm"] for c in cols})
    assert np.allclose(widths, [1.0, 1.5, 2.0], atol=1e-12, rtol=0)
    assert np.allclose(depths, [0.5, 0.75, 1.0], atol=1e-12, rtol=0)
    assert len(cols) == 9


def test_latin_hypercube_is_stratified_and_seeded():
    """Latin hypercube property: each of the n equal bins of every interval holds exactly one
    point; the same seed gives the same sample, another seed another one."""
    vary = {"grooves.0.width": {"min": "1 mm", "max": "2 mm"}, "grooves.0.gap": {"min": "1 mm", "max": "3 mm"}}
    a = expand(spec(vary, sample={"n": 5, "seed": 7}))
    b = expand(spec(vary, sample={"n": 5, "seed": 7}))
    c = expand(spec(vary, sample={"n": 5, "seed": 8}))
    w = np.array([x.columns["grooves.0.width_mm"] for x in a])
    g = np.array([x.columns["grooves.0.gap_mm"] for x in a])
    assert sorted(np.floor((w - 1.0) / 0.2).astype(int)) == [0, 1, 2, 3, 4]
    assert sorted(np.floor((g - 1.0) / 0.4).astype(int)) == [0, 1, 2, 3, 4]
    assert [x.case_id for x in a] == [x.case_id for x in b]
    assert [x.case_id for x in a] != [x.case_id for x in c]


def test_latin_hypercube_needs_a_seed():
    with pytest.raises(SweepError, match="seed"):
        spec({"grooves.0.width": {"min": "1 mm", "max": "2 mm"}}, sample={"n": 4})


def test_case_id_is_the_normalized_design_and_settings():
    """Same physics -> same id however it is spelt (units, name); other settings -> other id."""
    one = expand(spec({"grooves.0.width": ["1.5 mm", "1500 um", "0.15 cm"]}))
    assert len({c.case_id for c in one}) == 1
    base = load(example_path("pasta_strip"))
    assert one[0].case_id == case_id(base, SolverSettings(dim=2))   # 1.5 mm is the base width
    import dataclasses

    assert case_id(dataclasses.replace(base, name="other"), SolverSettings(dim=2)) == one[0].case_id
    assert case_id(base, SolverSettings(dim=2, size=0.5)) != one[0].case_id
    shortened = expand(spec({"grooves.0.width": ["1.5 mm"]}, run={"dim": 2, "end": "20 s"}))
    assert shortened[0].case_id != one[0].case_id
    assert shortened[0].design.protocol.end_time == 20.0


def test_invalid_combination_is_a_failed_case_not_an_error():
    s = spec({"grooves.0.depth": ["1 mm", "2 mm"]})
    ok, bad = expand(s)
    assert ok.error is None
    assert bad.design is None and bad.error_type == "DesignError"
    assert "depth 2 mm >= sheet thickness 2 mm" in bad.error


@pytest.mark.parametrize("vary, message", [
    ({"grooves.0.widht": ["1 mm"]}, "unknown key"),
    ({"grooves.3.width": ["1 mm"]}, "no such entry"),
    ({"grooves.0.width": [1.0, 1.5]}, "length quantities"),
    ({"grooves.0.width": ["1 mm", "90 deg"]}, "different kinds"),
    ({"grooves.0.width": {"start": "1 mm", "stop": "2 mm"}}, "num"),
    ({"grooves.0.width": {"start": "1 mm", "stop": "2 mm", "step": "-1 mm"}}, "does not lead"),
])
def test_bad_sweep_files_name_the_key(vary, message):
    with pytest.raises(SweepError, match=message):
        spec(vary)


def test_column_names_carry_internal_units():
    assert column_name("grooves.0.width", "length") == "grooves.0.width_mm"
    assert column_name("grooves.0.angle", "angle") == "grooves.0.angle_rad"
    assert column_name("material.diffusivity", "diffusivity") == "material.diffusivity_mm2_per_s"
    assert column_name("material.name", None) == "material.name"


def test_example_sweep_file_loads():
    s = load_sweep(REPO / "examples" / "sweeps" / "pasta_width_gap.toml")
    assert s.keys == ["grooves.0.width", "grooves.0.gap"]
    assert len(expand(s)) == 9 and all(c.error is None for c in expand(s))
    # its section has boundary layers (a uniform 0.5 mm one tripled the pasta peak)
    from groovemorph.mesh.mesh2d import coarse_layers_warning

    assert s.run.dim == 2 and coarse_layers_warning(s.run.size, s.run.min_size) is None


def test_cli_bad_sweep_file_is_one_line_error(tmp_path, capsys):
    (tmp_path / "s.toml").write_text('base = "builtin:pasta_strip"\n[vary]\n"sheet.thicknes" = ["1 mm"]\n')
    assert main(["sweep", str(tmp_path / "s.toml"), "--out", str(tmp_path / "o"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: [vary] sheet.thicknes") and "thickness" in err


def test_sweeps_of_more_than_max_cases_are_refused_at_once():
    """A range whose step is in the wrong unit, a huge num or n, or a product of axes past
    MAX_CASES: one line each, before any list of that length is built."""
    from groovemorph.sweep.spec import MAX_CASES

    base = {"base": "builtin:pasta_strip", "run": {"dim": 2}}
    cases = [({"vary": {"grooves.0.width": {"start": "1 mm", "stop": "2 mm", "step": "1 nm"}}}, "1,000,001 cases"),
             ({"vary": {"grooves.0.width": {"start": "1 mm", "stop": "2 mm", "num": 10 ** 9}}}, "1,000,000,000 cases"),
             ({"vary": {"grooves.0.width": {"start": "1 mm", "stop": "2 mm", "step": "1e-320 mm"}}},
              "1,000,000,000,000,000 cases"),   # an infinite ratio: no OverflowError
             ({"vary": {"sheet.thickness": {"min": "1.5 mm", "max": "2.5 mm"}}, "sample": {"n": 10 ** 6, "seed": 1}},
              "1,000,000 cases"),
             ({"vary": {"grooves.0.width": {"start": "1 mm", "stop": "2 mm", "num": 101},
                        "grooves.0.gap": {"start": "1 mm", "stop": "2 mm", "num": 100}}}, "10,100 cases")]
    for extra, count in cases:
        with pytest.raises(SweepError, match=f"{count}, more than the {MAX_CASES:,}"):
            sweep_from_dict({**base, **extra})
    spec = sweep_from_dict({**base, "vary": {"grooves.0.width": {"start": "1 mm", "stop": "2 mm", "num": 100},
                                             "grooves.0.gap": {"start": "1 mm", "stop": "2 mm", "num": 100}}})
    assert [len(a.values) for a in spec.axes] == [100, 100]   # MAX_CASES itself is allowed


def test_every_problem_of_a_sweep_file_is_listed_at_once():
    """As `check` lists a design's problems: an unknown top-level key, a misspelt range key, a
    value without its unit, a bad [sample] n and an unknown [map] measure in one file give five
    lines, each naming its key (it used to stop at the first)."""
    data = {"base": "builtin:pasta_strip", "colour": "red",
            "vary": {"grooves.0.width": {"start": "1 mm", "stop": "2 mm", "nmu": 3},
                     "grooves.0.gap": ["1.5", "2 mm"],
                     "sheet.thickness": {"min": "1.5 mm", "max": "2.5 mm"}},
            "sample": {"n": 0, "seed": 1}, "run": {"dim": 2}, "map": {"measure": "peak_curvature"}}
    with pytest.raises(SweepError) as info:
        sweep_from_dict(data)
    probs = info.value.problems
    assert len(probs) == 5, probs
    for key in ("sweep.colour", "grooves.0.width.nmu", "grooves.0.gap", "[sample] n", "[map] measure"):
        assert any(key in p for p in probs), (key, probs)
    assert str(info.value).startswith("5 problems:\n  - ")
    # two misspelt design keys and a bad [run] value: three lines (the keys came one at a time,
    # and not at all beside a [run] problem)
    data = {"base": "builtin:pasta_strip", "vary": {"grooves.0.widht": ["1 mm"], "sheet.thicknes": ["2 mm"]},
            "run": {"dim": 4}}
    with pytest.raises(SweepError) as info:
        sweep_from_dict(data)
    probs = info.value.problems
    assert len(probs) == 3, probs
    for key in ("[vary] grooves.0.widht: not a key", "[vary] sheet.thicknes: not a key", "dim"):
        assert any(key in p for p in probs), (key, probs)

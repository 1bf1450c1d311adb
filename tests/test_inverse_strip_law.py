"""Strip law (groovemorph.inverse.strip_law): cache keys and files, exact reproduction of
table entries, Eq. 2-exact interpolation over gaps, monotonicity, no extrapolation, A(t)."""
import csv
import dataclasses
import math

import numpy as np
import pytest

from _inverse_fake import A_true, TIMES, fake_law, kappa_true, spec
from groovemorph.errors import GroovemorphError
from groovemorph.inverse.strip_law import (StripCache, build_strip_law, default_solver_settings, sample_key,
                                           strip_design)
from groovemorph.models import load_A_table, save_A_table


def test_table_entries_reproduced_exactly():
    # reference: the stored sample itself; at a grid point and a stored time the law returns it bit for bit
    law = fake_law()
    for (w, g, d), s in law.samples.items():
        for i in (0, 17, 60, 144):
            assert law.kappa(w, g, d, TIMES[i]) == s.kappa[i]


def test_interpolation_over_gaps_is_exact_for_eq2():
    # reference: Eq. 2, kappa = A / (g + w) with A independent of g -> exact between gaps (1e-12)
    law = fake_law()
    for g in (1.7, 2.2, 4.4, 5.9):
        for t in (TIMES[7], 300.0, TIMES[111]):   # stored times: no time interpolation
            assert law.kappa(1.5, g, 1.0, t) == pytest.approx(kappa_true(1.5, g, 1.0, 2.0, t), rel=1e-12)
    # linear in depth in the synthetic A: exact across depths as well
    assert law.kappa(0.5, 2.0, 1.25, 200.0) == pytest.approx(kappa_true(0.5, 2.0, 1.25, 2.0, 200.0), rel=1e-12)


def test_monotone_where_the_data_is():
    # data: kappa falls with g (Eq. 2) and with w, rises with d; the interpolant must keep each sign
    law = fake_law()
    g = np.linspace(1.5, 6.0, 200)
    k = [law.kappa(1.0, x, 1.2, 250.0) for x in g]
    assert np.all(np.diff(k) < 0)
    w = np.linspace(0.5, 1.5, 100)
    assert np.all(np.diff([law.kappa(x, 2.5, 1.2, 250.0) for x in w]) < 0)
    d = np.linspace(1.0, 1.5, 50)
    assert np.all(np.diff([law.kappa(1.0, 2.5, x, 250.0) for x in d]) > 0)


def test_peak_time_and_value():
    # reference: f(t) peaks at tau = 300 s, on the stored time grid (5 s spacing)
    law = fake_law()
    t, k = law.peak(1.5, 3.0, 1.0)
    assert t == 300.0
    assert k == pytest.approx(kappa_true(1.5, 3.0, 1.0, 2.0, 300.0), rel=1e-12)


def test_no_extrapolation_and_fixed_axes():
    law = fake_law(widths=(1.0,))
    with pytest.raises(GroovemorphError, match="outside the simulated range"):
        law.kappa(1.0, 7.0, 1.0, 100.0)
    with pytest.raises(GroovemorphError, match="only width = 1 mm"):
        law.kappa(1.2, 2.0, 1.0, 100.0)
    with pytest.raises(GroovemorphError, match="time"):
        law.kappa(1.0, 2.0, 1.0, 800.0)


def test_A_table_fit_recovers_A_and_round_trips_the_store(tmp_path):
    # reference: the synthetic A(w, d, t); Eq. 2 holds exactly, so R^2 = 1 where A > 0
    law = fake_law()
    table = law.a_table(1.5, 1.0)
    for t, A, r2 in zip(table.times, table.A, table.r2):
        assert A == pytest.approx(A_true(1.5, 1.0, 2.0, t), rel=1e-10, abs=1e-15)
        if A > 1e-6:
            assert r2 == pytest.approx(1.0, abs=1e-9)
    store = tmp_path / "A.json"
    save_A_table(table, store)
    back = load_A_table(store, "pasta", 1.5, 1.0, 2.0)
    assert back.at(300.0) == pytest.approx(A_true(1.5, 1.0, 2.0, 300.0), rel=1e-10)


def test_cache_key_and_files(tmp_path):
    sp, st = spec(), default_solver_settings()
    k = sample_key(sp, 1.5, 3.0, 1.0, st)
    assert k == sample_key(sp, 1.5, 3.0 + 1e-15, 1.0, st)            # same run, rounding noise
    assert k != sample_key(sp, 1.5, 3.0, 1.0, dataclasses.replace(st, size=0.25))   # solver settings
    assert k != sample_key(spec("pdms"), 1.5, 3.0, 1.0, st)           # material
    assert k != sample_key(spec(thickness=2.5), 1.5, 3.0, 1.0, st)    # geometry
    from groovemorph.design.model import MeshSettings

    if "corner_radius" in {f.name for f in dataclasses.fields(MeshSettings)}:   # meshers that round corners
        sharp = dataclasses.replace(spec(), corner_radius=0.0)
        rounded = dataclasses.replace(spec(), corner_radius=0.05)
        assert sample_key(sharp, 1.5, 3.0, 1.0, st) != sample_key(rounded, 1.5, 3.0, 1.0, st)   # 2D mesh corners
    law = fake_law(cache_dir=tmp_path)
    cache = StripCache(tmp_path)
    s = law.samples[(1.5, 3.0, 1.0)]
    assert cache.get(s.key) == s
    with open(tmp_path / "index.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == len(law.samples)
    assert (tmp_path / f"strip_{s.key}.csv").exists()


def test_cached_samples_are_not_rerun(tmp_path, monkeypatch):
    fake_law(cache_dir=tmp_path)

    def boom(*a, **k):
        raise AssertionError("simulate called for a cached sample")

    monkeypatch.setattr("groovemorph.solve.simulate.simulate", boom)
    law = build_strip_law(spec(), (0.5, 1.5), (1.5, 3.0, 6.0), (1.0, 1.5), cache=StripCache(tmp_path))
    assert law.kappa(0.5, 1.5, 1.0, 300.0) == pytest.approx(kappa_true(0.5, 1.5, 1.0, 2.0, 300.0), rel=1e-12)
    assert list(tmp_path.glob("law_*.json"))
    with pytest.raises(GroovemorphError, match="max-runs"):
        build_strip_law(spec(), (0.5, 1.0, 1.5), (1.5, 3.0, 6.0), (1.0, 1.5), cache=StripCache(tmp_path), max_runs=2)


def test_strip_design_geometry():
    # the paper's strips: n (g + w) + g, e.g. Fig. 3B 8 x 2.5 + 1.5 = 21.5 mm
    d = strip_design(spec("pdms", 1.5), 1.0, 1.5, 0.75, half=False)
    assert d.sheet.outline.length == pytest.approx(21.5, rel=1e-12)
    assert d.grooves[0].angle == pytest.approx(math.pi / 2)
    from groovemorph.design.layout import layout

    assert len(layout(d)[0].grooves) == 8

"""Design back (inverse design, models, moulds, packing): targets that cannot exist and
inputs of the wrong kind are one clear error (found by the session-27 review; each was a silent
answer or a traceback before)."""
import dataclasses
import math

import pytest

from _inverse_fake import fake_law, spec
from groovemorph.cli import main
from groovemorph.design import load_design
from groovemorph.errors import GroovemorphError
from groovemorph.inverse import FabricationLimits, cone_target, design_cone, design_helix, helix_target
from groovemorph.models import check_wrap, predict_cone


def test_a_sector_wrapping_more_than_a_full_turn_is_refused(capsys):
    # reference: a flat sector of theta_a wraps theta_a / cos(alpha) about the axis (lengths
    # kept); a 25 deg cone closes at 360 cos 25 deg = 326.3 deg
    wrap = check_wrap(math.radians(180.0), math.radians(25.0), "x")
    assert math.degrees(wrap) == pytest.approx(180 / math.cos(math.radians(25)), rel=1e-12)
    assert check_wrap(2 * math.pi * math.cos(0.4), 0.4, "x") == pytest.approx(2 * math.pi)
    with pytest.raises(GroovemorphError, match="closes at 360 cos\\(alpha\\) = 326.3 deg"):
        cone_target(12.0, 24.0, angle=math.radians(25.0), sector_angle=math.radians(359.0))
    with pytest.raises(GroovemorphError, match="more than a full turn"):
        predict_cone(0.17, math.radians(20.0), 12.0, 24.0).wrap_angle(math.radians(720.0))
    # a negative value after an option is a value, not an unknown option (argparse's default)
    assert main(["model", "cone", "--A", "0.17", "--angle-period", "20deg", "--inner-radius", "12mm",
                 "--outer-radius", "24mm", "--sector-angle", "-90deg"]) == 2
    assert "sector angle -90 deg must be positive" in capsys.readouterr().err


def test_a_cone_whose_gaps_miss_the_simulated_ones_is_refused():
    # the synthetic law simulated gaps 1.5-6.5 mm; radii 120-240 mm at ~21 deg put every gap
    # at 43-87 mm: A(t) would be Eq. 2 extrapolated far beyond its data
    law = fake_law(spec("pdms", 1.5), widths=(1.0,), gaps=(1.5, 3.0, 6.5), depths=(0.75,))
    design, info = design_cone(cone_target(12.0, 36.0, angle=math.radians(15.0)), law, time=300.0)
    assert info["gap_overlap_with_law"] > 0 and info["law_gaps_mm"] == [1.5, 6.5]
    with pytest.raises(GroovemorphError, match="none within the simulated 1.5-6.5 mm"):
        design_cone(cone_target(120.0, 240.0, angle=math.radians(15.0)), law, time=300.0)


def test_a_helix_strip_must_be_a_strip_whose_turns_clear_each_other():
    law = fake_law()
    with pytest.raises(GroovemorphError, match="is no strip"):
        design_helix(helix_target(0.3, 100.0, 60.0), law, time=300.0, strip_width=100.0)
    # reference: unrolled, the turns are p cos(gamma) apart across the strip (sin gamma = n p / L):
    # two turns 1 mm apart along the axis (gamma = 0.6 deg) cannot hold a 5 mm strip, nor can
    # steep turns 125.6 mm apart at gamma = 88.6 deg (3.02 mm across); 20 mm at 11.5 deg (19.6 mm) can
    for loops, pitch, length in ((2.0, 1.0, 200.0), (1.1, 125.6, 138.2)):
        with pytest.raises(GroovemorphError, match="pass through each other"):
            design_helix(helix_target(loops, pitch, length), law, time=300.0, strip_width=5.0)
    design_helix(helix_target(2.0, 20.0, 200.0), law, time=300.0, strip_width=5.0)


def test_mould_and_limit_sizes_of_the_wrong_kind_are_refused():
    from groovemorph.fabricate.mould import cast_mould, stamp_mould

    d = load_design("movie_s2_strip")
    for kwargs, name in (({"plate_thickness": math.inf}, "plate_thickness"), ({"margin": math.inf}, "margin"),
                         ({"plate_thickness": "3 mm"}, "plate_thickness"), ({"tol": 0.0}, "tol")):
        with pytest.raises(GroovemorphError, match=f"{name} = .* must be a finite length"):
            stamp_mould(d, **kwargs)
    with pytest.raises(GroovemorphError, match="floor = nan"):
        cast_mould(d, floor=math.nan)
    # the volume functions check as the moulds do (they returned -124.7 mm^3, nan, an AttributeError)
    from groovemorph.fabricate.mould import cast_volume, stamp_volume

    with pytest.raises(GroovemorphError, match="wall = -1"):
        cast_volume(d, wall=-1.0)
    with pytest.raises(GroovemorphError, match="plate_thickness = nan"):
        stamp_volume(d, plate_thickness=math.nan)
    with pytest.raises(GroovemorphError, match="stamp_volume takes a Design, got str"):
        stamp_volume("pasta_strip")
    with pytest.raises(GroovemorphError, match="min_width \\(--min-width\\) = '0.5 mm'"):
        FabricationLimits(min_width="0.5 mm")


def test_unfindable_stores_and_caches_say_so(tmp_path, capsys):
    from groovemorph.models import load_A_table

    with pytest.raises(GroovemorphError, match="no such A-table store"):
        load_A_table(tmp_path / "none.json", "pdms", 1.0, 0.75, 1.5)
    (tmp_path / "law.toml").write_text("")
    assert main(["design", "law", "--material", "pdms", "--cache", str(tmp_path / "law.toml")]) == 2
    assert "the strip-law cache is a folder" in capsys.readouterr().err


def test_pack_refuses_a_width_for_a_3d_result(tmp_path):
    # a 3D result has its own width: --width (for extruding 2D sections) was ignored
    from groovemorph.fabricate.pack import pack_results
    from groovemorph.io.results import write_summary
    from groovemorph.mesh import mesh_3d, to_meshio

    import numpy as np

    d = dataclasses.replace(load_design("movie_s2_strip"), grooves=())
    m = to_meshio(mesh_3d(d, size=2.0))
    m.point_data["displacement"] = np.zeros((len(m.points), 3))
    m.write(tmp_path / "f0.vtu")
    (tmp_path / "fields.pvd").write_text('<?xml version="1.0"?><VTKFile type="Collection"><Collection>'
                                         '<DataSet timestep="0" file="f0.vtu"/></Collection></VTKFile>')
    write_summary(tmp_path, {"dim": 3})
    assert pack_results(tmp_path).source["dim"] == 3
    assert pack_results(tmp_path).source["run_status"] is None     # no status: the CLI says so
    with pytest.raises(GroovemorphError, match="extrudes 2D sections only"):
        pack_results(tmp_path, width=5.0)

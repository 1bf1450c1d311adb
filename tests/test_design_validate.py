"""Every validation rule: a bad design in, the one-line message naming the group and value out."""
import dataclasses
import math

import pytest

from groovemorph.design import (AnnulusSector, Design, GrooveGroup, Polygon, Rectangle, Sheet, Stage,
                                Symmetry, load, loads, validate)
from groovemorph.design.io import dumps
from groovemorph.errors import DesignError
from groovemorph.examples import example_path, list_examples
from groovemorph.materials import preset

BASE = """
[material]
name = "pdms"

[sheet]
length = "25.5 mm"
width = "5 mm"
thickness = "2 mm"

[[grooves]]
pattern = "parallel"
width = "1.5 mm"
gap = "1.5 mm"
depth = "1 mm"

[protocol]
stages = [ { kind = "swell", duration = "600 s" } ]
"""

G0 = "grooves[0] (top, parallel)"


def problems(text):
    with pytest.raises(DesignError) as info:
        loads(text)
    return info.value.problems


def one_problem(text):
    probs = problems(text)
    assert len(probs) == 1, probs
    return probs[0]


def with_group(extra, base=BASE):
    return base + "\n[[grooves]]\n" + extra


@pytest.mark.parametrize("name", list_examples())
def test_examples_are_valid(name):
    assert validate(load(example_path(name))) == []


def test_depth_not_below_thickness():
    assert one_problem(BASE.replace('depth = "1 mm"', 'depth = "2 mm"')) == \
        f"{G0}: depth 2 mm >= sheet thickness 2 mm"


def test_floor_thinner_than_min_wall():
    msg = one_problem(BASE.replace('depth = "1 mm"', 'depth = "1.95 mm"'))
    assert msg == f"{G0}: depth 1.95 mm leaves a floor of 0.05 mm under the grooves, thinner than min_wall 0.1 mm"


@pytest.mark.parametrize("old, new, expected", [
    ('width = "1.5 mm"', 'width = "0 mm"', f"{G0}: width 0 mm must be positive"),
    ('gap = "1.5 mm"', 'gap = "-1 mm"', f"{G0}: gap -1 mm must be positive"),
    ('depth = "1 mm"', 'depth = "-0.5 mm"', f"{G0}: depth -0.5 mm must be positive"),
    ('thickness = "2 mm"', 'thickness = "0 mm"', "sheet.thickness: 0 mm must be positive"),
    ('length = "25.5 mm"', 'length = "-25.5 mm"', "sheet.length: -25.5 mm must be positive"),
    ('width = "5 mm"', 'width = "0 mm"', "sheet.width: 0 mm must be positive"),
])
def test_non_positive_sizes(old, new, expected):
    assert expected in problems(BASE.replace(old, new, 1))


def test_no_groove_fits():
    msg = one_problem(BASE.replace('length = "25.5 mm"', 'length = "4 mm"'))
    assert msg == (f"{G0}: no groove fits: the outline is 4 mm across the grooves, one groove with a gap "
                   f"on each side needs 4.5 mm")


def test_count_too_large():
    msg = one_problem(BASE.replace('depth = "1 mm"', 'depth = "1 mm"\ncount = 9'))
    # 9 grooves span 9*3 - 1.5 = 25.5 mm: no wall left at the strip ends
    assert msg.startswith(f"{G0}: grooves do not fit: 9 grooves span 25.5 mm across the lines, "
                          f"the outline offers 25.5 mm")


def test_offset_pushes_grooves_off():
    msg = one_problem(BASE.replace('depth = "1 mm"', 'depth = "1 mm"\noffset = "1.45 mm"'))
    assert msg.startswith(f"{G0}: grooves do not fit: 8 grooves shifted by 1.45 mm")


def test_gap_below_min_wall_within_a_group():
    msg = one_problem(BASE.replace('gap = "1.5 mm"', 'gap = "0.05 mm"'))
    assert msg == f"{G0}: gap 0.05 mm leaves walls thinner than min_wall 0.1 mm"


def test_two_groups_on_one_face_overlap():
    text = with_group('pattern = "parallel"\nwidth = "1 mm"\ngap = "2 mm"\ndepth = "0.5 mm"\nangle = "0 deg"')
    msg = one_problem(text)
    assert msg.startswith("grooves[0] (top, parallel) and grooves[1] (top, parallel): grooves overlap on the "
                          "top face (")
    assert msg.endswith("put one group on the other face (the paper's orthogonal double-sided grooves) or in its "
                        "own region")   # what to do instead of a waffle


def test_two_groups_on_one_face_leave_thin_wall():
    # group 0 ends at x = 24 mm (8 grooves from 1.5 mm, period 3); group 1 is a groove along y
    # at x = 24.05 .. 25.05 mm: a 0.05 mm wall between them
    text = with_group('pattern = "parallel"\nwidth = "1 mm"\ngap = "1 mm"\ndepth = "0.5 mm"\n'
                      'count = 1\nregion = { xmin = "24.05 mm", xmax = "25.05 mm" }')
    msg = one_problem(text)
    assert msg == ("grooves[0] (top, parallel) and grooves[1] (top, parallel): grooves leave a wall of only "
                   "0.05 mm between them, thinner than min_wall 0.1 mm")


def test_min_wall_is_stated_by_the_design():
    text = "min_wall = \"0.01 mm\"\n" + with_group(
        'pattern = "parallel"\nwidth = "1 mm"\ngap = "1 mm"\ndepth = "0.5 mm"\n'
        'count = 1\nregion = { xmin = "24.05 mm", xmax = "25.05 mm" }')
    assert validate(loads(text)) == []


def test_tilt_closes_groove():
    msg = one_problem(BASE.replace('depth = "1 mm"', 'depth = "1 mm"\nwall_tilt = "40 deg"'))
    assert msg == (f"{G0}: wall_tilt 40 deg closes the groove: bottom width w - 2 d tan(tilt) = "
                   f"-0.178199 mm <= 0")


def test_tilt_out_of_range():
    msg = one_problem(BASE.replace('depth = "1 mm"', 'depth = "1 mm"\nwall_tilt = "-5 deg"'))
    assert msg == f"{G0}: wall_tilt -5 deg must lie in [0, 90) deg"


@pytest.mark.parametrize("angle, shown, same", [("400 deg", "400 deg", "40 deg"), ("-30 deg", "-30 deg", "150 deg"),
                                               ("180 deg", "180 deg", "0 deg")])
def test_groove_line_angle_out_of_range(angle, shown, same):
    # a line's direction lies in [0, 180) deg, and the message names the angle in it that gives
    # the same lines; from Python an angle of 60 (meant as degrees) is 60 rad = 3437.75 deg,
    # which was accepted as 17.7 deg
    msg = one_problem(BASE.replace('depth = "1 mm"', f'depth = "1 mm"\nangle = "{angle}"'))
    assert msg.startswith(f"{G0}: angle {shown} must lie in [0, 180) deg (beta of Fig. 3A")
    assert f"{shown} gives the same lines as {same};" in msg
    d = dataclasses.replace(loads(BASE), grooves=(dataclasses.replace(loads(BASE).grooves[0], angle=60.0),))
    assert any("angle 3437.75 deg must lie in [0, 180) deg" in p and "math.radians(60)" in p for p in validate(d))


def test_nan_and_inf_in_files_and_in_code():
    assert one_problem(BASE.replace('depth = "1 mm"', 'depth = "nan mm"')) == \
        "grooves[0].depth: value 'nan mm' is not finite"
    assert one_problem(BASE.replace('duration = "600 s"', 'duration = "inf s"')) == \
        "protocol.stages[0].duration: value 'inf s' is not finite"
    d = Design(material=preset("pdms"), sheet=Sheet(Rectangle(25.5, float("nan")), 2.0),
               grooves=(GrooveGroup("parallel", "top", 1.5, float("inf"), gap=1.5),))
    assert validate(d) == ["sheet.width: nan is not finite", "grooves[0].depth: inf is not finite"]


def test_unknown_key_with_suggestion():
    assert one_problem(BASE.replace('gap = "1.5 mm"', 'gpa = "1.5 mm"\ngap = "1.5 mm"')) == \
        "grooves[0].gpa: unknown key; did you mean 'gap'?"


def test_unknown_material():
    assert one_problem(BASE.replace('name = "pdms"', 'name = "pastaa"')) == \
        "unknown material 'pastaa'; did you mean 'pasta'?"


def test_top_and_bottom_cut_through_where_they_cross():
    text = with_group('pattern = "parallel"\nside = "bottom"\nwidth = "1 mm"\ngap = "1 mm"\ndepth = "1 mm"\n'
                      'angle = "0 deg"')
    msg = one_problem(text)
    assert msg == ("grooves[0] (top, parallel) and grooves[1] (bottom, parallel): top and bottom grooves cut "
                   "through where they cross: depths 1 mm + 1 mm >= sheet thickness 2 mm")


def test_top_and_bottom_deep_but_apart_is_fine():
    # same depths, but the bottom grooves sit in the walls between the top ones (interleaved):
    # 7 bottom grooves 1 mm wide at x = 3.75 + 3k never meet the top ones at 1.5 + 3k .. 3 + 3k
    text = with_group('pattern = "parallel"\nside = "bottom"\nwidth = "1 mm"\ngap = "2 mm"\ndepth = "1 mm"\n'
                      'count = 7')
    assert validate(loads(text)) == []


def test_top_and_bottom_tilted_crossing_keeps_thin_floor():
    # tilted walls: only the flat bottoms reach full depth; 0.95 + 0.95 leaves 0.1 mm... below 0.15
    text = "min_wall = \"0.15 mm\"\n" + BASE.replace('depth = "1 mm"', 'depth = "0.95 mm"') + \
        '\n[[grooves]]\npattern = "parallel"\nside = "bottom"\nwidth = "1 mm"\ngap = "1 mm"\n' \
        'depth = "0.95 mm"\nangle = "0 deg"\nwall_tilt = "10 deg"'
    msg = one_problem(text)
    assert msg == ("grooves[0] (top, parallel) and grooves[1] (bottom, parallel): where top and bottom grooves "
                   "cross they leave 0.1 mm of material, thinner than min_wall 0.15 mm")


def test_stage_kind_and_durations():
    text = BASE.replace('stages = [ { kind = "swell", duration = "600 s" } ]',
                        'stages = [ { kind = "soak", duration = "600 s" }, { kind = "deswell", duration = "0 s" },'
                        ' { kind = "swell", duration = "10 s", t_d = "-1 s" } ]\nswitch_width = "0 s"')
    assert problems(text) == ["protocol.stages[0].kind: 'soak' is not one of swell, deswell",
                              "protocol.stages[1].duration: 0 s must be positive",
                              "protocol.stages[2].t_d: -1 s must be positive",
                              "protocol.switch_width: 0 s must be positive"]
    d = Design(material=preset("pdms"), sheet=Sheet(Rectangle(25.5, 5.0), 2.0))
    bad = Design(material=d.material, sheet=d.sheet,
                 protocol=type(d.protocol)((Stage("cook", 1.0),)))
    assert validate(bad) == ["protocol.stages[0].kind: 'cook' is not 'swell' or 'deswell'"]
    assert one_problem(BASE.replace('stages = [ { kind = "swell", duration = "600 s" } ]', 'stages = []')) == \
        "protocol.stages: needs at least one stage (swell or deswell)"


# ---------------------------------------------------------------- radial groups

SECTOR = """
[material]
name = "pdms"

[sheet]
outline = "annulus_sector"
inner_radius = "12 mm"
outer_radius = "36 mm"
angle = "180 deg"
thickness = "1.5 mm"

[[grooves]]
pattern = "radial"
width = "1 mm"
gap = "1.5 mm"
depth = "0.75 mm"
"""
R0 = "grooves[0] (top, radial)"


def test_radial_neighbours_too_close_at_inner_radius():
    # 1 mm grooves every 5 deg at r1 = 12 mm: 12 * 2 sin(2.5 deg) - 1 ~ 0.047 mm walls
    msg = one_problem(SECTOR.replace('gap = "1.5 mm"', 'angular_period = "5 deg"'))
    assert msg.startswith(f"{R0}: neighbouring grooves leave walls of only 0.04")
    assert msg.endswith("(at the inner radius 12 mm), thinner than min_wall 0.1 mm")


def test_radial_grooves_overlapping():
    msg = one_problem(SECTOR.replace('gap = "1.5 mm"', 'angular_period = "4 deg"'))
    assert msg.startswith(f"{R0}: neighbouring grooves overlap at the inner radius 12 mm")


def test_radial_center_inside_outline_needs_inner_radius():
    text = SECTOR.replace('depth = "0.75 mm"', 'depth = "0.75 mm"\ncenter = ["0 mm", "20 mm"]')
    assert one_problem(text) == (f"{R0}: center (0 mm, 20 mm) lies on or inside the outline: give "
                                 f"inner_radius, where the grooves start")
    assert validate(loads(text.replace('center = ["0 mm", "20 mm"]',
                                       'center = ["0 mm", "20 mm"]\ninner_radius = "3 mm"'))) == []


def test_radial_gap_or_angular_period():
    text = SECTOR.replace('gap = "1.5 mm"', 'gap = "1.5 mm"\nangular_period = "10 deg"')
    assert one_problem(text) == "grooves[0]: give gap (at the inner radius) or angular_period, not both"
    assert one_problem(SECTOR.replace('gap = "1.5 mm"\n', '')) == \
        "grooves[0]: radial grooves need gap (at the inner radius) or angular_period"


def test_radial_count_too_large():
    # 16 grooves every 2.5/12 rad span 15 * 11.94 + 4.77 = 183.8 deg > 180 deg
    msg = one_problem(SECTOR.replace('depth = "0.75 mm"', 'depth = "0.75 mm"\ncount = 16'))
    assert msg.startswith(f"{R0}: grooves do not fit: 16 grooves span 183.8")
    assert validate(loads(SECTOR.replace('depth = "0.75 mm"', 'depth = "0.75 mm"\ncount = 15'))) == []


def test_region_outside_outline():
    msg = one_problem(SECTOR.replace('depth = "0.75 mm"', 'depth = "0.75 mm"\nregion = { ymax = "-1 mm" }'))
    assert msg == f"{R0}: no groove fits: its region does not overlap the outline"


def test_empty_region():
    msg = one_problem(BASE.replace('depth = "1 mm"', 'depth = "1 mm"\nregion = { xmin = "5 mm", xmax = "4 mm" }'))
    assert msg == f"{G0}: region is empty (needs xmin < xmax and ymin < ymax)"


# ---------------------------------------------------------------- outlines, symmetry, mesh


def test_sector_radii_and_angle():
    text = SECTOR.replace('outer_radius = "36 mm"', 'outer_radius = "10 mm"').replace('"180 deg"', '"400 deg"')
    assert problems(text) == ["sheet.outer_radius: 10 mm must exceed inner_radius 12 mm",
                              "sheet.angle: 400 deg must lie in (0, 360] deg"]


def test_cut_sector_collinear_circle():
    text = SECTOR.replace('angle = "180 deg"', 'angle = "180 deg"\nouter_circle = [["0 mm", "0 mm"], '
                                                '["1 mm", "1 mm"], ["2 mm", "2 mm"]]')
    assert "sheet.outer_circle: the three points are collinear, they define no circle" in problems(text)


def test_self_intersecting_polygon():
    d = Design(material=preset("pdms"), sheet=Sheet(Polygon(((0, 0), (10, 10), (10, 0), (0, 10))), 2.0))
    (msg,) = validate(d)
    assert msg.startswith("sheet.points: the polygon is not simple: Self-intersection")


def test_symmetry_needs_mirror_symmetric_grooves():
    d = load(example_path("helix_strip"))
    half = Design(material=d.material, sheet=d.sheet, grooves=d.grooves, symmetry=Symmetry(x=True))
    assert validate(half) == ["symmetry.x: the top grooves are not mirror-symmetric about x = 40.2 mm, "
                              "so a half model would be wrong"]
    s2 = load(example_path("movie_s2_strip"))
    quarter = Design(material=s2.material, sheet=s2.sheet, grooves=s2.grooves, symmetry=Symmetry(True, True))
    assert validate(quarter) == []
    cone = load(example_path("cone_sector"))
    bad = Design(material=cone.material, sheet=cone.sheet, grooves=cone.grooves, symmetry=Symmetry(x=True))
    assert validate(bad) == ["symmetry: mirror planes need a rectangle outline, not annulus_sector"]


def test_mesh_sizes_positive():
    assert one_problem(BASE + '\n[mesh]\nsize = "0 mm"') == "mesh.size: 0 mm must be positive"


@pytest.mark.parametrize("value, problem", [
    ("1", "mesh.corner_segments: 1 must be a whole number from 2 to 48 (segments of a rounded corner per 90 deg)"),
    ("100", "mesh.corner_segments: 100 must be a whole number from 2 to 48 (segments of a rounded corner per 90 deg)"),
    ("2.5", "mesh.corner_segments: expected a whole number, got 2.5"),
    ('"6"', "mesh.corner_segments: expected a whole number, got '6'"),
])
def test_corner_segments_a_whole_number_in_range(value, problem):
    assert one_problem(BASE + f"\n[mesh]\ncorner_segments = {value}") == problem
    assert loads(BASE + "\n[mesh]\ncorner_segments = 12").mesh.corner_segments == 12


def test_loading_raises_every_problem_once():
    text = BASE.replace('depth = "1 mm"', 'depth = "3 mm"\nwall_tilt = "60 deg"').replace('"600 s"', '"-1 s"')
    with pytest.raises(DesignError) as info:
        loads(text)
    assert info.value.problems == [f"{G0}: wall_tilt 60 deg closes the groove: bottom width "
                                   f"w - 2 d tan(tilt) = -8.89230 mm <= 0".replace("-8.89230", "-8.89230"[:-1]),
                                   f"{G0}: depth 3 mm >= sheet thickness 2 mm",
                                   "protocol.stages[0].duration: -1 s must be positive"]
    assert str(info.value).startswith("3 problems:\n  - ")


def test_dumped_invalid_design_is_rejected_on_reading():
    d = Design(material=preset("pdms"), sheet=Sheet(Rectangle(25.5, 5.0), 2.0),
               grooves=(GrooveGroup("parallel", "top", 1.5, 2.5, gap=1.5),))
    with pytest.raises(DesignError, match=r"depth 2.5 mm >= sheet thickness 2 mm"):
        loads(dumps(d))


def test_annulus_inner_radius_negative():
    d = Design(material=preset("pdms"), sheet=Sheet(AnnulusSector(-1.0, 10.0, math.pi), 1.0))
    assert validate(d) == ["sheet.inner_radius: -1 mm must not be negative"]


def test_a_length_in_km_is_refused_before_millions_of_grooves_are_built():
    """8.5 million grooves (25.5 km for 25.5 mm) hung `check`: since 0.8.4 the 10 m a design
    may measure refuses the length itself; within it, more than MAX_GROOVES is one line naming
    the count and the likely cause; 2,999 (9 m) are still laid out."""
    from groovemorph.design.layout import MAX_GROOVES, grooves

    assert one_problem(BASE.replace('length = "25.5 mm"', 'length = "25.5 km"')).startswith(
        "sheet.length: 2.55e+07 mm is beyond the 10000 mm (10 m)")
    fine = BASE.replace('length = "25.5 mm"', 'length = "9 m"').replace('width = "1.5 mm"', 'width = "0.05 mm"')
    msg = one_problem(fine.replace('gap = "1.5 mm"', 'gap = "0.1 mm"').replace('depth = "1 mm"', 'depth = "0.05 mm"'))
    assert msg.startswith(G0) and "59,999 grooves" in msg and f"{MAX_GROOVES:,}" in msg and "units" in msg
    assert len(grooves(loads(BASE.replace('length = "25.5 mm"', 'length = "9 m"')))) == 2999   # (9000 - 1.5) // 3


def test_radial_grooves_past_the_cap_are_refused_before_they_are_listed():
    text = BASE.replace('pattern = "parallel"', 'pattern = "radial"\ncenter = ["-1 mm", "2.5 mm"]\ncount = 100000000')
    msg = one_problem(text)
    assert "100,000,000 grooves" in msg


def test_a_switch_width_against_its_stages():
    # reference: the rule SWITCH_WIDTH_MAX_FRACTION = 0.05 of the shortest stage (a 300 s width on
    # 600 s stages kept the boundary dry throughout: the sheet never swelled)
    from groovemorph.design import Protocol, Stage
    from groovemorph.design.validate import _protocol

    stages = (Stage("swell", 600.0), Stage("deswell", 600.0))
    assert _protocol(Protocol(stages, switch_width=30.0)) == []
    assert any("several widths early" in p for p in _protocol(Protocol(stages, switch_width=300.0)))
    assert _protocol(Protocol(stages[:1], switch_width=300.0)) == []     # one stage: no switch


def test_a_long_list_of_grooves_is_shortened():
    # a problem naming 62 grooves listed every index (one line of ~250 characters)
    from groovemorph.design.validate import _index_list

    assert _index_list([0, 3, 5]) == "0, 3, 5"
    assert _index_list(list(range(62))) == "0, 1, 2, 3, 4, 5, 6, 7, ... (62 in all)"


@pytest.mark.parametrize("old, new, where", [
    ('thickness = "2 mm"', 'thickness = "1e300 mm"', "sheet.thickness"),   # a ZeroDivisionError in the section
    ('width = "5 mm"', 'width = "1e12 mm"', "sheet.width"),                 # the mesher crashed (exit 139)
    ('gap = "1.5 mm"', 'gap = "2e4 mm"', "grooves[0].gap"),
])
def test_lengths_beyond_ten_metres_are_refused(old, new, where):
    msg = one_problem(BASE.replace(old, new))
    assert msg.startswith(f"{where}: ") and "mm is beyond the 10000 mm (10 m) a design may measure" in msg


def test_more_groove_groups_than_a_design_may_have_are_one_line():
    # 300 copies of a group took `check` more than 90 s; one group lays out any number of grooves
    group = BASE[BASE.index("[[grooves]]"):BASE.index("[protocol]")]
    text = BASE.replace(group, group * 51)
    msg = one_problem(text)
    assert msg == ("grooves: 51 groove groups, more than the 50 a design may have "
                   "(one group lays out any number of parallel or radial grooves)")

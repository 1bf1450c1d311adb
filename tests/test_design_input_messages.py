"""A group pushed off the outline by its ``offset`` is told where its grooves end up and where
they may go. The layout's words ("8 grooves shifted by 100 mm span 22.5 mm across the lines, the
outline offers 25.5 mm") read as if 22.5 mm fitted into 25.5 mm."""
import re
from pathlib import Path

from groovemorph.examples import example_path

from test_design_validate import G0, R0, SECTOR, one_problem

S2 = Path(example_path("movie_s2_strip")).read_text()


def shifted(text, extra, key='depth = "1 mm"'):
    assert key in text
    return text.replace(key, f"{key}\n{extra}", 1)


def test_offset_far_off_the_strip_says_where_the_grooves_land():
    msg = one_problem(shifted(S2, 'offset = "100 mm"'))
    # 8 grooves of period 3 mm span 22.5 mm about the strip's middle 12.75 + 100 mm
    assert msg == (f"{G0}: grooves do not fit: 8 grooves shifted by 100 mm across the lines reach "
                   f"x = 101.5 to 124 mm, beyond the outline's x = 0 to 25.5 mm (with walls of at least "
                   f"min_wall 0.1 mm at the outline's edges they must stay within x = 0.1 to 25.4 mm)")
    assert "offers" not in msg


def test_offset_just_too_far_names_the_allowed_range():
    msg = one_problem(shifted(S2, 'offset = "1.45 mm"'))
    assert msg == (f"{G0}: grooves do not fit: 8 grooves shifted by 1.45 mm across the lines reach "
                   f"x = 2.95 to 25.45 mm; with walls of at least min_wall 0.1 mm at the outline's edges "
                   f"they must stay within x = 0.1 to 25.4 mm (the outline spans x = 0 to 25.5 mm)")


def test_grooves_along_x_report_y():
    text = S2.replace('angle = "90 deg"', 'angle = "0 deg"').replace('length = "25.5 mm"', 'length = "5 mm"')
    text = text.replace('width = "5 mm"', 'width = "25.5 mm"')
    msg = one_problem(shifted(text, 'offset = "2 mm"'))
    # the offset runs along the normal (sin 0, -cos 0) = -y: the grooves move down by 2 mm
    assert "reach y = -0.5 to 22 mm;" in msg and "within y = 0.1 to 25.4 mm" in msg
    assert "y = -0 " not in msg


def test_inclined_grooves_explain_the_coordinate():
    msg = one_problem(shifted(S2.replace('angle = "90 deg"', 'angle = "60 deg"'), 'offset = "100 mm"'))
    assert re.search(r"reach s = [\d.]+ to [\d.]+ mm, beyond the outline's s = ", msg), msg
    assert msg.endswith("; s = x sin(angle) - y cos(angle) is the position across the lines")


def test_radial_offset_reports_angles():
    msg = one_problem(shifted(SECTOR, 'offset = "200 deg"', key='depth = "0.75 mm"'))
    assert msg.startswith(f"{R0}: grooves do not fit: 14 grooves shifted by 200 deg reach angles 210.025 "
                          f"to 369.975 deg (from the +x axis, seen from the center, at r1 = 12 mm), beyond "
                          f"the outline's angles 0 to 180 deg (with walls of at least min_wall 0.1 mm")
    assert "e-13" not in msg


def test_messages_without_offset_are_left_as_they_were():
    msg = one_problem(shifted(S2, "count = 9"))
    assert msg.startswith(f"{G0}: grooves do not fit: 9 grooves span 25.5 mm across the lines, "
                          f"the outline offers 25.5 mm")


def test_full_circle_offset_only_turns_the_grooves():
    """A full ring of grooves that does not close is told so whatever its offset: an offset
    turns a full circle, it cannot make it fit or not."""
    ring = SECTOR.replace('angle = "180 deg"', 'angle = "360 deg"')
    plain = one_problem(shifted(ring, "count = 40", key='depth = "0.75 mm"'))
    turned = one_problem(shifted(ring, 'count = 40\noffset = "10 deg"', key='depth = "0.75 mm"'))
    assert "between the last and the first" in plain, plain
    assert turned == plain

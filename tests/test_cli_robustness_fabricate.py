"""mould/pack: bad sizes are one-line errors (rc 2), options of the other mould kind are not
silently ignored, and mould --out creates missing folders."""
import pytest

from groovemorph.cli import main
from groovemorph.errors import GroovemorphError
from groovemorph.fabricate.pack import pack_results


def test_mould_creates_missing_parent_folders(tmp_path):
    out = tmp_path / "new" / "dir" / "y.stl"
    assert main(["mould", "movie_s2_strip", "--out", str(out)]) == 0
    assert out.stat().st_size > 0


@pytest.mark.parametrize("args, msg", [
    (["--kind", "stamp", "--wall", "-3 mm"], "--wall: for --kind cast moulds only"),
    (["--kind", "cast", "--margin", "3 mm"], "--margin: for --kind stamp moulds only"),
    (["--kind", "cast", "--wall", "0 mm"], "--wall: '0 mm' must be positive"),
    (["--kind", "cast", "--floor", "-1 mm"], "--floor: '-1 mm' must be positive"),
    (["--kind", "stamp", "--plate-thickness", "0 mm"], "--plate-thickness: '0 mm' must be positive"),
    (["--kind", "stamp", "--stopper-width", "-1 mm"], "--stopper-width: '-1 mm' must be positive"),
    (["--kind", "stamp", "--margin", "-1 mm"], "--margin: '-1 mm' must not be negative"),
])
def test_mould_rejects_bad_sizes(tmp_path, capsys, args, msg):
    out = tmp_path / "m.stl"
    assert main(["mould", "movie_s2_strip", "--out", str(out), *args]) == 2
    assert msg in capsys.readouterr().err
    assert not out.exists()


def test_mould_zero_margin_is_allowed(tmp_path):
    assert main(["mould", "movie_s2_strip", "--out", str(tmp_path / "m.stl"), "--margin", "0 mm"]) == 0


@pytest.mark.parametrize("width", ["0mm", "-5 mm"])
def test_pack_rejects_nonpositive_width(tmp_path, capsys, width):
    # checked before the folder is read: the message is about the width, not "flat points"
    assert main(["pack", str(tmp_path), "--width", width]) == 2
    err = capsys.readouterr().err
    assert f"--width: '{width}' must be positive" in err and "flat" not in err


@pytest.mark.parametrize("width", [0.0, 1e-12, 1e300, "5 mm"])
def test_pack_results_rejects_widths_out_of_range(tmp_path, width):
    # 1e-12 mm reached trimesh ("zero-size array"), 1e300 mm read as "points are flat"
    with pytest.raises(GroovemorphError, match=r"sheet width = .* mm must be a length from 0.001 mm \(1 um\) to 10000 mm"):
        pack_results(tmp_path, width=width)


@pytest.mark.parametrize("args, msg", [
    (["--plate-thickness", "1e12 mm"], "plate_thickness = 1e+12 mm is beyond the 10000 mm"),   # a broken 90 mm^3 STL
    (["--stopper-width", "1e-12 mm"], "stopper_width = 1e-12 mm is below the 0.001 mm"),      # the stoppers vanished
    (["--corner-radius", "1e-300 mm"], "corner_radius = 1e-300 mm is below the 0.001 mm (1 um) smallest feature; 0 for none"),
])
def test_mould_sizes_out_of_range_are_refused(tmp_path, capsys, args, msg):
    assert main(["mould", "movie_s2_strip", "--out", str(tmp_path / "m.stl"), *args]) == 2
    assert msg in capsys.readouterr().err


def test_an_empty_option_value_is_refused_not_read_as_the_default(tmp_path, capsys):
    # --plate-thickness '' (a shell variable that was not set) made the 3 mm default silently
    assert main(["mould", "movie_s2_strip", "--out", str(tmp_path / "m.stl"), "--plate-thickness", ""]) == 2
    assert "--plate-thickness: '' is not a number followed by its unit" in capsys.readouterr().err
    assert not (tmp_path / "m.stl").exists()

"""``groovemorph check``: exit 0 and the normalised design for every example, exit 2 with every
problem (one line each, no traceback) for a bad file."""
import json
import math
import tomllib

import pytest

from groovemorph.cli import main
from groovemorph.design import load, loads
from groovemorph.examples import example_path, list_examples

FAMILIES = {"movie_s2_strip", "pasta_strip", "fig3_strip", "helix_strip", "cone_sector", "cone_sector_cut",
            "rose", "cup", "frangipani", "wing", "ring", "saddle", "twist"}


def test_every_paper_family_has_an_example():
    assert FAMILIES <= set(list_examples())


@pytest.mark.parametrize("name", sorted(FAMILIES))
def test_check_passes_on_examples(name, capsys):
    assert main(["check", str(example_path(name))]) == 0
    out = capsys.readouterr().out
    assert loads(out) == load(example_path(name))          # the printed TOML is the design itself
    assert "# summary" in out and "mm^3" in out


def test_check_movie_s2_summary_json(capsys):
    assert main(["check", "movie_s2_strip", "--json"]) == 0   # a built-in example by name
    data = json.loads(capsys.readouterr().out)
    # 25.5 * 5 * 2 - 8 * 1.5 * 1 * 5 = 195 mm^3
    assert data["summary"]["volume_mm3"] == pytest.approx(195.0, rel=1e-12)
    # the 2D section's 16 corners rounded by 0.1 mm as a 6-segment polyline each add
    # r^2 (1 - 3 sin 15 deg) = 2.23543e-3 mm^2 of solid over the 5 mm width
    r2 = 0.1 ** 2 * (1 - 3 * math.sin(math.radians(15)))
    assert data["summary"]["section_volume_mm3"] == pytest.approx(195.0 + 16 * 5.0 * r2, rel=1e-12)
    assert data["summary"]["corner_radius_mm"] == 0.1
    assert data["summary"]["groups"] == [{"group": 0, "side": "top", "pattern": "parallel", "grooves": 8,
                                          "period_mm": 3.0}]
    assert data["design"]["sheet"] == {"outline": "rectangle", "length": "25.5 mm", "width": "5 mm",
                                       "thickness": "2 mm"}


def test_check_normalises_units(tmp_path, capsys):
    text = example_path("fig3_strip").read_text().replace('"21.5 mm"', '"2.15 cm"').replace('"90 deg"', '"1.5707963267948966 rad"')
    (tmp_path / "d.toml").write_text(text)
    assert main(["check", str(tmp_path / "d.toml")]) == 0
    data = tomllib.loads(capsys.readouterr().out)
    assert data["sheet"]["length"] == "21.5 mm" and data["grooves"][0]["angle"] == "90 deg"


def test_check_bad_design_exit_2_lists_all(tmp_path, capsys):
    text = example_path("movie_s2_strip").read_text().replace('depth = "1 mm"', 'depth = "2 mm"') \
        .replace('width = "5 mm"', 'width = "5"').replace('name = "pdms"', 'name = "pdmss"')
    (tmp_path / "bad.toml").write_text(text)
    assert main(["check", str(tmp_path / "bad.toml")]) == 2
    cap = capsys.readouterr()
    assert cap.out == "" and "Traceback" not in cap.err
    assert cap.err.startswith("error: 3 problems:")
    for msg in ("unknown material 'pdmss'; did you mean 'pdms'?", "sheet.width: '5' has no unit",
                "grooves[0] (top, parallel): depth 2 mm >= sheet thickness 2 mm"):
        assert msg in cap.err


def test_check_refuses_rounded_corners_a_design_without_section(tmp_path, capsys):
    """[mesh] corner_radius on a design whose every mesh is 3D (inclined grooves: no 2D section)
    is refused by check as by mesh and simulate (mesh_3d keeps sharp corners), exit 2; on a
    section it passes (a 2D run rounds them)."""
    text = example_path("helix_strip").read_text() + '\n[mesh]\ncorner_radius = "0.2 mm"\n'
    (tmp_path / "h.toml").write_text(text)
    assert main(["check", str(tmp_path / "h.toml")]) == 2
    err = capsys.readouterr().err
    assert "mesh.corner_radius: rounded groove corners are built in 2D sections only" in err
    assert main(["mesh", str(tmp_path / "h.toml"), "--out", str(tmp_path / "m")]) == 2
    assert "mesh.corner_radius: rounded groove corners are built in 2D sections only" in capsys.readouterr().err
    assert main(["check", "movie_s2_strip"]) == 0   # its 0.1 mm corners: a section


def test_check_missing_file(tmp_path, capsys):
    assert main(["check", str(tmp_path / "none.toml")]) == 2
    assert "no such file" in capsys.readouterr().err


def test_repository_examples_folder_is_the_package_data():
    # examples/ at the top of the repository holds links to src/groovemorph/examples (one source)
    from pathlib import Path

    top = Path(__file__).resolve().parents[1] / "examples"
    if not top.is_dir():
        pytest.skip("not a source checkout")
    for name in list_examples():
        assert (top / f"{name}.toml").resolve() == example_path(name).resolve()
    assert (top / "rose.svg").resolve() == example_path("rose").with_suffix(".svg").resolve()
    assert (top / "README.md").is_file()

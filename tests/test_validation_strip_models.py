"""The strip models of the validation suite: Fig. 3B's 2D section in plane strain and with a
free width (quick mode, coarse mesh), and the 3D quarter strips the 3D rows take their strip
curvatures from (strip_3d_run's choice of model, without running it)."""
import json

import pytest

from groovemorph.cli import main
from groovemorph.validation.cases_strips import _example, strip_3d_run


class _Recorder:
    """A Context stand-in that records what strip_3d_run would simulate."""

    def simulate3d(self, design, settings, label):
        self.design, self.settings, self.label = design, settings, label
        return {"status": "ok"}


@pytest.mark.parametrize("name, quarter", [("fig3_strip", True), ("helix_strip", False)])
def test_strip_3d_run_takes_the_smallest_model_the_grooves_allow(name, quarter):
    ctx = _Recorder()
    strip_3d_run(ctx, _example(name), "label", 0.5, 0.25)
    assert (ctx.design.mesh.size, ctx.design.mesh.groove_size) == (0.5, 0.25)
    assert ctx.settings.dim == 3
    sym = ctx.design.symmetry
    assert (sym.x and sym.y) is quarter, "beta = 90 deg grooves: quarter model; inclined ones: no mirror in y"


@pytest.mark.slow
def test_fig3b_free_width_bends_more_than_plane_strain(tmp_path, capsys):
    """Reference: the 3D strip (docs/convergence.md, 'Session 18': kappa_b(56 s) 0.072-0.076 /mm
    on 26k-63k dofs) bends more than the plane-strain section (0.045); the free width, which lets
    the section swell and bend across the width, must move toward it (0.053 on the full mode's
    mesh) -- and in the quick mode it gives the verdict."""
    out = tmp_path / "v"
    rc = main(["validate", "--quick", "--out", str(out), "--json", "--only", "fig3b-kappa56"])
    row = json.loads(capsys.readouterr().out)["cases"][0]
    assert rc == 0 and row["status"] in ("match", "differs"), row
    m = row["numbers"]["models"]
    ps, free = m["2D plane strain"]["kappa_56s_per_mm"], m["2D free width"]["kappa_56s_per_mm"]
    assert free > 1.05 * ps, (free, ps)
    assert row["numbers"]["verdict_by"] == "2D free width"
    assert row["numbers"]["kappa_56s_per_mm"] == free
    meshes = [r["mesh"] for r in row["runs"]]
    assert meshes[0].startswith("2D plane strain") and meshes[1].startswith("2D free width"), meshes

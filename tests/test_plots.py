"""`rollsweep plot figN`: every figure is drawn, in PNG and PDF, from archives of the right kind."""
import numpy as np
import pytest
from click.testing import CliRunner

from rollsweep import low_speed_limit
from rollsweep.cli import main
from rollsweep.science import theory
from rollsweep.sweeps import archive
from rollsweep.sweeps.driver import run_sweep
from rollsweep.sweeps.spec import parse_spec
from rollsweep.sweeps.tasks import CaseRecord


@pytest.fixture(scope="module")
def synthetic(tmp_path_factory):
    """An archive of PB friction curves (no solving): lam x W x k x V0, plus pull-off cases with widths."""
    spec = parse_spec("grid:\n  - {lam: [0.1, 3], k: [0.001, 0.1], W: [0.1, -0.1, 1], V0: {logspace: [-5, 1, 16]}}\n"
                      "  - {lam: [0.1, 3], k: 0.001, W: pulloff, V0: {logspace: [-3, 3, 7]}}\n"
                      "store: {fields: []}\n")
    path = tmp_path_factory.mktemp("plots") / "synthetic.h5"
    archive.create(path, spec)
    records = []
    for case in spec.cases:
        lam, k, W, V0 = case.params
        load = -1.7 if W == "pulloff" else W
        F = float(theory.friction_star(V0, lam, load, k, 0.3 + 0.1 * (W == 1)))
        records.append(CaseRecord(case.key, "ok", "", {"FT_star": F, "converged": True, "W": load,
                                                      "pulloff": W == "pulloff", "x_leading": 1.0 + 0.01 * V0 ** 0.1,
                                                      "x_trailing": -1.0}))
    archive.commit(path, records)
    return path


@pytest.fixture(scope="module")
def with_fields(tmp_path_factory):
    spec = parse_spec("grid: {lam: 0.5, k: 0.01, W: [0.5, -0.1], V0: [1, 100]}\n")
    path = tmp_path_factory.mktemp("plots") / "fields.h5"
    assert run_sweep(spec, path, jobs=1, progress=False).exit_code == 0
    return path


# fig3 is drawn by test_fig3_draws_the_curves_with_lines_of_the_fitted_alpha (its eq. 21 lines solve the
# low-speed limit of every curve, too slow for this archive of 14 groups)
@pytest.mark.parametrize("figure", [pytest.param("fig5", marks=pytest.mark.slow),
                                    pytest.param("fig6", marks=pytest.mark.slow),
                                    pytest.param("fig7", marks=pytest.mark.slow), "fig8"])
def test_figures_from_an_archive(figure, synthetic, tmp_path):
    out = tmp_path / f"{figure}.png"
    result = CliRunner().invoke(main, ["plot", figure, str(synthetic), "-o", str(out)])
    assert result.exit_code == 0, result.stderr
    assert out.stat().st_size > 5000 and out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize("suffix, magic", [(".pdf", b"%PDF"), (".svg", b"<?xml")])
def test_the_format_follows_the_extension(suffix, magic, synthetic, tmp_path):
    out = tmp_path / f"fig8{suffix}"
    assert CliRunner().invoke(main, ["plot", "fig8", str(synthetic), "-o", str(out)]).exit_code == 0
    assert out.read_bytes()[:len(magic)] == magic


def test_fig2_draws_the_stored_fields(with_fields, tmp_path, synthetic):
    out = tmp_path / "fig2.png"
    result = CliRunner().invoke(main, ["plot", "fig2", str(with_fields), "-o", str(out)])
    assert result.exit_code == 0 and out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    no_fields = CliRunner().invoke(main, ["plot", "fig2", str(synthetic), "-o", str(tmp_path / "x.png")])
    assert no_fields.exit_code == 2 and "no stored P and U fields" in no_fields.stderr


@pytest.mark.parametrize("figure", ["fig4", "fig9"])
def test_theory_figures_need_no_archive(figure, tmp_path, synthetic):
    out = tmp_path / f"{figure}.png"
    assert CliRunner().invoke(main, ["plot", figure, "-o", str(out)]).exit_code == 0 and out.exists()
    extra = CliRunner().invoke(main, ["plot", figure, str(synthetic), "-o", str(out)])
    assert extra.exit_code == 2 and "theory alone" in extra.stderr


def test_plot_errors(tmp_path, synthetic):
    missing = CliRunner().invoke(main, ["plot", "fig3", "-o", str(tmp_path / "a.png")])
    assert missing.exit_code == 2 and "configs/fig3.yaml" in missing.stderr
    fmt = CliRunner().invoke(main, ["plot", "fig3", str(synthetic), "-o", str(tmp_path / "a.gif")])
    assert fmt.exit_code == 2 and "unknown format '.gif'" in fmt.stderr
    nothing = CliRunner().invoke(main, ["plot", "fig3", str(tmp_path / "none.h5"), "-o", str(tmp_path / "a.png")])
    assert nothing.exit_code == 2 and "no such archive" in nothing.stderr
    assert not list(tmp_path.glob("a.*"))


def test_fig3_draws_the_curves_with_lines_of_the_fitted_alpha(tmp_path):
    from rollsweep.plotting.figures import fig3

    spec = parse_spec("grid: {lam: 3, k: 0.001, W: 0.1, V0: {logspace: [-5, 1, 16]}}\nstore: {fields: []}\n")
    path = tmp_path / "one.h5"
    archive.create(path, spec)
    archive.commit(path, [CaseRecord(c.key, "ok", "", {"converged": True, "W": 0.1, "FT_star": float(
        theory.friction_star(c.params[3], 3.0, 0.1, 0.001, 0.3))}) for c in spec.cases])
    out = tmp_path / "fig3.png"
    result = CliRunner().invoke(main, ["plot", "fig3", str(path), "-o", str(out)])
    assert result.exit_code == 0 and out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", result.stderr
    fig = fig3(path)
    labels = [line.get_label() for ax in fig.axes for line in ax.get_lines()]
    exact = [label for label in labels if label.startswith("eq. 21")]
    # eq. 21 is drawn with the exact alpha of the low-speed limit of the BEM (not the fit of the PB data)
    assert exact == [rf"eq. 21, $\alpha = {low_speed_limit(3.0, 0.001, 0.1).alpha_low:.4g}$ (exact)"]
    assert np.isfinite(fig.axes[0].get_ylim()).all()
    # the PB lines stop below 1.5 times the curve's peak instead of running off the panel
    top = max(line.get_ydata().max() for line in fig.axes[0].get_lines() if line.get_label().startswith("$W"))
    assert all(line.get_ydata().max() <= 1.5 * top for line in fig.axes[0].get_lines())


def test_a_figure_says_when_its_archive_is_not_the_figures_sweep(synthetic, tmp_path):
    """fig6 from an archive of two lam values: drawn, with a one-line note; fig8 without pull-off cases: a note."""
    result = CliRunner().invoke(main, ["plot", "fig8", str(synthetic), "-o", str(tmp_path / "a.png")])
    assert result.exit_code == 0 and "note:" not in result.stderr
    from rollsweep.plotting.figures import draw

    spec = parse_spec("grid: {lam: 3, k: 0.001, W: -1, V0: {logspace: [-3, 1, 5]}}\nstore: {fields: []}\n")
    path = tmp_path / "tensile.h5"
    archive.create(path, spec)
    archive.commit(path, [CaseRecord(c.key, "ok", "", {"converged": True, "W": -1.0, "FT_star": 1.0, "x_leading": 1.0,
                                                      "x_trailing": -1.0}) for c in spec.cases])
    notes = draw("fig8", path).notes
    assert len(notes) == 1 and "no pull-off cases" in notes[0]
    result = CliRunner().invoke(main, ["plot", "fig8", str(path), "-o", str(tmp_path / "b.png")])
    assert result.exit_code == 0 and result.stderr.count("\n") == 1 and result.stderr.startswith("note: ")


def test_a_crowded_panel_gets_a_note(tmp_path):
    from rollsweep.plotting.figures import MAX_CURVES, draw

    loads = [0.1 * (n + 1) for n in range(MAX_CURVES + 1)]
    spec = parse_spec(f"grid: {{lam: 1, k: 0.001, W: {loads}, V0: [0.001, 0.01]}}\nstore: {{fields: []}}\n")
    path = tmp_path / "many.h5"
    archive.create(path, spec)
    archive.commit(path, [CaseRecord(c.key, "ok", "", {"converged": True, "W": c.params[2], "FT_star": c.params[3]})
                          for c in spec.cases])
    notes = draw("fig3", path).notes
    assert len(notes) == 1 and f"up to {MAX_CURVES + 1} curves a panel on lam = 1 of fig3" in notes[0], notes


def test_alpha_lam_draws_alpha_and_the_peak_and_prefers_the_stored_fit(tmp_path):
    """alpha-lam from PB curves of a known alpha: without a stored table it fits (and says how to add the exact
    alpha); with the table of fit-alpha it draws that, and the fitted alpha is the one that made the curves."""
    from rollsweep.plotting.figures import stored_or_fitted_alphas

    spec = parse_spec("grid: {lam: [3, 30, 100], k: 0.001, W: 0.1, V0: {logspace: [-4, 0, 17]}}\nstore: {fields: []}\n")
    path = tmp_path / "alpha-lam.h5"
    archive.create(path, spec)
    archive.commit(path, [CaseRecord(c.key, "ok", "", {"FT_star": float(theory.friction_star(
        c.params[3], c.params[0], 0.1, 0.001, 0.25)), "converged": True, "W": 0.1, "pulloff": False})
        for c in spec.cases])
    out = tmp_path / "alpha-lam.png"
    first = CliRunner().invoke(main, ["plot", "alpha-lam", str(path), "-o", str(out)])
    assert first.exit_code == 0, first.stderr
    assert "run 'rollsweep fit-alpha" in first.stderr and out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert CliRunner().invoke(main, ["fit-alpha", str(path), "--no-exact"]).exit_code == 0
    notes = []
    stored = stored_or_fitted_alphas(path, "alpha-lam", notes)
    assert not notes and sorted(f.lam for f in stored) == [3.0, 30.0, 100.0]
    assert all(f.alpha_pb == pytest.approx(0.25, rel=1e-6) for f in stored)
    second = CliRunner().invoke(main, ["plot", "alpha-lam", str(path), "-o", str(out)])
    assert second.exit_code == 0 and "fit-alpha" not in second.stderr

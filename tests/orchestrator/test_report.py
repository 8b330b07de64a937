"""Reports of recorded runs: per-run figures and statistics, the random-vs-groups comparison."""

import pytest

from orchestrator.report import compare_runs, write_run_report
from orchestrator.run import RunConfig, run
from orchestrator.statistics import run_stats

DURATION = 1500.0


@pytest.fixture(scope="module")
def runs(build_fmu, tmp_path_factory):
    for name in ("waves", "hull", "mooring"):
        fmu_dir = build_fmu(name).parent
    out = tmp_path_factory.mktemp("runs")
    return {waves: run(RunConfig(waves=waves, duration=DURATION, out=out / waves, fmu_dir=fmu_dir)).parent
            for waves in ("random", "groups")}


def test_run_report_writes_figures_and_statistics(runs):
    files = write_run_report(runs["groups"])
    assert [f.name for f in files] == ["waves.png", "motions.png", "tensions.png", "stats.md"]
    assert all(f.stat().st_size > 10_000 for f in files[:3])
    text = (runs["groups"] / "stats.md").read_text()
    surge = run_stats(runs["groups"], ["surge"])["surge"]
    assert "| gom/groups/seed 1 | surge |" in text and f"{surge.std:.4g}" in text
    assert text.count("| tension_") == 12


def test_comparison_checks_the_findings_on_the_numbers(runs, tmp_path):
    text = compare_runs([runs["random"], runs["groups"]], tmp_path)
    assert (tmp_path / "report.md").read_text() == text
    for name in ("compare_gom.png", "waves_gom.png", "motions_gom_random.png", "tensions_gom_groups.png"):
        assert (tmp_path / name).stat().st_size > 10_000, name
    stats = {w: run_stats(d, ["surge"])["surge"] for w, d in runs.items()}
    verdict = "holds" if stats["groups"].slow_std > stats["random"].slow_std else "does NOT hold"
    assert (f"slow-drift surge std {stats['random'].slow_std:.2f} -> {stats['groups'].slow_std:.2f} m ({verdict})"
            in text)
    assert "3. The effect of wave groups" in text and "not checked: needs random and grouped runs of both cases" in text

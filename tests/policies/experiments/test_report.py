"""`twin report` trains its plans through the experiment engine and writes docs/results/report.md and its
figures from the numbers of its runs."""

import json
import shutil

from tests.helpers import REPO, run_twin


def test_the_report_renders_from_its_numbers(tmp_path):
    runs = tmp_path / "runs"
    runs.mkdir()
    shutil.copyfile(REPO / "docs" / "results" / "report" / "report.json", runs / "report.json")
    out = tmp_path / "docs" / "results.md"
    run_twin("report", "--render-only", "--runs", str(runs), "--out", str(out), check=True)
    text = out.read_text()
    results = json.loads((runs / "report.json").read_text())
    for name, run in results["runs"].items():
        assert f"| {name} | {run['scenario']} |" in text and f"| {run['trained_steps']} |" in text
    for section in ("## Reaching: anticipatory centering", "## Home assistant", "## Hallway", "## Intent recognition"):
        assert section in text
    for figure in ("reaching-centering", "home-completion", "reaching-learning-curves"):
        assert (out.parent / "results" / f"{figure}.png").stat().st_size > 10_000
        assert f"](results/{figure}.png)" in text
    # the observations are worked out from the numbers: the first reaching agent's touches
    first = next(n for n in results["reaching"] if n in results["runs"])
    assert f"- {first}: touches {results['reaching'][first]['0.5']['targets_touched']:.1f} targets" in text


def test_the_reports_runs_are_three_plans_one_per_scenario():
    from policies.experiments.report import SIZES, _report_name, report_plans

    for size in SIZES:
        found = {plan.scenario: plan for plan in report_plans(size)}
        assert sorted(found) == ["hallway", "home", "reaching"]
        names = sorted(_report_name(plan, run) for plan in found.values() for run in plan.runs())
        assert names == ["hallway-ppo", "home-ppo", "home-ppo-no-intent", "reaching-ppo", "reaching-ppo-no-intent",
                         "reaching-sac", "reaching-sac-no-intent"]
        for (scenario, algo), steps in SIZES[size].steps.items():
            assert found[scenario].budget[algo] == steps
        assert all(run.train["warm_start"] == (plan.scenario == "reaching")
                   for plan in found.values() for run in plan.runs())
    # a folder belongs to one plan: the sizes are different experiments
    assert {p.fingerprint() for p in report_plans("full")}.isdisjoint(p.fingerprint() for p in report_plans("quick"))

"""The write-up says where a slope short of the study's points, and when there is nothing to extrapolate."""

from policies.experiments import plan as plans
from policies.experiments.writeup import KEPT, _trend, keep_below
from tests.helpers import REPO

CI_PLAN = (REPO / "configs" / "experiments" / "reaching-centering-ci.toml").read_text()


def _entry(slope, ci, final_return=1.0):
    return {"regression": {"slope": slope, "slope_ci": ci}, "final_return": {"mean": final_return, "ci": [0, 2]}}


def test_a_significant_slope_is_extrapolated_to_the_studys_over_its_interval():
    plan = plans.from_text(CI_PLAN.replace("ppo = 600", "ppo = 40_000"))
    text = _trend(plan, "ppo", _entry(0.002, [0.001, 0.004]))
    # 40,000 x 0.074 / 0.002 = 1.48 M; over the CI 0.74 M (0.004) to 2.96 M (0.001)
    assert "at about 1.5 M steps (0.74 M to 3 M over the slope's 95 % CI; the study trained 4 M)" in text


def test_a_slope_whose_interval_holds_zero_has_no_trend():
    plan = plans.from_text(CI_PLAN)
    text = _trend(plan, "sac-intent=no", _entry(-0.01, [-0.1, 0.08], final_return=-0.25))
    assert text.startswith("- sac-intent=no: no trend to extrapolate")
    assert "final return -0.25 against the study's 48.49" in text and "2,000,000 steps" in text


def test_at_the_studys_budget_there_is_nothing_to_point_to():
    plan = plans.from_text(CI_PLAN.replace("ppo = 600", "ppo = 4_000_000"))
    assert _trend(plan, "ppo", _entry(0.05, [0.01, 0.09])) is None
    assert _trend(plans.from_text(CI_PLAN), "ppo", {"regression": None, "final_return": None}) is None


def test_a_render_keeps_what_the_page_holds_below_the_kept_line():
    before = f"# old analysis\n\n{KEPT}\n\n# Hallway\n\nnumbers\n"
    assert keep_below("# new analysis\n", before) == f"# new analysis\n\n{KEPT}\n\n# Hallway\n\nnumbers\n"
    assert keep_below("# new analysis\n", "# old analysis\n") == "# new analysis\n"

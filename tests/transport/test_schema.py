"""The protocol's JSON Schemas: what docs/protocol/schemas/ holds is what the code makes, and a scenario's
decision schema accepts exactly what the twin accepts from an external policy. (Real traffic of every
scenario is validated against them in test_external_client.py.)"""

import json

import jsonschema
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tests.helpers import REPO, run_twin
from twin import scenarios
from twin.errors import TwinError
from twin.scenarios.schemas import all_schemas

SHIPPED = REPO / "docs" / "protocol" / "schemas"


def test_the_documented_schemas_are_the_generated_ones():
    generated = all_schemas()
    shipped = {p.relative_to(SHIPPED).as_posix(): json.loads(p.read_text()) for p in SHIPPED.rglob("*.json")}
    assert shipped == generated, "docs/protocol/schemas/ is stale: twin protocol schema --out docs/protocol/schemas"


def test_every_schema_is_a_valid_draft_2020_12_schema():
    for schema in all_schemas().values():
        jsonschema.Draft202012Validator.check_schema(schema)


def _accepted_by_the_twin(scenario, outputs) -> bool:
    cls = scenarios.get(scenario)
    try:
        cls.controller(cls.configure(None)).external_decision(outputs)
    except TwinError:
        return False
    return True


def _valid(scenario, outputs) -> bool:
    schema = all_schemas([scenario])[f"{scenario}/policy-step-reply.schema.json"]
    message = {"v": 1, "type": "outputs", "run": "r", "tick": 1, "outputs": outputs}
    return jsonschema.Draft202012Validator(schema).is_valid(message)


# What a client might send in a JSON number's place: numbers, integral floats, fractions, and mistakes.
ODD = st.booleans() | st.none() | st.text(max_size=3) | st.just("2")


def index(high: int):
    return st.integers(-2, high + 2) | st.integers(-2, high + 2).map(float) | st.floats(-2, high + 2) | ODD


@settings(max_examples=300, deadline=None)
@given(st.one_of(
    st.fixed_dictionaries({"torque": st.lists(st.floats(-20, 20) | st.integers(-20, 20) | ODD, max_size=5)}),
    st.fixed_dictionaries({"torque": st.lists(st.floats(-8, 8, allow_nan=False), min_size=4, max_size=4)}),
    st.fixed_dictionaries({"torque": ODD}), st.fixed_dictionaries({})))
def test_reaching_schema_accepts_what_the_twin_accepts(outputs):
    assert _valid("reaching", outputs) == _accepted_by_the_twin("reaching", outputs)


@settings(max_examples=300, deadline=None)
@given(st.fixed_dictionaries({"sound": index(6), "motion": index(4)}))
def test_hallway_schema_accepts_what_the_twin_accepts(outputs):
    assert _valid("hallway", outputs) == _accepted_by_the_twin("hallway", outputs)


@settings(max_examples=200, deadline=None)
@given(st.fixed_dictionaries({"action": index(20)}))
def test_home_schema_accepts_what_the_twin_accepts(outputs):
    assert _valid("home", outputs) == _accepted_by_the_twin("home", outputs)


@pytest.mark.parametrize("scenario, size", [("reaching", 33), ("hallway", 508), ("home", 52)])
def test_a_step_query_carries_the_scenarios_observation(scenario, size):
    schema = all_schemas([scenario])[f"{scenario}/policy-step.schema.json"]
    assert schema["properties"]["inputs"]["properties"]["observation"]["minItems"] == size


def test_the_cli_prints_one_and_names_the_schemas_for_an_unknown_one():
    printed = run_twin("protocol", "schema", "reaching/policy-step-reply", check=True)
    assert json.loads(printed.stdout)["$id"] == "urn:twin:protocol:1:reaching-policy:step-reply"
    wrong = run_twin("protocol", "schema", "reaching/nope")
    assert wrong.returncode == 1 and "no schema named 'reaching/nope'; the schemas: init, step" in wrong.stderr
    assert "Traceback" not in wrong.stderr

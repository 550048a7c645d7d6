"""The code in the docs a stranger implements a client from is valid: every Python block compiles and
every JSON example parses (with `…` standing for elided numbers); every relative link leads to a file."""

import json
import re
from urllib.parse import unquote

import pytest

from tests.helpers import REPO

DOCS = ["README.md", "docs/protocol.md", "docs/can.md", "docs/scenarios.md", "docs/deployment.md",
        "docs/ros2.md", "docs/user-models.md"]


@pytest.mark.parametrize("doc", DOCS)
def test_the_code_blocks_are_valid(doc):
    text = (REPO / doc).read_text()
    for i, block in enumerate(re.findall(r"```python\n(.*?)```", text, re.S)):
        compile(block, f"{doc} python block {i}", "exec")
    for block in re.findall(r"```json\n(.*?)```", text, re.S):
        for line in filter(str.strip, block.splitlines()):
            json.loads(line.replace("…", "0"))


def test_the_robots_page_is_what_the_urdfs_say():
    from twin.robots.describe import robots_page

    assert (REPO / "docs" / "robots.md").read_text() == robots_page(), \
        "docs/robots.md is stale: twin protocol model --out docs/robots.md"


def test_the_user_models_page_is_what_the_scenarios_declare():
    from twin import scenarios
    from twin.fmu.contract import splice

    text = (REPO / "docs" / "user-models.md").read_text()
    expected = text
    for name in ("reaching", "hallway", "home"):
        expected = splice(expected, scenarios.get(name).contract())
    assert text == expected, "docs/user-models.md is stale: twin fmu contract --docs docs/user-models.md"


def test_the_hallway_camera_is_documented_as_the_code_has_it():
    from twin.people.skeleton import NAMES
    from twin.sensors.camera import PinholeCamera

    text = (REPO / "docs" / "scenarios.md").read_text()
    assert ", ".join(f"{i} `{n}`" for i, n in enumerate(NAMES)) in text
    c = PinholeCamera()
    assert f"a {c.width} × {c.height} pinhole (fx = fy = {c.fx:g}," in text and f"cx = {c.cx:g}, cy = {c.cy:g} px" \
        in " ".join(text.split())


@pytest.mark.parametrize("doc", ["README.md", *sorted(str(p.relative_to(REPO)) for p in (REPO / "docs").rglob("*.md"))])
def test_the_relative_links_lead_to_files(doc):
    """A link to a write-up, figure or script that was never committed (or was renamed) is found here."""
    text = re.sub(r"```.*?```", "", (REPO / doc).read_text(), flags=re.S)  # code blocks hold commands, not links
    broken = []
    for target in re.findall(r"\]\(<?([^)\s>]+)>?(?:\s+\"[^\"]*\")?\)", text):
        path = unquote(target.split("#")[0].split("?")[0])
        if re.match(r"[a-z][a-z0-9+.-]*:", target) or not path:  # a URL, or an anchor in the page itself
            continue
        base = REPO if path.startswith("/") else (REPO / doc).parent  # "/..." is the repository's root
        if not (base / path.lstrip("/")).exists():
            broken.append(target)
    assert not broken, f"{doc} links to missing files: {broken}"

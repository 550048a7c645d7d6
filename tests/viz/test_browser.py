"""A real headless Chromium draws each twin: the live Meshcat view and the HTML replay."""

import re
import subprocess
import sys
import time

import numpy as np
import pytest

from tests.helpers import REPO
from tests.viz.browser import Browser
from twin.scenarios.hallway.world import HallwayWorld
from twin.scenarios.home.world import HomeWorld
from twin.scenarios.reaching.world import ReachingWorld


def orange(image):
    """The arm's segments: nothing else in the reaching scene is that hue."""
    r, g, b = image[..., 0], image[..., 1], image[..., 2]
    return (r > 150) & (g > 50) & (g < 150) & (b < 80) & (r - b > 120)


def teal(image):
    """The mobile robot's body."""
    r, g, b = image[..., 0], image[..., 1], image[..., 2]
    return (r < 80) & (g > 120) & (b > 140) & (abs(g - b) < 60)


def not_sky(image):
    """Anything but Meshcat's blue background gradient: floor, walls, furniture, bodies."""
    r, g, b = image[..., 0], image[..., 1], image[..., 2]
    return ~((b > r + 60) & (b > g + 10))


# scenario -> (robot class, (mask, fewest pixels) the view must show)
SCENES = {
    "reaching": (ReachingWorld, [(orange, 300), (not_sky, 0.2)]),
    "hallway": (HallwayWorld, [(teal, 50), (not_sky, 0.25)]),
    "home": (HomeWorld, [(teal, 15), (not_sky, 0.15)]),
}


def check_view(browser: Browser, scenario: str) -> None:
    robot, expectations = SCENES[scenario]
    dx, dy, dz = robot.camera_view
    camera = browser.evaluate("[viewer.camera.position.x, viewer.camera.position.y, viewer.camera.position.z]")
    np.testing.assert_allclose(camera, [dx, dz, -dy], atol=1e-6)  # Meshcat is y-up
    assert browser.evaluate("viewer.scene_tree.find(['Grid']).object.visible") is False
    # The robot moves: its pixels are counted on a few frames, so one edge-on pose does not hide it.
    images = []
    for _ in range(5):
        images.append(browser.screenshot())
        time.sleep(0.2)
    for mask, fewest in expectations:
        count = max(int(np.count_nonzero(mask(image))) for image in images)
        if fewest < 1:
            fewest *= images[0].shape[0] * images[0].shape[1]
        assert count > fewest, f"{mask.__name__}: {count} pixels, expected more than {fewest:.0f}"


@pytest.mark.parametrize("scenario", SCENES)
def test_live_view_draws_the_twin(user_fmu, scenario):
    run = subprocess.Popen([sys.executable, "-m", "twin_cli", "run", scenario, "--viz", "--realtime",
                            "--steps", "20000"],
                           cwd=REPO, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    try:
        url = None
        deadline = time.time() + 60
        while url is None and time.time() < deadline:
            match = re.search(r"Meshcat live view: (http://127\.0\.0\.1:\d+/static/)", run.stderr.readline())
            url = match.group(1) if match else None
        assert url, "no live view URL"
        with Browser() as browser:
            browser.open(url)
            # The scene, then a second of the run's updates.
            browser.wait_for("viewer.num_messages_received > 0")
            first = browser.evaluate("viewer.num_messages_received")
            browser.wait_for(f"viewer.num_messages_received > {first} + 20")
            check_view(browser, scenario)
        assert run.poll() is None, "the run ended before the browser looked"
    finally:
        run.terminate()
        run.wait(30)


@pytest.mark.parametrize("scenario", SCENES)
def test_html_replay_draws_the_twin(tmp_path, user_fmu, scenario):
    replay = tmp_path / "replay.html"
    subprocess.run([sys.executable, "-m", "twin_cli", "run", scenario, "--steps", "200", "--html", str(replay)],
                   cwd=REPO, check=True, capture_output=True)
    with Browser() as browser:
        browser.open(replay.as_uri())
        browser.wait_for("viewer.animator.actions.length > 0")  # the animation is the file's last command
        browser.wait_for("viewer.animator.mixer.time > 0.5")
        check_view(browser, scenario)

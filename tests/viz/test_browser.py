"""A real headless Chromium draws the twin: the live Meshcat view and the HTML replay."""

import re
import shutil
import subprocess
import sys
import time

import numpy as np
from PIL import Image

from tests.helpers import REPO

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--use-gl=swiftshader", "--enable-unsafe-swiftshader",
         "--no-first-run", "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--window-size=800,600"]


def screenshot(url, path, profile, wait_ms=8000):
    assert CHROMIUM, "Chromium is not installed: apt-get install chromium (see README)"
    path.unlink(missing_ok=True)
    subprocess.run([CHROMIUM, *FLAGS, f"--user-data-dir={profile}", f"--timeout={wait_ms}", f"--screenshot={path}", url],
                   capture_output=True, timeout=120)
    assert path.is_file(), "Chromium wrote no screenshot"
    return np.asarray(Image.open(path).convert("RGB")).astype(int)


def arm_pixels(image) -> int:
    """Pixels of the arm's orange segments: nothing else in the scene is that hue."""
    r, g, b = image[..., 0], image[..., 1], image[..., 2]
    return int(np.count_nonzero((r > 150) & (g > 50) & (g < 150) & (b < 80) & (r - b > 120)))


def test_live_view_draws_the_arm(tmp_path, user_fmu):
    run = subprocess.Popen([sys.executable, "-m", "twin", "run", "reaching", "--viz", "--realtime", "--steps", "4000"],
                           cwd=REPO, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    try:
        url = None
        deadline = time.time() + 60
        while url is None and time.time() < deadline:
            line = run.stderr.readline()
            match = re.search(r"Meshcat live view: (http://127\.0\.0\.1:\d+/static/)", line)
            url = match.group(1) if match else None
        assert url, "no live view URL"
        for attempt in range(3):  # a loaded machine may need longer for the page to get the scene
            image = screenshot(url, tmp_path / "live.png", tmp_path / f"profile{attempt}", wait_ms=8000 * (attempt + 1))
            if arm_pixels(image) > 500:
                break
        assert run.poll() is None, "the run ended before the browser looked"
    finally:
        run.terminate()
        run.wait(30)
    assert arm_pixels(image) > 500
    background = image[5, 5]
    assert np.count_nonzero((image != background).any(axis=-1)) > 0.2 * image.shape[0] * image.shape[1]


def test_html_replay_draws_the_arm(tmp_path, user_fmu):
    replay = tmp_path / "replay.html"
    subprocess.run([sys.executable, "-m", "twin", "run", "reaching", "--steps", "200", "--html", str(replay)], cwd=REPO,
                   check=True, capture_output=True)
    image = screenshot(replay.as_uri(), tmp_path / "replay.png", tmp_path / "profile")
    assert arm_pixels(image) > 500

"""A dataset's class balance and detections next to the study's Tables 2 and 3."""

from pathlib import Path

import numpy as np
import pytest

from policies.irl import balance
from policies.irl.dataset import Demonstrations


def test_the_studys_shares():
    study = balance.study()
    assert study["sounds"]["no_sound"] == pytest.approx(3053750 / 3323450)  # 91.9 %
    assert study["at_least_people"][1] == pytest.approx(381775 / 2736825)
    assert study["blocked_path"] == pytest.approx(1217900 / 3323450)


def test_shares_of_a_dataset():
    keypoints = np.zeros((4, 5, 25, 4), dtype=np.float32)
    keypoints[0:3, 0, 0, 3] = 0.9  # one person detected in steps 0-2
    keypoints[1, 1, 5, 3] = 0.4    # a second one in step 1
    X = np.concatenate([keypoints.reshape(4, -1), np.array([[1], [0], [0], [0]]), np.zeros((4, 6))], axis=1)
    demos = Demonstrations(X=X, y=np.array([0, 0, 2, 5]), episode=np.zeros(4, dtype=int), event=np.zeros(4, dtype=int),
                           features=("keypoints", "blocked_path", "speaking", "odometry"), label="held",
                           paths=(Path("."),))
    ours = balance.ours(demos)
    assert ours["sounds"]["no_sound"] == 0.5 and ours["sounds"]["hello"] == 0.25
    assert ours["at_least_people"][:3] == pytest.approx([1.0, 1 / 3, 0.0])
    assert ours["blocked_path"] == 0.25
    assert "no_sound 50.0 % (91.9)" in balance.lines(ours)[1]

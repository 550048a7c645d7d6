"""BODY_25 keypoints of a standing person."""

import numpy as np
import pytest

from twin.people.skeleton import NAMES, keypoints


def test_twenty_five_parts_in_openpose_order():
    assert len(NAMES) == 25 and NAMES[0] == "nose" and NAMES[8] == "mid_hip" and NAMES[24] == "right_heel"


def test_keypoints_turn_and_scale_with_the_person():
    standing = keypoints(0.0, 0.0, 0.0)
    assert standing[0] == pytest.approx([0.10, 0.0, 1.62])  # nose ahead of the face
    turned = keypoints(1.0, 2.0, np.pi / 2)
    assert turned[0] == pytest.approx([1.0, 2.1, 1.62])
    assert keypoints(0.0, 0.0, 0.0, height=1.87)[1][2] == pytest.approx(1.45 * 1.1)


def test_waving_raises_the_right_wrist_above_the_head():
    waving = keypoints(0.0, 0.0, 0.0, waving=True)
    assert waving[4][2] > waving[0][2] > keypoints(0.0, 0.0, 0.0)[4][2]

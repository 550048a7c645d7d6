"""The head camera: pinhole projection and the BODY_25 keypoint detector's geometry and scores."""

import numpy as np
import pytest

from twin.people.body import PersonBody
from twin.people.skeleton import FACE, keypoints
from twin.physics.pybullet import Physics
from twin.sensors.camera import KeypointDetector, PinholeCamera

CAMERA = np.array([0.0, 0.0, 1.25])


def test_pinhole_projection():
    camera = PinholeCamera()
    # 2 m ahead, 0.3 m to the left, 0.2 m above the lens
    local = camera.to_camera(np.array([[2.0, 0.3, 1.45]]), CAMERA, 0.0)
    assert local[0] == pytest.approx([-0.3, -0.2, 2.0])
    pixels, depth, visible = camera.project(local)
    assert pixels[0] == pytest.approx([319.5 - 525 * 0.15, 239.5 - 525 * 0.1])
    assert depth[0] == pytest.approx(2.0) and visible[0]
    # turning the camera by 90 degrees puts the same point behind it
    assert not camera.project(camera.to_camera(np.array([[2.0, 0.3, 1.45]]), CAMERA, np.pi / 2))[2][0]


def detect(people, rng_seed=0, noise=0.0):
    physics = Physics(0.01)
    bodies = []
    for x, y, heading in people:
        body = PersonBody(physics)
        body.place(x, y, heading)
        bodies.append((body.body, keypoints(x, y, heading), heading))
    detector = KeypointDetector(PinholeCamera(), physics.client, np.random.default_rng(rng_seed), noise=noise)
    out = detector.detect(bodies, CAMERA, 0.0)
    physics.close()
    return out


def test_a_person_ahead_is_seen_where_the_geometry_puts_them():
    out = detect([(3.0, 0.0, np.pi)])
    person = out[0]
    neck, nose = person[1], person[0]
    assert neck[2] == pytest.approx(3.0, abs=0.01)  # point_z: depth
    assert neck[0] == pytest.approx(319.5, abs=1.0)  # straight ahead: image centre column
    assert neck[1] == pytest.approx(239.5 - 525 * (1.45 - 1.25) / 3.0, abs=1.0)
    assert nose[1] < neck[1]  # the head is higher in the image
    assert np.all(out[1:] == 0)  # nobody else


def test_lower_body_parts_are_lost_up_close():
    near, far = detect([(1.0, 0.0, np.pi)])[0], detect([(4.0, 0.0, np.pi)])[0]
    ankles = [11, 14]
    assert np.all(near[ankles, 3] == 0) and np.all(far[ankles, 3] > 0)
    assert near[1, 3] > 0  # the neck is still seen


def test_scores_fall_with_distance_crowding_occlusion_and_from_behind():
    score = lambda out, part: out[0, part, 3]  # noqa: E731
    near, far = detect([(2.0, 0.0, np.pi)]), detect([(7.0, 0.0, np.pi)])
    assert score(far, 1) < score(near, 1)
    crowd = detect([(2.0, 0.0, np.pi), (3.0, 1.2, np.pi), (3.0, -1.2, np.pi)])
    assert crowd[0, 1, 3] < near[0, 1, 3]
    hidden = detect([(2.0, 0.0, np.pi), (4.0, 0.0, np.pi)])
    behind = hidden[1]  # the farther person, mostly behind the nearer one
    assert np.sum(behind[:, 3] > 0) < np.sum(detect([(4.0, 0.0, np.pi)])[0][:, 3] > 0)
    back = detect([(2.0, 0.0, 0.0)])  # facing away
    assert np.all(back[0, FACE, 3] < near[0, FACE, 3])


def test_detections_come_nearest_first():
    out = detect([(5.0, 0.5, np.pi), (2.0, -0.5, np.pi)])
    assert out[0, 1, 2] < out[1, 1, 2]

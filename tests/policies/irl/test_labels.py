"""The 3-class grouping and the study's confidence-interval label adjustment."""

import numpy as np

from policies.irl import labels
from twin.scenarios.user_behaviour import SOUNDS


def test_grouping_of_the_seven_sounds():
    grouped = dict(zip(SOUNDS, labels.group(np.arange(len(SOUNDS)))))
    assert grouped == {"no_sound": 0, "happy": 1, "hello": 1, "oops": 2, "oh_surprised_block": 2,
                       "request_assistance": 2, "thankyou-bye": 2}


def _probabilities():
    # 20 samples: P(positive) small but for sample 3, P(other) small but for sample 7
    p = np.full((20, 3), [0.9, 0.05, 0.05])
    p[3] = [0.2, 0.75, 0.05]
    p[7] = [0.2, 0.05, 0.75]
    return p


def test_adjustment_widens_sounds_to_where_the_model_rates_them_unusually_high():
    grouped = np.zeros(20, dtype=int)
    grouped[12] = labels.OTHER  # a demonstrated sound the model rates low keeps its label
    adjusted = labels.adjust(grouped, _probabilities())
    expected = np.zeros(20, dtype=int)
    expected[3], expected[7], expected[12] = labels.POSITIVE_SOUND, labels.OTHER, labels.OTHER
    assert adjusted.tolist() == expected.tolist()


def test_the_studys_equation_as_printed_labels_nearly_everything_positive():
    low, high = labels.confidence_thresholds(_probabilities())
    assert low[1] < 0.05 < high[1]
    literal = labels.adjust(np.zeros(20, dtype=int), _probabilities(), literal=True)
    assert (literal == labels.POSITIVE_SOUND).sum() == 19 and literal[3] == labels.OTHER

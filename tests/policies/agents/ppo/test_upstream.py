"""IntentPPO._train is Stable-Baselines3's PPO.train with the KL penalty of eq. (8) added: a copy. This test
fails when the installed PPO.train is not the one the copy was taken from, so an upgrade re-takes the copy
(compare the two, carry the change over, then record the new hash here) instead of running stale code."""

import hashlib
import inspect

from stable_baselines3 import PPO

COPIED_FROM = "2.9.2"
UPSTREAM_SHA256 = "7c8d09940123242f0ac401c5ec2cc858b8bf3339f571c222382f048ffd8306ae"


def test_ppo_train_upstream_is_the_one_the_copy_was_taken_from():
    source = inspect.getsource(PPO.train)
    assert hashlib.sha256(source.encode()).hexdigest() == UPSTREAM_SHA256, (
        f"stable_baselines3.PPO.train differs from {COPIED_FROM}'s, which policies/agents/ppo/ppo.py copies: "
        f"carry the upstream change into IntentPPO._train and record the new hash")

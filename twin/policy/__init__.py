"""Who decides the robot's actions, seen from the core: what a policy observes and decides (core.py), the
robot-side half that turns decisions into CAN frames (controller.py), the participant that puts a policy
on the robot's CAN bus (participant.py) and a policy outside twin reached over Zenoh (external.py).

The policies themselves live on the floors above and are found by name (twin.plugins, `twin.policies`).
"""

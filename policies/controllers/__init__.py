"""Controllers: the robot-side half of the policy service, one small file per scenario.

A controller builds what the policy observes from the participant's inputs
and the joint state the encoders report over CAN, and turns the policy's
decisions into motor-driver commands (and outputs such as sounds or speech).
"""

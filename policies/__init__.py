"""Policies: who decides the robot's actions, on the floor above the scenarios.

    scripted/   each scenario's scripted baseline (`--policy scripted`)
    random.py   random decisions (`--policy random`)
    belief/     the particle-filter intent belief
    agents/     intent-aware PPO and SAC: training, evaluation, a trained agent as a policy, the report
    service.py  the policy service: a trained agent answering any number of twins over Zenoh
    record.py   demonstrations as a Minari dataset (`twin record`)

Each policy kind is found by the core through the `twin.policies` plug-in group (pyproject.toml).
"""

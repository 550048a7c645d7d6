"""Importing this module registers every scenario's Gymnasium env (twin/Reaching-v0, twin/Hallway-v0,
twin/HomeAssistant-v0, and those of scenario plug-ins installed beside them):

    import gymnasium, twin.scenarios.envs
    env = gymnasium.make("twin/Reaching-v0")
"""

from twin.scenarios import register_envs

register_envs()

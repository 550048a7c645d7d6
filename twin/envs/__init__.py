"""Gymnasium environments; importing this package registers them.

    import gymnasium, twin.envs
    env = gymnasium.make("twin/Reaching-v0")
"""

import gymnasium

gymnasium.register(id="twin/Reaching-v0", entry_point="twin.envs.reaching:ReachingEnv")
gymnasium.register(id="twin/Hallway-v0", entry_point="twin.envs.hallway:HallwayEnv")
gymnasium.register(id="twin/HomeAssistant-v0", entry_point="twin.envs.home:HomeEnv")

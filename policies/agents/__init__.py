"""Learning agents: intent-aware PPO and SAC on Stable-Baselines3, trained in the co-simulation.

    common/   what every agent shares: observation context, features, masking, entropy schedule,
              deviation penalty, discount, environments, storage
    tasks/    one file per scenario: state, actions, masks, deviation indicators, the studies' defaults
    ppo/      IntentPPO
    sac/      IntentSAC
"""

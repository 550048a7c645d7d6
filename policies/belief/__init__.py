"""The intent belief: a particle filter over the person's discrete intents with a learned likelihood
(home-assistant study, eqs. 5, 6 and 14)."""

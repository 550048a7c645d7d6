"""The home-assistant scenario of the home-assistant study (intent-aware service robot under sparse feedback)."""

"""The serial-reaction-time reaching task of the Reacher study (van Sinttruije 2023)."""

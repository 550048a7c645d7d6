"""The hospital-hallway scenario of the hallway study (Faber et al., University of Twente)."""

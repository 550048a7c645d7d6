"""Experiments: plans (plan.py) run as Ray tasks (engine.py) and analysed as their study did (analysis.py,
centering.py)."""

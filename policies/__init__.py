"""Policies: who decides the robot's actions. The policy service (service.py) puts
any policy on the robot's CAN bus as a co-simulation participant."""

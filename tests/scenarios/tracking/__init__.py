"""A fourth scenario, written as a plug-in from outside twin's own packages: the arm's first joint tracks a
mass-spring-damper (the Oscillator test FMU) as its user model. Everything a scenario is sits in this
package; registering it is one line (an entry point in group `twin.scenarios`, or twin.plugins.register).

Participants: user (Oscillator.fmu: x, the angle to track, rad), policy (torques over CAN), world (the arm).
"""

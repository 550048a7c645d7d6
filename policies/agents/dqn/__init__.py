"""DQN on a learned reward (issue 15, part 4): the sound chosen by DQN, the motion by the scripted baseline."""

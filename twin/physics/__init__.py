"""Physics: the PyBullet client the twin's worlds are built in."""

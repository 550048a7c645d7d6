"""What every torque-controlled robot in the twin has: a body, named joints, link states."""

from __future__ import annotations

import numpy as np

from twin.physics.pybullet import Physics, pybullet


class Robot:
    """A URDF robot in a Physics world whose named joints take torque commands.

    physics: the world.
    urdf: the robot description.
    base_position: where the URDF's base frame goes in the world.
    joints: names of the actuated joints, in command order.
    """

    def __init__(self, physics: Physics, urdf, base_position, joints: list[str]) -> None:
        self.physics, self.client = physics, physics.client
        self.body = physics.load_urdf(urdf, base_position, fixed_base=True)
        by_name, self.links = {}, {}
        for index in range(self.client.getNumJoints(self.body)):
            info = self.client.getJointInfo(self.body, index)
            by_name[info[1].decode()] = index
            self.links[info[12].decode()] = index
        missing = [j for j in joints if j not in by_name]
        if missing:
            raise ValueError(f"{urdf} has no joints {missing}")
        self.joint_names = list(joints)
        self.joint_indices = [by_name[j] for j in joints]
        # Torque control needs the default velocity motors released.
        self.client.setJointMotorControlArray(self.body, self.joint_indices, pybullet.VELOCITY_CONTROL,
                                              forces=[0.0] * len(self.joint_indices))

    def reset(self, positions) -> None:
        for index, q in zip(self.joint_indices, positions):
            self.client.resetJointState(self.body, index, float(q), 0.0)

    def joint_state(self) -> tuple[np.ndarray, np.ndarray]:
        states = self.client.getJointStates(self.body, self.joint_indices)
        return np.array([s[0] for s in states]), np.array([s[1] for s in states])

    def apply_torques(self, torques) -> None:
        """Torques for the next physics step (PyBullet forgets them after every step)."""
        self.client.setJointMotorControlArray(self.body, self.joint_indices, pybullet.TORQUE_CONTROL,
                                              forces=[float(t) for t in torques])

    def hold_torques(self, torques, substeps: int) -> None:
        """Applies `torques` over `substeps` physics steps (again before each: PyBullet forgets them)."""
        forces = [float(t) for t in torques]
        apply, step = self.client.setJointMotorControlArray, self.client.stepSimulation
        for _ in range(substeps):
            apply(self.body, self.joint_indices, pybullet.TORQUE_CONTROL, forces=forces)
            step()

    def link_state(self, link: str):
        """World position and orientation (x, y, z, w) of a link's centre of mass, linear and angular velocity."""
        state = self.client.getLinkState(self.body, self.links[link], computeLinkVelocity=1)
        return state[0], state[1], state[6], state[7]

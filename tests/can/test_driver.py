"""The motor-driver model: torque limit and watchdog, in simulated time."""

from twin.can.driver import MotorDriver


def test_no_command_yet_means_no_torque():
    assert MotorDriver(10.0, 0.1).torque(0.0) == 0.0


def test_watchdog_stops_the_motor_when_commands_stop():
    driver = MotorDriver(torque_limit=10.0, watchdog_s=0.1)
    driver.accept(4.0, True, now_s=1.0)
    assert driver.torque(1.0) == 4.0
    assert driver.torque(1.1) == 4.0  # exactly the timeout: still alive
    assert driver.torque(1.12) == 0.0 and driver.tripped(1.12)
    driver.accept(-2.0, True, now_s=1.2)  # a fresh command revives it
    assert driver.torque(1.2) == -2.0


def test_limit_and_enable():
    driver = MotorDriver(torque_limit=5.0, watchdog_s=1.0)
    driver.accept(9.0, True, 0.0)
    assert driver.torque(0.0) == 5.0 and driver.limited
    driver.accept(9.0, False, 0.0)
    assert driver.torque(0.0) == 0.0

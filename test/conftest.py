"""Fixtures shared by the whole suite."""
import pytest


@pytest.fixture(scope="session")
def ros():
    """Initialise rclpy once for the test process (tests of several folders share it)."""
    import rclpy

    rclpy.init()
    yield
    rclpy.try_shutdown()

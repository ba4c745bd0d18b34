"""Fixtures shared by the whole suite."""
import pytest


@pytest.fixture(scope="session")
def ros():
    """Initialise rclpy once for the test process (tests of several folders share it)."""
    import rclpy

    from soilcomp_ros.graph import use_dds_profile

    use_dds_profile()   # before init: reliable writers of the test process ack fast
    rclpy.init()
    yield
    rclpy.try_shutdown()

"""Fixtures shared by the whole suite."""
import pytest


@pytest.fixture(scope="session")
def ros():
    """Initialise rclpy once for the test process (tests of several folders share it)."""
    import rclpy

    from soilcomp_ros.bag.player import use_player_dds_profile

    use_player_dds_profile()   # before init: the player's reliable writers ack fast
    rclpy.init()
    yield
    rclpy.try_shutdown()

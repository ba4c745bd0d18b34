"""Fixtures shared by the whole suite."""
import pytest


@pytest.fixture(scope="session")
def ros():
    """Initialise rclpy once for the test process (tests of several folders share it)."""
    import os

    import rclpy

    from soilcomp_ros.bag.player import FAST_ACKS

    # the suite plays bags with acknowledged batches in this process, as `soilcomp play
    # --fast` does in its own: with the same Fast DDS profile (see the file)
    os.environ.setdefault("FASTRTPS_DEFAULT_PROFILES_FILE", str(FAST_ACKS))
    rclpy.init()
    yield
    rclpy.try_shutdown()

"""Echo node for round-trip tests: republishes every message of a type from /echo/in on /echo/out.

Run as ``python echo_node.py <MessageName>`` (a message of soilcomp_ros.msg).
"""
import sys

import rclpy
from rclpy.node import Node

import soilcomp_ros.msg as soilcomp_msg


def main() -> None:
    """Spin an echo node for the message type named on the command line."""
    msg_class = getattr(soilcomp_msg, sys.argv[1])
    rclpy.init()
    node = Node(f"echo_{sys.argv[1].lower()}")
    publisher = node.create_publisher(msg_class, "/echo/out", 10)
    node.create_subscription(msg_class, "/echo/in", publisher.publish, 10)
    print("ready", flush=True)
    try:
        rclpy.spin(node)
    except KeyboardInterrupt:
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == "__main__":
    main()

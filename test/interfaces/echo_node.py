"""Echo node for round-trip tests: republishes every message of a type from /echo/in on /echo/out.

Run as ``python echo_node.py <MessageName>`` (a message of soilcomp_ros.msg). SIGTERM only sets
a flag that the spin loop reads (rclpy's own handler can deadlock a process that is shutting
down DDS while a message arrives).
"""
import signal
import sys

import rclpy
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions

import soilcomp_ros.msg as soilcomp_msg


def main() -> None:
    """Spin an echo node for the message type named on the command line until SIGTERM."""
    msg_class = getattr(soilcomp_msg, sys.argv[1])
    stop = []
    for signum in (signal.SIGINT, signal.SIGTERM):
        signal.signal(signum, lambda *_: stop.append(True))
    rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
    node = Node(f"echo_{sys.argv[1].lower()}")
    publisher = node.create_publisher(msg_class, "/echo/out", 10)
    node.create_subscription(msg_class, "/echo/in", publisher.publish, 10)
    print("ready", flush=True)
    try:
        while not stop:
            rclpy.spin_once(node, timeout_sec=0.1)
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == "__main__":
    main()

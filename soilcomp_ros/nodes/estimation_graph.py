"""estimation_graph: the estimation nodes in one process, on one executor.

The dynamics, stress, comparator, map and advisor nodes. For small tractor computers: one Python
interpreter instead of five (less memory), at the price of one core for the whole chain. The
nodes are the same as when each runs in its own process (same names, parameters and topics);
their messages still cross the middleware between them. ``soilcomp monitor --one-process`` and
``ros2 launch soilcomp_ros monitor.launch.py one_process:=true`` start it.
"""
from soilcomp_ros.nodes.advisor_node import AdvisorNode
from soilcomp_ros.nodes.common import node_main
from soilcomp_ros.nodes.comparator_node import ComparatorNode
from soilcomp_ros.nodes.dynamics_node import DynamicsNode
from soilcomp_ros.nodes.map_node import MapNode
from soilcomp_ros.nodes.stress_node import StressNode

NODES = (DynamicsNode, StressNode, ComparatorNode, MapNode, AdvisorNode)
"""The estimation graph's nodes, whether they run in one process or each in its own."""


def main(argv=None) -> int:
    """Run the estimation nodes in this process (``--help`` lists their topics)."""
    return node_main(NODES, argv, __doc__)


if __name__ == "__main__":
    raise SystemExit(main())

"""stress_node: contact patches in, vertical stress depth profiles under every running gear out.

For each ContactPatches message it takes the discretised contact of every running gear (the
cell loads the dynamics node computed) and sums their Frohlich point loads (seed 000 eq. 14,
21) on a depth x lateral grid: one profile per running gear (its inner, mid and outer lines
included) and one for the whole vehicle with all running gears superposed on one soil volume.
"""
import sys

from soilcomp_ros.msg import ContactPatches, StressProfiles
from soilcomp_ros.nodes import convert, graph_wire
from soilcomp_ros.nodes.common import (
    ERROR,
    LOSSLESS,
    OK,
    WARN,
    ModelNode,
    node_main,
)
from soilcomp_ros.pipeline.params import MODEL_PARAMS

PARAMS = (*MODEL_PARAMS, LOSSLESS)
TOPICS = ("in  /soilcomp/contact_patches soilcomp_ros/ContactPatches",
          "out /soilcomp/stress_profiles soilcomp_ros/StressProfiles (per gear, then 'vehicle')",
          "out /diagnostics diagnostic_msgs/DiagnosticArray")


class StressNode(ModelNode):
    """Stress profiles under every running gear and under the whole vehicle."""

    def __init__(self):
        super().__init__("stress", PARAMS)
        self.publisher = self.create_publisher(StressProfiles, "/soilcomp/stress_profiles",
                                               self.graph_qos)
        self.create_subscription(ContactPatches, "/soilcomp/contact_patches", self.on_patches,
                                 self.graph_qos, raw=True)
        self.published = 0

    def on_patches(self, data: bytes) -> None:
        """Publish the stress profiles for one set of contact patches (serialized)."""
        try:
            msg = graph_wire.read_patches(data)
            patches = convert.patches_from_msg(msg.items, self.model.vehicle)
            profiles = self.model.profiles(patches)
        except ValueError as err:
            self.diagnostics.set("profiles", ERROR, f"no profiles for this sample: {err}")
            return
        self.publisher.publish(graph_wire.profiles_cdr(
            msg.stamp, [*profiles.per_gear, profiles.vehicle], msg.degraded_reason))
        self.published += 1
        self.diagnostics.set("profiles", WARN if msg.degraded else OK,
                             msg.degraded_reason or "profiles from fresh patches",
                             published=self.published,
                             peak_stress_pa=float(profiles.vehicle.vertical_pa.max()))


def main(argv=None) -> int:
    """Run the stress node (``--help`` lists topics and parameters)."""
    return node_main(StressNode, __doc__.splitlines()[0], PARAMS, TOPICS, argv)


if __name__ == "__main__":
    sys.exit(main())

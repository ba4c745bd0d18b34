"""stress_node: contact patches in, vertical stress depth profiles under every running gear out.

For each ContactPatches message it takes the discretised contact of every running gear (the
cell loads the dynamics node computed) and sums their Frohlich point loads (seed 000 eq. 14,
21) on a depth x lateral grid: one profile per running gear (its inner, mid and outer lines
included) and one for the whole vehicle with all running gears superposed on one soil volume
(``soilcomp_ros.pipeline.chain.StressEstimator``). A sample that was not assessed, or whose
patches are unusable, is passed on as StressProfiles without profiles, with the reason.
"""
from soilcomp_ros.msg import ContactPatches, StressProfiles
from soilcomp_ros.nodes import convert
from soilcomp_ros.nodes.common import DIAGNOSTICS, Topic, node_main
from soilcomp_ros.nodes.model_node import ModelNode
from soilcomp_ros.pipeline.chain import StressEstimator
from soilcomp_ros.pipeline.health import OutputHealth
from soilcomp_ros.pipeline.params import NODE_PARAMS


class StressNode(ModelNode):
    """Stress profiles under every running gear and under the whole vehicle."""

    NAME = "stress"
    PARAMS = NODE_PARAMS[NAME]
    TOPICS = (Topic("in", "soilcomp/contact_patches", ContactPatches, "from dynamics_node"),
              Topic("out", "soilcomp/stress_profiles", StressProfiles,
                    "sigma_z and mean normal stress per gear, then 'vehicle', Pa"),
              DIAGNOSTICS)

    def __init__(self):
        super().__init__(self.NAME)
        self.estimator = StressEstimator(self.model)
        self.publisher = self.create_publisher(StressProfiles, "soilcomp/stress_profiles",
                                               self.graph_qos)
        self.create_subscription(ContactPatches, "soilcomp/contact_patches", self.on_patches,
                                 self.graph_sub_qos)
        self.outputs = OutputHealth("profiles")
        self.diagnostics.add("profiles", self.outputs.status)

    def on_patches(self, msg: ContactPatches) -> None:
        """Publish the stress profiles for one set of contact patches."""
        stress = self.estimator(convert.estimate_from_msg(msg, self.model.vehicle))
        self.publisher.publish(convert.profiles_msg(msg.header, stress))
        self.outputs.add(stress.degraded_reason, stress.not_assessed_reason)


def main(argv=None) -> int:
    """Run the stress node (``--help`` lists topics and parameters)."""
    return node_main(StressNode, argv)


if __name__ == "__main__":
    raise SystemExit(main())

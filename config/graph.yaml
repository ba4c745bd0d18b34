# The soilcomp_ros node graph: which nodes run with which parameter files (relative to config/).
# One description for both starters: launch/monitor.launch.py (ros2 launch) and
# `soilcomp monitor` (where ros2 launch is not installed), so the two cannot drift apart.
monitor:              # the estimation chain: sensor topics in, loads / stress / risk out
  - name: dynamics
    executable: dynamics_node
    parameters: [params/monitor.yaml]
  - name: stress
    executable: stress_node
    parameters: [params/monitor.yaml]
  - name: comparator
    executable: comparator_node
    parameters: [params/monitor.yaml]
  - name: map
    executable: map_node
    parameters: [params/monitor.yaml]
  - name: advisor       # what would bring the soil out of risk: its own node, off the verdict's path
    executable: advisor_node
    parameters: [params/monitor.yaml]
monitor_one_process:  # the same chain in one process: `soilcomp monitor --one-process`,
  # one_process:=true; its nodes keep their own names (dynamics, stress, comparator, map,
  # advisor)
  - name: ""
    executable: estimation_graph
    parameters: [params/monitor.yaml]
bridges:              # live hardware: started with `soilcomp monitor --bridges` / bridges:=true
  # managed (lifecycle) nodes: both starters configure, then activate them; their parameter
  # files are written from the table (python -m soilcomp_ros.pipeline.params <name>)
  - name: vbox_bridge
    executable: vbox_bridge
    parameters: [params/vbox_bridge.yaml]
  - name: tpms_bridge
    executable: tpms_bridge
    parameters: [params/tpms_bridge.yaml]
  - name: hitch_bridge
    executable: hitch_bridge
    parameters: [params/hitch_bridge.yaml]
  - name: gauge_bridge
    executable: gauge_bridge
    parameters: [params/gauge_bridge.yaml]
foxglove:             # the live view: `soilcomp monitor --foxglove`, `soilcomp replay --foxglove`
  # serves the graph's topics to Foxglove over a WebSocket, on 127.0.0.1 unless its parameter
  # file says otherwise; layout: config/foxglove/soilcomp.json
  - name: foxglove
    executable: foxglove_node
    parameters: [params/foxglove.yaml]

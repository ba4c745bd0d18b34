<?xml version="1.0" encoding="UTF-8"?>
<!--
SROS2 access-control policy of the soilcomp_ros graph (sros2 policy format 0.2.0), for
`ros2 security create_permission KEYSTORE ENCLAVE config/security/policy.xml`; docs/security.md
says how. One enclave per process: each estimation node, the five in one process
(estimation_graph), each sensor bridge, and the soilcomp commands that talk to the graph.
Topic names are those of the nodes' topic tables (what each node's help lists), relative to
the profile's ns: for a graph run under a namespace (soilcomp monitor and replay take one, the
launch file namespace:=) set that namespace as ns in every profile. /diagnostics, /clock,
/rosout and /parameter_events are absolute. Every node also answers its parameter services,
the bridges their lifecycle services, the map node its own (SERVICES in map_node).
test/test_security_policy.py holds this file against the nodes' topic tables.
-->
<policy version="0.2.0">
  <enclaves>
    <!-- dynamics_node -->
    <enclave path="/soilcomp/dynamics">
      <profiles>
        <profile ns="/" node="dynamics">
          <topics publish="ALLOW">
            <topic>soilcomp/loads</topic>
            <topic>soilcomp/contact_patches</topic>
            <topic>/diagnostics</topic>
            <topic>/parameter_events</topic>
            <topic>/rosout</topic>
          </topics>
          <topics subscribe="ALLOW">
            <topic>vehicle/imu</topic>
            <topic>vehicle/ground_speed</topic>
            <topic>vehicle/hitch_force</topic>
            <topic>vehicle/tire_pressure</topic>
            <topic>/clock</topic>
            <topic>/parameter_events</topic>
          </topics>
          <services reply="ALLOW">
            <service>~describe_parameters</service>
            <service>~get_parameter_types</service>
            <service>~get_parameters</service>
            <service>~get_type_description</service>
            <service>~list_parameters</service>
            <service>~set_parameters</service>
            <service>~set_parameters_atomically</service>
          </services>
        </profile>
      </profiles>
    </enclave>
    <!-- stress_node -->
    <enclave path="/soilcomp/stress">
      <profiles>
        <profile ns="/" node="stress">
          <topics publish="ALLOW">
            <topic>soilcomp/stress_profiles</topic>
            <topic>/diagnostics</topic>
            <topic>/parameter_events</topic>
            <topic>/rosout</topic>
          </topics>
          <topics subscribe="ALLOW">
            <topic>soilcomp/contact_patches</topic>
            <topic>/clock</topic>
            <topic>/parameter_events</topic>
          </topics>
          <services reply="ALLOW">
            <service>~describe_parameters</service>
            <service>~get_parameter_types</service>
            <service>~get_parameters</service>
            <service>~get_type_description</service>
            <service>~list_parameters</service>
            <service>~set_parameters</service>
            <service>~set_parameters_atomically</service>
          </services>
        </profile>
      </profiles>
    </enclave>
    <!-- comparator_node -->
    <enclave path="/soilcomp/comparator">
      <profiles>
        <profile ns="/" node="comparator">
          <topics publish="ALLOW">
            <topic>soilcomp/risk</topic>
            <topic>soilcomp/gauge_prediction</topic>
            <topic>/diagnostics</topic>
            <topic>/parameter_events</topic>
            <topic>/rosout</topic>
          </topics>
          <topics subscribe="ALLOW">
            <topic>soilcomp/stress_profiles</topic>
            <topic>soilcomp/contact_patches</topic>
            <topic>vehicle/ground_speed</topic>
            <topic>soil/earth_pressure</topic>
            <topic>soil/moisture</topic>
            <topic>/clock</topic>
            <topic>/parameter_events</topic>
          </topics>
          <services reply="ALLOW">
            <service>~describe_parameters</service>
            <service>~get_parameter_types</service>
            <service>~get_parameters</service>
            <service>~get_type_description</service>
            <service>~list_parameters</service>
            <service>~set_parameters</service>
            <service>~set_parameters_atomically</service>
          </services>
        </profile>
      </profiles>
    </enclave>
    <!-- map_node (its services statistics and write_outputs too) -->
    <enclave path="/soilcomp/map">
      <profiles>
        <profile ns="/" node="map">
          <topics publish="ALLOW">
            <topic>soilcomp/risk_map</topic>
            <topic>/diagnostics</topic>
            <topic>/parameter_events</topic>
            <topic>/rosout</topic>
          </topics>
          <topics subscribe="ALLOW">
            <topic>vehicle/fix</topic>
            <topic>vehicle/heading</topic>
            <topic>soilcomp/contact_patches</topic>
            <topic>soilcomp/stress_profiles</topic>
            <topic>/clock</topic>
            <topic>/parameter_events</topic>
          </topics>
          <services reply="ALLOW">
            <service>~describe_parameters</service>
            <service>~get_parameter_types</service>
            <service>~get_parameters</service>
            <service>~get_type_description</service>
            <service>~list_parameters</service>
            <service>~set_parameters</service>
            <service>~set_parameters_atomically</service>
            <service>~statistics</service>
            <service>~write_outputs</service>
          </services>
        </profile>
      </profiles>
    </enclave>
    <!-- advisor_node -->
    <enclave path="/soilcomp/advisor">
      <profiles>
        <profile ns="/" node="advisor">
          <topics publish="ALLOW">
            <topic>soilcomp/advice</topic>
            <topic>/diagnostics</topic>
            <topic>/parameter_events</topic>
            <topic>/rosout</topic>
          </topics>
          <topics subscribe="ALLOW">
            <topic>soilcomp/contact_patches</topic>
            <topic>vehicle/ground_speed</topic>
            <topic>vehicle/hitch_force</topic>
            <topic>soil/moisture</topic>
            <topic>/clock</topic>
            <topic>/parameter_events</topic>
          </topics>
          <services reply="ALLOW">
            <service>~describe_parameters</service>
            <service>~get_parameter_types</service>
            <service>~get_parameters</service>
            <service>~get_type_description</service>
            <service>~list_parameters</service>
            <service>~set_parameters</service>
            <service>~set_parameters_atomically</service>
          </services>
        </profile>
      </profiles>
    </enclave>
    <!-- estimation_graph: dynamics, stress, comparator, map and advisor in one process (the
         one-process option of soilcomp monitor) -->
    <enclave path="/soilcomp/estimation_graph">
      <profiles>
        <profile ns="/" node="dynamics">
          <topics publish="ALLOW">
            <topic>soilcomp/loads</topic>
            <topic>soilcomp/contact_patches</topic>
            <topic>/diagnostics</topic>
            <topic>/parameter_events</topic>
            <topic>/rosout</topic>
          </topics>
          <topics subscribe="ALLOW">
            <topic>vehicle/imu</topic>
            <topic>vehicle/ground_speed</topic>
            <topic>vehicle/hitch_force</topic>
            <topic>vehicle/tire_pressure</topic>
            <topic>/clock</topic>
            <topic>/parameter_events</topic>
          </topics>
          <services reply="ALLOW">
            <service>~describe_parameters</service>
            <service>~get_parameter_types</service>
            <service>~get_parameters</service>
            <service>~get_type_description</service>
            <service>~list_parameters</service>
            <service>~set_parameters</service>
            <service>~set_parameters_atomically</service>
          </services>
        </profile>
        <profile ns="/" node="stress">
          <topics publish="ALLOW">
            <topic>soilcomp/stress_profiles</topic>
            <topic>/diagnostics</topic>
            <topic>/parameter_events</topic>
            <topic>/rosout</topic>
          </topics>
          <topics subscribe="ALLOW">
            <topic>soilcomp/contact_patches</topic>
            <topic>/clock</topic>
            <topic>/parameter_events</topic>
          </topics>
          <services reply="ALLOW">
            <service>~describe_parameters</service>
            <service>~get_parameter_types</service>
            <service>~get_parameters</service>
            <service>~get_type_description</service>
            <service>~list_parameters</service>
            <service>~set_parameters</service>
            <service>~set_parameters_atomically</service>
          </services>
        </profile>
        <profile ns="/" node="comparator">
          <topics publish="ALLOW">
            <topic>soilcomp/risk</topic>
            <topic>soilcomp/gauge_prediction</topic>
            <topic>/diagnostics</topic>
            <topic>/parameter_events</topic>
            <topic>/rosout</topic>
          </topics>
          <topics subscribe="ALLOW">
            <topic>soilcomp/stress_profiles</topic>
            <topic>soilcomp/contact_patches</topic>
            <topic>vehicle/ground_speed</topic>
            <topic>soil/earth_pressure</topic>
            <topic>soil/moisture</topic>
            <topic>/clock</topic>
            <topic>/parameter_events</topic>
          </topics>
          <services reply="ALLOW">
            <service>~describe_parameters</service>
            <service>~get_parameter_types</service>
            <service>~get_parameters</service>
            <service>~get_type_description</service>
            <service>~list_parameters</service>
            <service>~set_parameters</service>
            <service>~set_parameters_atomically</service>
          </services>
        </profile>
        <profile ns="/" node="map">
          <topics publish="ALLOW">
            <topic>soilcomp/risk_map</topic>
            <topic>/diagnostics</topic>
            <topic>/parameter_events</topic>
            <topic>/rosout</topic>
          </topics>
          <topics subscribe="ALLOW">
            <topic>vehicle/fix</topic>
            <topic>vehicle/heading</topic>
            <topic>soilcomp/contact_patches</topic>
            <topic>soilcomp/stress_profiles</topic>
            <topic>/clock</topic>
            <topic>/parameter_events</topic>
          </topics>
          <services reply="ALLOW">
            <service>~describe_parameters</service>
            <service>~get_parameter_types</service>
            <service>~get_parameters</service>
            <service>~get_type_description</service>
            <service>~list_parameters</service>
            <service>~set_parameters</service>
            <service>~set_parameters_atomically</service>
            <service>~statistics</service>
            <service>~write_outputs</service>
          </services>
        </profile>
        <profile ns="/" node="advisor">
          <topics publish="ALLOW">
            <topic>soilcomp/advice</topic>
            <topic>/diagnostics</topic>
            <topic>/parameter_events</topic>
            <topic>/rosout</topic>
          </topics>
          <topics subscribe="ALLOW">
            <topic>soilcomp/contact_patches</topic>
            <topic>vehicle/ground_speed</topic>
            <topic>vehicle/hitch_force</topic>
            <topic>soil/moisture</topic>
            <topic>/clock</topic>
            <topic>/parameter_events</topic>
          </topics>
          <services reply="ALLOW">
            <service>~describe_parameters</service>
            <service>~get_parameter_types</service>
            <service>~get_parameters</service>
            <service>~get_type_description</service>
            <service>~list_parameters</service>
            <service>~set_parameters</service>
            <service>~set_parameters_atomically</service>
          </services>
        </profile>
      </profiles>
    </enclave>
    <!-- foxglove_node (the live view: it only subscribes; the WebSocket it serves is outside DDS) -->
    <enclave path="/soilcomp/foxglove">
      <profiles>
        <profile ns="/" node="foxglove">
          <topics publish="ALLOW">
            <topic>/diagnostics</topic>
            <topic>/parameter_events</topic>
            <topic>/rosout</topic>
          </topics>
          <topics subscribe="ALLOW">
            <topic>vehicle/imu</topic>
            <topic>vehicle/ground_speed</topic>
            <topic>vehicle/hitch_force</topic>
            <topic>vehicle/tire_pressure</topic>
            <topic>soil/earth_pressure</topic>
            <topic>vehicle/fix</topic>
            <topic>vehicle/heading</topic>
            <topic>soil/moisture</topic>
            <topic>soilcomp/loads</topic>
            <topic>soilcomp/contact_patches</topic>
            <topic>soilcomp/stress_profiles</topic>
            <topic>soilcomp/risk</topic>
            <topic>soilcomp/gauge_prediction</topic>
            <topic>soilcomp/advice</topic>
            <topic>soilcomp/risk_map</topic>
            <topic>/diagnostics</topic>
            <topic>/clock</topic>
            <topic>/parameter_events</topic>
          </topics>
          <services reply="ALLOW">
            <service>~describe_parameters</service>
            <service>~get_parameter_types</service>
            <service>~get_parameters</service>
            <service>~get_type_description</service>
            <service>~list_parameters</service>
            <service>~set_parameters</service>
            <service>~set_parameters_atomically</service>
          </services>
        </profile>
      </profiles>
    </enclave>
    <!-- vbox_bridge (managed node: lifecycle services) -->
    <enclave path="/soilcomp/vbox_bridge">
      <profiles>
        <profile ns="/" node="vbox_bridge">
          <topics publish="ALLOW">
            <topic>vehicle/imu</topic>
            <topic>vehicle/ground_speed</topic>
            <topic>vehicle/wheel_slip</topic>
            <topic>vehicle/fix</topic>
            <topic>vehicle/heading</topic>
            <topic>/diagnostics</topic>
            <topic>/parameter_events</topic>
            <topic>/rosout</topic>
            <topic>~transition_event</topic>
          </topics>
          <topics subscribe="ALLOW">
            <topic>/clock</topic>
            <topic>/parameter_events</topic>
          </topics>
          <services reply="ALLOW">
            <service>~describe_parameters</service>
            <service>~get_parameter_types</service>
            <service>~get_parameters</service>
            <service>~get_type_description</service>
            <service>~list_parameters</service>
            <service>~set_parameters</service>
            <service>~set_parameters_atomically</service>
            <service>~change_state</service>
            <service>~get_available_states</service>
            <service>~get_available_transitions</service>
            <service>~get_state</service>
            <service>~get_transition_graph</service>
          </services>
        </profile>
      </profiles>
    </enclave>
    <!-- tpms_bridge (managed node: lifecycle services) -->
    <enclave path="/soilcomp/tpms_bridge">
      <profiles>
        <profile ns="/" node="tpms_bridge">
          <topics publish="ALLOW">
            <topic>vehicle/tire_pressure</topic>
            <topic>/diagnostics</topic>
            <topic>/parameter_events</topic>
            <topic>/rosout</topic>
            <topic>~transition_event</topic>
          </topics>
          <topics subscribe="ALLOW">
            <topic>/clock</topic>
            <topic>/parameter_events</topic>
          </topics>
          <services reply="ALLOW">
            <service>~describe_parameters</service>
            <service>~get_parameter_types</service>
            <service>~get_parameters</service>
            <service>~get_type_description</service>
            <service>~list_parameters</service>
            <service>~set_parameters</service>
            <service>~set_parameters_atomically</service>
            <service>~change_state</service>
            <service>~get_available_states</service>
            <service>~get_available_transitions</service>
            <service>~get_state</service>
            <service>~get_transition_graph</service>
          </services>
        </profile>
      </profiles>
    </enclave>
    <!-- hitch_bridge (managed node: lifecycle services) -->
    <enclave path="/soilcomp/hitch_bridge">
      <profiles>
        <profile ns="/" node="hitch_bridge">
          <topics publish="ALLOW">
            <topic>vehicle/hitch_force</topic>
            <topic>/diagnostics</topic>
            <topic>/parameter_events</topic>
            <topic>/rosout</topic>
            <topic>~transition_event</topic>
          </topics>
          <topics subscribe="ALLOW">
            <topic>/clock</topic>
            <topic>/parameter_events</topic>
          </topics>
          <services reply="ALLOW">
            <service>~describe_parameters</service>
            <service>~get_parameter_types</service>
            <service>~get_parameters</service>
            <service>~get_type_description</service>
            <service>~list_parameters</service>
            <service>~set_parameters</service>
            <service>~set_parameters_atomically</service>
            <service>~change_state</service>
            <service>~get_available_states</service>
            <service>~get_available_transitions</service>
            <service>~get_state</service>
            <service>~get_transition_graph</service>
          </services>
        </profile>
      </profiles>
    </enclave>
    <!-- gauge_bridge (managed node: lifecycle services) -->
    <enclave path="/soilcomp/gauge_bridge">
      <profiles>
        <profile ns="/" node="gauge_bridge">
          <topics publish="ALLOW">
            <topic>soil/earth_pressure</topic>
            <topic>/diagnostics</topic>
            <topic>/parameter_events</topic>
            <topic>/rosout</topic>
            <topic>~transition_event</topic>
          </topics>
          <topics subscribe="ALLOW">
            <topic>/clock</topic>
            <topic>/parameter_events</topic>
          </topics>
          <services reply="ALLOW">
            <service>~describe_parameters</service>
            <service>~get_parameter_types</service>
            <service>~get_parameters</service>
            <service>~get_type_description</service>
            <service>~list_parameters</service>
            <service>~set_parameters</service>
            <service>~set_parameters_atomically</service>
            <service>~change_state</service>
            <service>~get_available_states</service>
            <service>~get_available_transitions</service>
            <service>~get_state</service>
            <service>~get_transition_graph</service>
          </services>
        </profile>
      </profiles>
    </enclave>
    <!-- the soilcomp commands: play, replay (its player), record, and monitor with the bridges (it
         configures and activates them) -->
    <enclave path="/soilcomp/tools">
      <profiles>
        <profile ns="/" node="soilcomp_player">
          <topics publish="ALLOW">
            <topic>vehicle/imu</topic>
            <topic>vehicle/ground_speed</topic>
            <topic>vehicle/wheel_slip</topic>
            <topic>vehicle/fix</topic>
            <topic>vehicle/heading</topic>
            <topic>vehicle/tire_pressure</topic>
            <topic>vehicle/hitch_force</topic>
            <topic>soil/earth_pressure</topic>
            <topic>soil/moisture</topic>
            <topic>/clock</topic>
            <topic>/parameter_events</topic>
            <topic>/rosout</topic>
          </topics>
          <topics subscribe="ALLOW">
            <topic>/parameter_events</topic>
          </topics>
          <services reply="ALLOW">
            <service>~describe_parameters</service>
            <service>~get_parameter_types</service>
            <service>~get_parameters</service>
            <service>~get_type_description</service>
            <service>~list_parameters</service>
            <service>~set_parameters</service>
            <service>~set_parameters_atomically</service>
          </services>
        </profile>
        <profile ns="/" node="soilcomp_replay">
          <topics publish="ALLOW">
            <topic>vehicle/imu</topic>
            <topic>vehicle/ground_speed</topic>
            <topic>vehicle/wheel_slip</topic>
            <topic>vehicle/fix</topic>
            <topic>vehicle/heading</topic>
            <topic>vehicle/tire_pressure</topic>
            <topic>vehicle/hitch_force</topic>
            <topic>soil/earth_pressure</topic>
            <topic>soil/moisture</topic>
            <topic>/clock</topic>
            <topic>/parameter_events</topic>
            <topic>/rosout</topic>
          </topics>
          <topics subscribe="ALLOW">
            <topic>/parameter_events</topic>
          </topics>
          <services reply="ALLOW">
            <service>~describe_parameters</service>
            <service>~get_parameter_types</service>
            <service>~get_parameters</service>
            <service>~get_type_description</service>
            <service>~list_parameters</service>
            <service>~set_parameters</service>
            <service>~set_parameters_atomically</service>
          </services>
        </profile>
        <profile ns="/" node="soilcomp_recorder">
          <topics publish="ALLOW">
            <topic>/parameter_events</topic>
            <topic>/rosout</topic>
          </topics>
          <topics subscribe="ALLOW">
            <topic>soilcomp/loads</topic>
            <topic>soilcomp/contact_patches</topic>
            <topic>soilcomp/stress_profiles</topic>
            <topic>soilcomp/risk</topic>
            <topic>soilcomp/gauge_prediction</topic>
            <topic>soilcomp/advice</topic>
            <topic>soilcomp/risk_map</topic>
            <topic>/diagnostics</topic>
            <topic>/clock</topic>
            <topic>/parameter_events</topic>
          </topics>
          <services reply="ALLOW">
            <service>~describe_parameters</service>
            <service>~get_parameter_types</service>
            <service>~get_parameters</service>
            <service>~get_type_description</service>
            <service>~list_parameters</service>
            <service>~set_parameters</service>
            <service>~set_parameters_atomically</service>
          </services>
        </profile>
        <profile ns="/" node="soilcomp_bring_up">
          <topics publish="ALLOW">
            <topic>/rosout</topic>
          </topics>
          <services request="ALLOW">
            <service>vbox_bridge/get_state</service>
            <service>vbox_bridge/change_state</service>
            <service>tpms_bridge/get_state</service>
            <service>tpms_bridge/change_state</service>
            <service>hitch_bridge/get_state</service>
            <service>hitch_bridge/change_state</service>
            <service>gauge_bridge/get_state</service>
            <service>gauge_bridge/change_state</service>
          </services>
        </profile>
      </profiles>
    </enclave>
  </enclaves>
</policy>

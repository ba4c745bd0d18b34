# Parameters of the estimation chain (dynamics, stress, comparator, map) and the advisor: their
# defaults, written from the table in soilcomp_ros/pipeline/params.py (`python -m
# soilcomp_ros.pipeline.params`), so a node started without this file runs the same. `/**` sets
# the model once for all nodes, so that they describe one machine on one soil, and how the
# comparator, the map and the advisor judge risk and read soil moisture. Copy the file to change
# values.
'/**':
  ros__parameters:
    # vehicle description YAML (absolute, or relative to the package's config/)
    vehicle_config: vehicles/seed000_tractor.yaml
    # soil description YAML (absolute, or relative to the package's config/)
    soil_config: soils/seed000_black_soil.yaml
    # tire contact model (one of: keller, paper)
    contact_model: keller
    # Frohlich concentration factor v; 0 takes the soil description's
    concentration_factor: 0.0
    # soil cone index for the 'paper' contact model; 0 if unused [Pa]
    cone_index: 0.0
    # side of the cells that discretise a tire's contact patch (0.01 gives the same stress
    #   below 5 cm at three times the work) [m]
    contact_cell: 0.02
    # spacing of the depths of the stress profiles, from 0 to 1 m (the stress node's work is
    #   proportional to the number of depths) [m]
    depth_step: 0.05
    # reliable keep-all QoS on every topic (bag replay as fast as possible): a slow node
    #   then delays the graph instead of losing messages
    lossless: false
    # frame of the published loads, patches, profiles and verdicts: the vehicle's ground
    #   frame (REP 105), origin on the ground below the centre of gravity
    frame_id: base_footprint
    # risk classes of stress / precompression stress (one of: terranimo, horn_fleige)
    risk_classes: terranimo
    # judge compaction risk at this depth and below: the subsoil under the plough layer,
    #   which tillage loosens every season (0: the whole profile) [m]
    risk_min_depth: 0.3
    # a soil-moisture reading older than this is stale: Pc is the soil description's again
    #   [s]
    moisture_timeout: 900.0
    # smallest plausible matric suction of a soil-moisture reading; a wetter one is rejected
    #   [Pa]
    min_suction: 1000.0
    # largest plausible matric suction (1.5 MPa: the wilting point, pF 4.2); a drier one is
    #   rejected [Pa]
    max_suction: 1500000.0
'/**/dynamics':
  ros__parameters:
    # largest rate of loads and patches, in sample time (0: every IMU sample); each output
    #   is computed from the IMU sample that is due [Hz]
    publish_rate: 10.0
    # IMU older than this is stale [s]
    imu_timeout: 0.5
    # ground speed older than this is stale (taken as 0) [s]
    speed_timeout: 1.0
    # hitch force older than this is stale (taken as 0) [s]
    hitch_timeout: 1.0
    # tire pressure older than this is stale (nominal inflation used) [s]
    tire_pressure_timeout: 5.0
    # a sample stamped earlier than the last of its input by more than this is rejected [s]
    backwards_tolerance: 0.0
    # expected IMU rate (0: not checked) [Hz]
    imu_rate: 100.0
    # expected ground-speed rate (0: not checked) [Hz]
    speed_rate: 10.0
    # expected hitch-force rate (0: not checked) [Hz]
    hitch_rate: 10.0
    # expected tire-pressure rate per tire (0: not checked) [Hz]
    tire_pressure_rate: 1.0
    # relative deviation of an input's rate from its expected rate that is still OK
    rate_tolerance: 0.2
    # largest plausible |acceleration| per axis [m/s^2]
    max_acceleration: 20.0
    # largest plausible ground speed [m/s]
    max_speed: 20.0
    # largest plausible |hitch force| per axis [N]
    max_hitch_force: 300000.0
    # atmospheric pressure: inflation (gauge) pressure = FluidPressure (absolute) minus
    #   this; the TPMS bridge adds the same value [Pa]
    ambient_pressure: 101325.0
    # smallest plausible inflation pressure [Pa]
    min_tire_pressure: 20000.0
    # largest plausible inflation pressure [Pa]
    max_tire_pressure: 1000000.0
'/**/comparator':
  ros__parameters:
    # field set-up of the buried gauges (relative to config/); empty: no gauges
    gauge_layout: fields/seed000_gauges.yaml
    # compare gauges only while a running gear is this close along the track [m]
    agreement_window: 2.0
    # expected scan rate of the gauge collector (0: not checked) [Hz]
    gauge_rate: 25.0
    # a gauge with no reading for this long is STALE [s]
    gauge_timeout: 2.0
'/**/map':
  ros__parameters:
    # name of the field: a field-map file of another field is refused
    field_name: field
    # field-map file (.npz): continued when it exists, written at shutdown; empty: the map
    #   starts afresh and is not kept
    field_map: ''
    # folder the GeoJSON and GeoTIFF of the map are written to at shutdown (and on
    #   ~/write_outputs); empty: none at shutdown
    output_dir: ''
    # projected CRS of the map (e.g. EPSG:32633); empty: the field map's, or the UTM zone of
    #   the first fix
    crs: ''
    # side of the map's square cells [m]
    map_cell: 0.5
    # spacing of the map's depths from risk_min_depth to the deepest profile depth (memory
    #   grows with their number) [m]
    map_depth_step: 0.1
    # loadings of a cell further apart than this are separate passes (the rear wheels in the
    #   front wheels' track are the same pass) [s]
    pass_gap: 10.0
    # longest gap between two fixes (or headings) a sample is placed between; a longer one
    #   is an outage, left unmapped [s]
    max_fix_gap: 1.0
    # a fix farther than this from the map's worked cells (from its origin before any) is
    #   refused [m]
    max_field_distance: 1000.0
    # GNSS antenna position forward in the body frame (frame_id) [m]
    antenna_x: 0.0
    # GNSS antenna position left in the body frame (frame_id) [m]
    antenna_y: 0.0
    # rate of soilcomp/risk_map, in node time [Hz]
    map_rate: 0.5
    # frame of soilcomp/risk_map: x east, y north (grid of the map's CRS), origin at the
    #   map's origin (a tile corner near the first fix)
    map_frame_id: map
    # no accepted GNSS fix for this long is STALE [s]
    fix_timeout: 1.0
'/**/advisor':
  ros__parameters:
    # publish the advice at least this often while contact patches arrive, in sample time;
    #   at once when its inputs change [s]
    advice_period: 1.0
    # an advice on changed inputs comes no sooner than this after the last advice, in sample
    #   time (on a bumpy track the loads change every sample; one advice costs about ten
    #   verdicts) [s]
    advice_min_gap: 0.25
    # a gear load that changed by more than this fraction of itself (or of the mean gear
    #   load, if that is more) since the last advice is a change of the inputs
    load_tolerance: 0.05
    # accuracy of a measured inflation pressure: one this close to its tire table's range is
    #   within it; an inflation, or a table's lowest pressure for its load and speed, that
    #   changed by more than this since the last advice is a change of the inputs [Pa]
    inflation_tolerance: 5000.0
    # step of the inflation pressures advised (0.1 bar) [Pa]
    inflation_step: 10000.0
    # where the vehicle's load change acts: the hitch (implement, drawbar load; the hitch
    #   force sensor gives what it carries), or centre_of_gravity (ballast, tank fill:
    #   spread like the vehicle's weight) (one of: hitch, centre_of_gravity)
    load_site: hitch
    # ground speed older than this is stale (taken as 0) [s]
    speed_timeout: 1.0
    # hitch force older than this is stale (taken as 0) [s]
    hitch_timeout: 1.0
    # largest plausible ground speed [m/s]
    max_speed: 20.0
    # largest plausible |hitch force| per axis [N]
    max_hitch_force: 300000.0

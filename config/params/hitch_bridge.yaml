# Parameters of hitch_bridge (`hitch_bridge --help` tells what it reads and publishes): their
# defaults, written from the table in soilcomp_ros/pipeline/params.py (`python -m
# soilcomp_ros.pipeline.params hitch_bridge`). Copy the file to set the device and the frames of a
# machine.
'/**/hitch_bridge':
  ros__parameters:
    # python-can interface (socketcan, pcan, kvaser, virtual, ...)
    can_interface: socketcan
    # python-can channel of the bus (a local CAN device)
    can_channel: can0
    # bus bit rate for interfaces that set it; 0 keeps the interface's configuration [bit/s]
    can_bitrate: 0
    # frame of vehicle/hitch_force: the hitch point (origin at the lower-link hitch of the
    #   vehicle description, axes as base_link)
    frame_id: hitch
    # largest age difference of the left and right pin readings that are combined [s]
    max_skew: 0.05
    # rated force of each load pin along x and z; a reading beyond it is refused [N]
    rated_force: 200000.0
    # largest plausible |hitch force| per axis [N]
    max_hitch_force: 300000.0
    # expected hitch-force rate (0: not checked) [Hz]
    hitch_rate: 10.0
    # hitch force older than this is stale (taken as 0) [s]
    hitch_timeout: 1.0
    # relative deviation of an input's rate from its expected rate that is still OK
    rate_tolerance: 0.2
    # records buffered between the reader thread and the executor; the oldest is dropped
    #   when full
    queue_size: 1000

# hitch_bridge: lower-link load pins 0x4E0/0x4E1 over CAN (`hitch_bridge --help`).
hitch_bridge:
  ros__parameters:
    can_interface: socketcan
    can_channel: can0
    can_bitrate: 0
    frame_id: base_link
    max_skew_s: 0.05            # s between left and right pin readings of one pair
    max_force_n: 200000.0       # N, plausibility limit of draft and vertical force
    timeout_s: 1.0
    queue_size: 1000

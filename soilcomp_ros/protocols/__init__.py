"""ROS-free decoding of the sensor wire formats of soilcomp_ros.

Each decoder turns raw frames, sentences or registers into frozen dataclasses in SI units with
a reception timestamp, or into a typed :class:`~soilcomp_ros.protocols.records.ProtocolError`,
for any input: decoders never raise on bad data. A frame or sentence decoder returns a tuple of
the records its input completes (maybe none). Each transport has a
:class:`~soilcomp_ros.protocols.reader.ThreadedReader` that feeds a callback or queue from a
background thread.

=====================  ============================================  =====================
module                 wire format                                   transport reader
=====================  ============================================  =====================
``vbox_can``           VBOX-style GNSS/IMU CAN output (vbox.dbc)     ``can_reader.CanReader``
``tpms``               project TPMS frame (soilcomp_sensors.dbc)     ``can_reader.CanReader``
``load_pins``          project load-pin frames (soilcomp_sensors)    ``can_reader.CanReader``
``nmea``               NMEA 0183 GGA/RMC/VTG + $PACC acceleration    ``nmea.NmeaSerialReader``
``vtn416``             VTN-416-style Modbus register map             ``vtn416.Vtn416Reader``
=====================  ============================================  =====================

``gnss`` checks decoded fixes (solution, HDOP, jumps) and holds the heading at standstill;
``counters`` follows a sender's rolling counter.
"""

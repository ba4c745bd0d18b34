"""TPMS and hitch load-pin frames (soilcomp_sensors.dbc): decoders and the virtual CAN bus."""

import queue

import can
import pytest
from hypothesis import given
from hypothesis import strategies as st

from soilcomp_ros.protocols.can_reader import CanReader
from soilcomp_ros.protocols.dbc import decode_frame, encode_frame, load_dbc, xor_checksum
from soilcomp_ros.protocols.load_pins import HitchForceSample, LoadPinDecoder
from soilcomp_ros.protocols.records import ErrorKind, ProtocolError
from soilcomp_ros.protocols.tpms import TirePressureSample, TpmsDecoder

from .conftest import one

DB = load_dbc("soilcomp_sensors")
TPMS_OK = {"TireIndex": 2, "Pressure": 160_000, "Temperature": 25, "SensorFault": 0,
           "LowBattery": 1, "RapidLeak": 0, "Counter": 7}
PIN_OK = {"ForceX": 12_000, "ForceZ": -3_000, "Overload": 0, "SensorFault": 0, "Counter": 1}

# Hand-built TPMS frame: tire 2, 1600 x 100 Pa, 75 - 50 degC, low battery, counter 7.
TPMS_BODY = bytes([0x02, 0x06, 0x40, 0x4B, 0x02, 0x07, 0x00])
TPMS_GOLDEN = TPMS_BODY + bytes([0x02 ^ 0x06 ^ 0x40 ^ 0x4B ^ 0x02 ^ 0x07])


def pin(name, **values):
    return encode_frame(DB, name, {**PIN_OK, **values})


def test_tpms_golden_frame():
    s = one(TpmsDecoder().decode(0x4F0, TPMS_GOLDEN, 3.0))
    assert s == TirePressureSample(3.0, "tpms_can", 2, 160_000.0, 25.0, True, False, 7)
    assert encode_frame(DB, "TPMS_TIRE", TPMS_OK) == (0x4F0, TPMS_GOLDEN)


def test_tpms_checksum_truncation_and_unknown_id():
    bad = bytearray(TPMS_GOLDEN)
    bad[1] ^= 0x01
    d = TpmsDecoder()
    assert one(d.decode(0x4F0, bytes(bad), 0)).kind is ErrorKind.CHECKSUM
    assert one(d.decode(0x4F0, TPMS_GOLDEN[:7], 0)).kind is ErrorKind.TRUNCATED
    assert one(d.decode(0x4E0, TPMS_GOLDEN, 0)).kind is ErrorKind.UNKNOWN_ID


def test_tpms_not_available_fault_and_range():
    d = TpmsDecoder()
    raw = {**TPMS_OK, "Pressure": 0xFFFF, "Temperature": 100}
    err = one(d.decode(*encode_frame(DB, "TPMS_TIRE", raw, raw=True), 0))
    assert err.kind is ErrorKind.NOT_AVAILABLE
    raw = {**TPMS_OK, "Pressure": 1600, "Temperature": 0xFF}
    s = one(d.decode(*encode_frame(DB, "TPMS_TIRE", raw, raw=True), 0))
    assert s.pressure_pa == 160_000 and s.temperature_c is None
    err = one(d.decode(*encode_frame(DB, "TPMS_TIRE", {**TPMS_OK, "SensorFault": 1}), 0))
    assert err.kind is ErrorKind.SENSOR_FAULT
    raw = {**TPMS_OK, "TireIndex": 200, "Pressure": 1600, "Temperature": 75}  # index > 15
    err = one(d.decode(*encode_frame(DB, "TPMS_TIRE", raw, raw=True), 0))
    assert err.kind is ErrorKind.OUT_OF_RANGE and "TireIndex" in err.detail


def test_load_pins_pair_into_draft_and_vertical_force():
    d = LoadPinDecoder(max_skew_s=0.05)
    assert d.decode(*pin("LOADPIN_LEFT", ForceX=12_000, ForceZ=-3_000), 1.00) == ()
    s = one(d.decode(*pin("LOADPIN_RIGHT", ForceX=10_500, ForceZ=-2_500, Overload=1), 1.01))
    assert isinstance(s, HitchForceSample)
    assert s.draft_force_n == 22_500 and s.vertical_force_n == -5_500
    assert s.overload and s.stamp_s == 1.01
    s = one(d.decode(*pin("LOADPIN_LEFT", ForceX=13_000), 1.02))  # pairs with the latest right
    assert s.draft_force_n == 23_500


def test_load_pin_golden_frame_and_errors():
    # left pin, Fx = -12345 N (0xFFCFC7), Fz = 4000 N (0x000FA0), overload, counter 3
    body = bytes([0xFF, 0xCF, 0xC7, 0x00, 0x0F, 0xA0, 0x31])
    golden = body + bytes([xor_checksum(body)])
    assert decode_frame(DB, 0x4E0, golden, 0, "t")["ForceX"] == -12345
    d = LoadPinDecoder()
    assert one(d.decode(0x4E0, golden[:-1] + b"\x00", 0)).kind is ErrorKind.CHECKSUM
    assert one(d.decode(0x4E0, golden[:5], 0)).kind is ErrorKind.TRUNCATED
    assert one(d.decode(0x4F0, golden, 0)).kind is ErrorKind.UNKNOWN_ID
    assert one(d.decode(*pin("LOADPIN_LEFT", SensorFault=1), 0)).kind is ErrorKind.SENSOR_FAULT
    na = encode_frame(DB, "LOADPIN_LEFT", {**PIN_OK, "ForceX": 0x7FFFFF}, raw=True)
    assert one(d.decode(*na, 0)).kind is ErrorKind.NOT_AVAILABLE
    over = encode_frame(DB, "LOADPIN_LEFT", {**PIN_OK, "ForceX": 600_000}, raw=True)
    assert one(d.decode(*over, 0)).kind is ErrorKind.OUT_OF_RANGE


def test_load_pin_stale_partner_is_reported():
    d = LoadPinDecoder(max_skew_s=0.05)
    d.decode(*pin("LOADPIN_LEFT"), 1.0)
    err = one(d.decode(*pin("LOADPIN_RIGHT"), 1.2))
    assert isinstance(err, ProtocolError) and err.kind is ErrorKind.STALE
    with pytest.raises(ValueError, match="max_skew_s"):
        LoadPinDecoder(max_skew_s=0)


def test_unknown_dbc_name():
    with pytest.raises(ValueError, match="'nope'"):
        load_dbc("nope")


def test_virtual_bus_tpms_and_pins_share_one_reader(can_pair):
    tx, rx = can_pair
    out = queue.Queue()
    with CanReader(rx, [TpmsDecoder(), LoadPinDecoder(max_skew_s=1.0)], out, filter_ids=False):
        for frame_id, data in (
            encode_frame(DB, "TPMS_TIRE", TPMS_OK),
            pin("LOADPIN_LEFT", ForceX=8_000, ForceZ=1_000),
            pin("LOADPIN_RIGHT", ForceX=7_000, ForceZ=1_500),
            (0x7FF, bytes(8)),
        ):
            tx.send(can.Message(arbitration_id=frame_id, data=data, is_extended_id=False))
        got = [out.get(timeout=2) for _ in range(3)]
    tire, hitch, unknown = got
    assert isinstance(tire, TirePressureSample) and tire.pressure_pa == 160_000
    assert isinstance(hitch, HitchForceSample)
    assert (hitch.draft_force_n, hitch.vertical_force_n) == (15_000, 2_500)
    assert unknown.kind is ErrorKind.UNKNOWN_ID and "0x7FF" in unknown.detail


def test_reader_rejects_overlapping_decoders(can_pair):
    with pytest.raises(ValueError, match="same frame ids"):
        CanReader(can_pair[1], [TpmsDecoder(), TpmsDecoder()], queue.Queue())


@given(st.integers(0, 15), st.integers(0, 10_000), st.integers(-50, 150))
def test_tpms_round_trip_through_the_dbc(tire, hundreds_pa, temp_c):
    values = {**TPMS_OK, "TireIndex": tire, "Pressure": 100 * hundreds_pa, "Temperature": temp_c}
    s = one(TpmsDecoder().decode(*encode_frame(DB, "TPMS_TIRE", values), 0.0))
    assert (s.tire_index, s.pressure_pa, s.temperature_c) == (tire, 100 * hundreds_pa, temp_c)


def test_a_failed_bus_is_shut_down_and_opened_again():
    # an unplugged adapter: receiving on the bus fails until the reader opens a new one
    import time
    import uuid

    channel = f"soilcomp-{uuid.uuid4().hex}"
    opened = []

    def open_bus():
        opened.append(can.Bus(interface="virtual", channel=channel, receive_own_messages=False))
        return opened[-1]

    tx = can.Bus(interface="virtual", channel=channel, receive_own_messages=False)
    frame = can.Message(arbitration_id=0x4F0, data=TPMS_GOLDEN, is_extended_id=False)
    out = queue.Queue()
    try:
        with CanReader(open_bus, [TpmsDecoder()], out):
            tx.send(frame)
            assert isinstance(out.get(timeout=2), TirePressureSample)
            opened[0].shutdown()                          # the interface is gone
            failure = out.get(timeout=2)
            assert failure.kind is ErrorKind.TRANSPORT and "closed bus" in failure.detail
            deadline = time.monotonic() + 5.0
            while len(opened) < 2:
                assert time.monotonic() < deadline, "the bus was never opened again"
                time.sleep(0.01)
            tx.send(frame)
            assert isinstance(out.get(timeout=2), TirePressureSample)
        assert len(opened) == 2 and all(bus._is_shutdown for bus in opened)
    finally:
        tx.shutdown()


def test_a_bus_given_open_is_reported_failed_not_opened_again(can_pair):
    _, rx = can_pair
    out = queue.Queue()
    with CanReader(rx, [TpmsDecoder()], out):
        rx.shutdown()
        for _ in range(2):
            failure = out.get(timeout=2)
            assert failure.kind is ErrorKind.TRANSPORT and "closed bus" in failure.detail


def test_a_pin_beyond_its_rating_is_refused_by_name_and_never_paired():
    # +480 kN and -430 kN passed the DBC range and summed to a plausible 50 kN draught
    d = LoadPinDecoder(max_skew_s=1.0)
    err = one(d.decode(*pin("LOADPIN_LEFT", ForceX=480_000), 1.00))
    assert isinstance(err, ProtocolError) and err.kind is ErrorKind.OUT_OF_RANGE
    assert "left pin" in err.detail and "480000" in err.detail and "200000" in err.detail
    err = one(d.decode(*pin("LOADPIN_RIGHT", ForceX=-430_000), 1.01))
    assert err.kind is ErrorKind.OUT_OF_RANGE and "right pin" in err.detail
    assert d.decode(*pin("LOADPIN_LEFT", ForceX=10_000), 1.02) == ()  # no right pin to pair
    err = one(d.decode(*pin("LOADPIN_RIGHT", ForceZ=-250_000), 1.03))
    assert err.kind is ErrorKind.OUT_OF_RANGE
    assert "right pin" in err.detail and "force_z" in err.detail
    assert d.decode(*pin("LOADPIN_LEFT", ForceX=11_000), 1.04) == ()  # the refused one is gone
    s = one(d.decode(*pin("LOADPIN_RIGHT", ForceX=200_000), 1.05))  # at the rating: accepted
    assert s.draft_force_n == 211_000
    with pytest.raises(ValueError, match="rated_force_n"):
        LoadPinDecoder(rated_force_n=0)


@pytest.mark.parametrize("decoder", [TpmsDecoder, LoadPinDecoder])
def test_29_bit_frames_are_not_the_11_bit_frames_of_the_same_number(decoder):
    d = decoder()
    frame_id, data = encode_frame(DB, "TPMS_TIRE", TPMS_OK) if decoder is TpmsDecoder \
        else pin("LOADPIN_LEFT")
    err = one(d.decode(frame_id, data, 0.0, extended_id=True))
    assert isinstance(err, ProtocolError) and err.kind is ErrorKind.UNKNOWN_ID
    assert f"0x{frame_id:08X} (29-bit)" in err.detail
    assert not any(isinstance(r, ProtocolError) for r in d.decode(frame_id, data, 0.0))


def test_a_longer_payload_than_the_dbc_defines_is_refused():
    err = one(TpmsDecoder().decode(0x4F0, TPMS_GOLDEN + bytes(4), 0.0))  # a CAN FD frame
    assert err.kind is ErrorKind.MALFORMED and "12 bytes, expected 8" in err.detail


@pytest.mark.parametrize("filter_ids", [True, False])
def test_reader_keeps_29_bit_ids_apart(can_pair, filter_ids):
    tx, rx = can_pair
    out = queue.Queue()
    with CanReader(rx, [TpmsDecoder()], out, filter_ids=filter_ids):
        tx.send(can.Message(arbitration_id=0x4F0, data=TPMS_GOLDEN, is_extended_id=True))
        tx.send(can.Message(arbitration_id=0x4F0, data=TPMS_GOLDEN, is_extended_id=False))
        got = [out.get(timeout=2) for _ in range(1 if filter_ids else 2)]
        with pytest.raises(queue.Empty):
            out.get(timeout=0.1)
    assert isinstance(got[-1], TirePressureSample)
    if not filter_ids:
        assert got[0].kind is ErrorKind.UNKNOWN_ID and "0x000004F0 (29-bit)" in got[0].detail

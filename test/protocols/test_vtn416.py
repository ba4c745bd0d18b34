"""VTN-416-style register map: decoder unit tests and a pymodbus TCP server on loopback."""

import math
import queue

import pytest
from hypothesis import given
from hypothesis import strategies as st
from pymodbus.client import ModbusSerialClient, ModbusTcpClient

from soilcomp_ros.protocols.records import ErrorKind, ProtocolError
from soilcomp_ros.protocols.vtn416 import (
    FREQUENCY_FAULTS,
    ChannelStatus,
    GaugeChannelReading,
    GaugeScan,
    Vtn416Reader,
    Vtn416RegisterMap,
)

OK = ChannelStatus.OK


def readings(*freq_temp_status):
    return [GaugeChannelReading(i + 1, f, t, s) for i, (f, t, s) in enumerate(freq_temp_status)]


def test_golden_registers():
    # channel 1: 1234.56 Hz = 123456 x 0.01 Hz = 0x0001_E240, -3.5 degC = -35 = 0xFFDD
    regs = [1, 2, 9] + [0] * 13 + [0x0001, 0xE240, 0xFFDD, 0, 0, 0, 0x8000, 0x0001]
    scan = Vtn416RegisterMap(2).decode(regs, 4.0, device_id=3)
    assert isinstance(scan, GaugeScan) and (scan.device_id, scan.scan_counter) == (3, 9)
    c1, c2 = scan.channels
    assert (c1.channel, c1.status, c1.ok) == (1, OK, True)
    assert c1.frequency_hz == pytest.approx(1234.56) and c1.temperature_c == pytest.approx(-3.5)
    assert c2.status == ChannelStatus.OPEN_WIRE | ChannelStatus.THERMISTOR_FAULT
    assert math.isnan(c2.frequency_hz) and math.isnan(c2.temperature_c) and not c2.ok


def test_encode_decode_round_trip_and_band_check():
    m = Vtn416RegisterMap(3, min_frequency_hz=400, max_frequency_hz=6000)
    sent = readings((850.25, 21.3, OK), (7000.0, 20.0, OK), (900.0, 19.0, ChannelStatus.SHORT_WIRE))
    got = m.decode(m.encode(sent, scan_counter=70000), 0.0).channels
    assert got[0] == GaugeChannelReading(1, pytest.approx(850.25), pytest.approx(21.3), OK)
    assert got[1].status == ChannelStatus.FREQUENCY_OUT_OF_RANGE and math.isnan(got[1].frequency_hz)
    assert got[2].status == ChannelStatus.SHORT_WIRE and got[2].temperature_c == pytest.approx(19)
    assert m.decode(m.encode(sent, scan_counter=70000), 0.0).scan_counter == 70000 - 65536


def test_bad_register_blocks_are_error_records():
    m = Vtn416RegisterMap(2)
    regs = m.encode(readings((800, 20, OK), (900, 20, OK)))
    assert m.decode(regs[:-1], 0).kind is ErrorKind.TRUNCATED
    assert m.decode([2] + regs[1:], 0).kind is ErrorKind.MALFORMED  # map version
    err = m.decode(regs[:1] + [1] + regs[2:], 0)  # collector scans fewer channels
    assert err.kind is ErrorKind.MALFORMED and "1 channels" in err.detail
    assert m.decode(regs[:-1] + [70000], 0).kind is ErrorKind.MALFORMED


@pytest.mark.parametrize(
    ("raw", "kept"),
    [
        (0x8001, None),  # -3276.7 degC: made a gauge read 599 kPa instead of 204 kPa
        (0x7FFF, None),  # +3276.7 degC
        (0xF9C0, None),  # -160.0 degC
        ((-500) & 0xFFFF, -50.0),
        (1500, 150.0),
        (1501, None),
    ],
)
def test_temperature_outside_the_thermistor_range_is_a_thermistor_fault(raw, kept):
    regs = [1, 1, 9] + [0] * 13 + [0x0001, 0xE240, raw, 0]
    (c1,) = Vtn416RegisterMap(1).decode(regs, 0.0).channels
    assert c1.ok and c1.frequency_hz == pytest.approx(1234.56)  # the frequency is still good
    if kept is None:
        assert math.isnan(c1.temperature_c) and c1.status == ChannelStatus.THERMISTOR_FAULT
    else:
        assert c1.temperature_c == pytest.approx(kept) and c1.status == OK


def test_a_thermistor_fault_flagged_by_the_collector_drops_its_value():
    regs = [1, 1, 9] + [0] * 13 + [0x0001, 0xE240, 200, int(ChannelStatus.THERMISTOR_FAULT)]
    (c1,) = Vtn416RegisterMap(1).decode(regs, 0.0).channels
    assert math.isnan(c1.temperature_c) and c1.ok


def test_header_and_status_words_outside_the_map_are_malformed():
    m = Vtn416RegisterMap(1)
    regs = m.encode(readings((800, 20, OK)))
    err = m.decode(regs[:1] + [33] + regs[2:], 0)
    assert err.kind is ErrorKind.MALFORMED and "33 channels" in err.detail
    err = m.decode(regs[:-1] + [0x0040], 0)
    assert err.kind is ErrorKind.MALFORMED and "channel 1 status 0x0040" in err.detail


def test_read_blocks_respect_modbus_limit():
    assert Vtn416RegisterMap(8).read_blocks() == [(0, 48)]
    blocks = Vtn416RegisterMap(32).read_blocks()
    assert blocks == [(0, 124), (124, 20)]
    assert sum(n for _, n in blocks) == 16 + 4 * 32


@pytest.mark.parametrize("channels", [0, 33, 2.0])
def test_channel_count_is_validated(channels):
    with pytest.raises(ValueError, match="channels"):
        Vtn416RegisterMap(channels)


def test_encode_rejects_wrong_length():
    with pytest.raises(ValueError, match="2 entries"):
        Vtn416RegisterMap(2).encode(readings((800, 20, OK)))


def test_modbus_tcp_server_end_to_end(modbus_server):
    m = Vtn416RegisterMap(32)  # two requests per scan
    server = modbus_server(m.register_count, device_id=5)
    sent = readings(*[(500.0 + 100 * i, 10.0 + i, OK) for i in range(32)])
    sent[6] = GaugeChannelReading(7, 0.0, 15.0, ChannelStatus.OPEN_WIRE)
    server.bank[:] = m.encode(sent, scan_counter=1)
    out = queue.Queue()
    client = ModbusTcpClient("127.0.0.1", port=server.port, timeout=1)
    with Vtn416Reader(client, out, register_map=m, device_id=5, period_s=0.01):
        first = out.get(timeout=3)
        server.bank[2] = 2  # next scan
        second = out.get(timeout=3)
    assert isinstance(first, GaugeScan) and first.scan_counter == 1
    assert second.scan_counter == 2  # repeated counters in between were skipped
    assert [c.frequency_hz for c in first.channels[:3]] == pytest.approx([500, 600, 700])
    assert first.channels[31].temperature_c == pytest.approx(41.0)
    assert first.channels[6].status == ChannelStatus.OPEN_WIRE
    assert math.isnan(first.channels[6].frequency_hz)


def test_modbus_rtu_over_a_serial_link(modbus_server):
    m = Vtn416RegisterMap(4)
    server = modbus_server(m.register_count, device_id=2, transport="rtu")
    server.bank[:] = m.encode(readings(*[(1000.0 + i, 18.5, OK) for i in range(4)]), 42)
    out = queue.Queue()
    client = ModbusSerialClient(server.serial_port, baudrate=115200, timeout=1)
    with Vtn416Reader(client, out, register_map=m, device_id=2, period_s=0.04):
        scan = out.get(timeout=3)
    assert isinstance(scan, GaugeScan) and scan.scan_counter == 42
    assert [c.frequency_hz for c in scan.channels] == pytest.approx([1000, 1001, 1002, 1003])
    assert all(c.temperature_c == pytest.approx(18.5) for c in scan.channels)


def test_modbus_wrong_device_and_dead_server_keep_the_loop_alive(modbus_server):
    m = Vtn416RegisterMap(2)
    server = modbus_server(m.register_count, device_id=5)
    server.bank[:] = m.encode(readings((800, 20, OK), (900, 20, OK)))
    out = queue.Queue()
    client = ModbusTcpClient("127.0.0.1", port=server.port, timeout=0.3, retries=0)
    reader = Vtn416Reader(client, out, register_map=m, device_id=9, period_s=0.01).start()
    try:
        err = out.get(timeout=3)
        assert isinstance(err, ProtocolError) and err.kind is ErrorKind.DEVICE
        assert "device_id=9" in err.detail
        server.stop()
        while (rec := out.get(timeout=5)).kind is ErrorKind.DEVICE:
            pass
        assert rec.kind is ErrorKind.TRANSPORT
        assert reader.running
    finally:
        reader.stop()
    assert not reader.running


def test_a_collector_that_comes_back_is_read_again(modbus_server):
    m = Vtn416RegisterMap(1)
    server = modbus_server(m.register_count)
    server.bank[:] = m.encode(readings((800, 20, OK)))
    out = queue.Queue()
    client = ModbusTcpClient("127.0.0.1", port=server.port, timeout=0.3, retries=0)
    with Vtn416Reader(client, out, register_map=m, period_s=0.01):
        assert isinstance(out.get(timeout=3), GaugeScan)
        server.stop()                                   # the collector's link is down
        while not isinstance(out.get(timeout=5), ProtocolError):
            pass
        back = modbus_server(m.register_count, port=server.port)
        back.bank[:] = m.encode(readings((900, 20, OK)))
        while not isinstance(rec := out.get(timeout=5), GaugeScan) or \
                rec.channels[0].frequency_hz != 900:
            pass


class _RaisingMap(Vtn416RegisterMap):
    """A register map with a bug on odd scans: the reader must not take it for the link."""

    def decode(self, registers, stamp_s, *, device_id=1):
        if registers[2] % 2:
            raise IndexError("channel 9")
        return super().decode(registers, stamp_s, device_id=device_id)


def test_a_decoder_exception_is_a_record_not_a_lost_link(modbus_server):
    m = _RaisingMap(1)
    server = modbus_server(m.register_count)
    server.bank[:] = m.encode(readings((800, 20, OK)), scan_counter=1)
    out = queue.Queue()
    client = ModbusTcpClient("127.0.0.1", port=server.port, timeout=1)
    with Vtn416Reader(client, out, register_map=m, period_s=0.01) as reader:
        err = out.get(timeout=3)
        server.bank[2] = 2
        while not isinstance(scan := out.get(timeout=3), GaugeScan):
            assert scan.kind is ErrorKind.MALFORMED
        assert reader.running
    assert err.kind is ErrorKind.MALFORMED and "decoder raised IndexError" in err.detail
    assert scan.scan_counter == 2


def test_scan_counter_going_back_or_jumping_is_reported_per_collector(modbus_server):
    m = Vtn416RegisterMap(1)
    server = modbus_server(m.register_count, device_id=4)
    server.bank[:] = m.encode(readings((800, 20, OK)), scan_counter=10)
    out = queue.Queue()
    client = ModbusTcpClient("127.0.0.1", port=server.port, timeout=1)
    got = []
    with Vtn416Reader(client, out, register_map=m, device_id=4, period_s=0.01):
        for counter in (10, 5, 6, 20000, 7, 8):
            server.bank[2] = counter
            got.append(out.get(timeout=3))
        with pytest.raises(queue.Empty):
            out.get(timeout=0.1)  # a refused scan read again is not reported again
    scans = [r.scan_counter for r in got if isinstance(r, GaugeScan)]
    assert scans == [10, 6, 7, 8]  # 6 confirms the restart at 5; 7 continues 6
    back, jump = (r for r in got if isinstance(r, ProtocolError))
    assert back.kind is ErrorKind.SEQUENCE and jump.kind is ErrorKind.SEQUENCE
    assert "device_id=4" in back.detail and "back from 10 to 5" in back.detail
    assert "jumped from 6 to 20000" in jump.detail


def test_reader_parameters_are_validated():
    client = ModbusTcpClient("127.0.0.1", port=1)
    with pytest.raises(ValueError, match="device_id"):
        Vtn416Reader(client, queue.Queue(), register_map=Vtn416RegisterMap(1), device_id=0)
    with pytest.raises(ValueError, match="period_s"):
        Vtn416Reader(client, queue.Queue(), register_map=Vtn416RegisterMap(1), period_s=0)
    with pytest.raises(ValueError, match="max_counter_step"):
        Vtn416Reader(client, queue.Queue(), register_map=Vtn416RegisterMap(1),
                     max_counter_step=0)


@given(
    st.lists(
        st.tuples(st.floats(300, 7000), st.floats(-40, 80), st.sampled_from(list(ChannelStatus))),
        min_size=1, max_size=32,
    )
)
def test_round_trip_is_exact_to_one_lsb(values):
    m = Vtn416RegisterMap(len(values))
    scan = m.decode(m.encode(readings(*values)), 0.0)
    band_flag = ChannelStatus.FREQUENCY_OUT_OF_RANGE
    for (f, t, status), got in zip(values, scan.channels, strict=True):
        assert got.status & ~band_flag == status & ~band_flag  # all frequencies are in band
        if status & ChannelStatus.THERMISTOR_FAULT:
            assert math.isnan(got.temperature_c)
        else:
            assert got.temperature_c == pytest.approx(t, abs=0.05 + 1e-9)
        assert got.ok == (status & FREQUENCY_FAULTS == 0)
        if got.ok:
            assert got.frequency_hz == pytest.approx(f, abs=0.005 + 1e-9)
        else:
            assert math.isnan(got.frequency_hz)

"""Real transports for the protocol tests: python-can virtual bus, pymodbus servers, ptys."""

import asyncio
import os
import select
import socket
import threading
import tty
import uuid

import can
import pytest
from pymodbus.server import ModbusSerialServer, ModbusTcpServer
from pymodbus.simulator import DataType, SimData, SimDevice


@pytest.fixture
def can_pair():
    """Two python-can virtual Bus objects on one private channel: (sender, receiver)."""
    channel = f"soilcomp-{uuid.uuid4().hex}"
    tx = can.Bus(interface="virtual", channel=channel, receive_own_messages=False)
    rx = can.Bus(interface="virtual", channel=channel, receive_own_messages=False)
    yield tx, rx
    tx.shutdown()
    rx.shutdown()


class SerialLink:
    """Two ptys joined by a copying thread: a null-modem cable between ``a`` and ``b`` paths."""

    def __init__(self):
        (self._ma, self._sa), (self._mb, self._sb) = os.openpty(), os.openpty()
        for fd in (self._sa, self._sb):
            tty.setraw(fd)
        self.a, self.b = os.ttyname(self._sa), os.ttyname(self._sb)
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._copy, daemon=True)
        self._thread.start()

    def _copy(self):
        peer = {self._ma: self._mb, self._mb: self._ma}
        while not self._stop.is_set():
            ready, _, _ = select.select(list(peer), [], [], 0.02)
            for fd in ready:
                try:
                    os.write(peer[fd], os.read(fd, 4096))
                except OSError:
                    return

    def close(self):
        self._stop.set()
        self._thread.join(1)
        for fd in (self._ma, self._sa, self._mb, self._sb):
            os.close(fd)


class ModbusLoopbackServer:
    """pymodbus server in its own thread; ``bank`` feeds the input registers.

    ``transport="tcp"`` listens on 127.0.0.1:``port`` (default a free one); ``transport="rtu"``
    serves RTU on one end of a :class:`SerialLink`, the client opens ``serial_port``.
    """

    def __init__(self, size, device_id=1, transport="tcp", port=None):
        self.bank = [0] * size
        self.transport = transport
        self.port = self.serial_port = None
        self._link = None
        if transport == "tcp":
            self.port = port
            if port is None:
                with socket.socket() as probe:
                    probe.bind(("127.0.0.1", 0))
                    self.port = probe.getsockname()[1]
        else:
            self._link = SerialLink()
            self.serial_port = self._link.a
        bits = [SimData(0, values=False, datatype=DataType.BITS)]
        regs = [SimData(0, count=size, values=0, datatype=DataType.REGISTERS)]
        self._device = SimDevice(
            id=device_id, simdata=(bits, list(bits), list(regs), list(regs)), action=self._action
        )
        self._loop = asyncio.new_event_loop()
        self._started = threading.Event()
        self._server = None
        self._thread = threading.Thread(target=self._run, daemon=True)

    async def _action(self, func_code, start_address, address, count, registers, values):
        if func_code == 4:
            registers[: len(self.bank)] = self.bank

    def _run(self):
        asyncio.set_event_loop(self._loop)

        async def serve():
            if self.transport == "tcp":
                self._server = ModbusTcpServer(self._device, address=("127.0.0.1", self.port))
            else:
                self._server = ModbusSerialServer(self._device, port=self._link.b, baudrate=115200)
            await self._server.serve_forever(background=True)
            self._started.set()
            await self._server.serving

        self._loop.run_until_complete(serve())

    def start(self):
        self._thread.start()
        assert self._started.wait(5), "modbus server did not start"
        return self

    def stop(self):
        if self._server is not None and self._thread.is_alive():
            asyncio.run_coroutine_threadsafe(self._server.shutdown(), self._loop).result(5)
        self._thread.join(5)
        self._loop.close()
        if self._link is not None:
            self._link.close()
            self._link = None


@pytest.fixture
def modbus_server():
    """Start servers with ``modbus_server(size, device_id=1, transport="tcp"|"rtu", port=None)``."""
    servers = []

    def start(size, device_id=1, transport="tcp", port=None):
        server = ModbusLoopbackServer(size, device_id, transport, port).start()
        servers.append(server)
        return server

    yield start
    for server in servers:
        server.stop()


@pytest.fixture
def pty_pair():
    """Open a pty: (master fd the test writes to, slave device path the reader opens)."""
    master, slave = os.openpty()
    yield master, os.ttyname(slave)
    os.close(master)
    os.close(slave)


def one(records):
    """Return the single record of a decoder's answer."""
    assert len(records) == 1, records
    return records[0]

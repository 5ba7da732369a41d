"""A byte-level stand-in for the LabJack Exodriver (liblabjackusb) with U6s behind it, so that
LabJackPython's real `u6.U6` runs without hardware: it writes its command bytes and reads
response bytes, with checksums, as over USB. Written from LabJackPython 2.3.0's U6 protocol
(u6.py, LabJackPython.py) and the U6 user's guide (section 5): ConfigU6, ReadMem of the
calibration blocks, Feedback with AIN24, StreamConfig, StreamStart, StreamStop and the
StreamData packets, whose scans follow the device's own clock.

`install(exodriver)` puts it where LabJackPython calls the Exodriver (`LabJackPython.staticLib`).
Faults a bench sees are switches on a `StandInU6`: `unplugged`, `silent` (no answer),
`truncated_calibration` (a calibration block cut short), `short_feedback` (a Feedback
response cut short), `overflow_after` (the device's buffer overflowed: auto-recovery ends
with an error-60 packet holding a dummy scan and the count of scans discarded),
`drop_packets` (USB packets lost: the packet counter jumps).
"""

from __future__ import annotations

import ctypes
import math
import struct
import threading
import time
from collections.abc import Callable

U6_PRODUCT_ID = 6


def encode_double(value: float) -> list[int]:
    """LabJack's fixed-point calibration number: int32 integer part, uint32 fraction (LE)."""
    whole = math.floor(value)
    fraction = round((value - whole) * 2**32)
    if fraction == 2**32:
        whole, fraction = whole + 1, 0
    return list(struct.pack("<Ii", fraction, whole))


def stored(value: float) -> float:
    """`value` as the calibration memory holds it (a resolution of 2^-32)."""
    fraction, whole = struct.unpack("<Ii", bytes(encode_double(value)))
    return whole + fraction / 2**32


# The nominal calibration of LabJackPython's u6.CalibrationInfo, per gain index (x1 .. x1000),
# as stored: the ADC codes are made with what LabJackPython will read back.
POSITIVE_SLOPE = [stored(v) for v in (3.1580578e-4, 3.1580578e-5, 3.1580578e-6, 3.1580578e-7)]
NEGATIVE_SLOPE = [stored(v) for v in (-3.158058e-4, -3.158058e-5, -3.158058e-6, -3.158058e-7)]
CENTER = 33523.0
OFFSET = [-10.5869565220, -1.05869565220, -0.105869565220, -0.0105869565220]


def checksum8(data: list[int]) -> int:
    total = sum(data) & 0xFFFF
    total = (total & 0xFF) + (total >> 8)
    return ((total & 0xFF) + (total >> 8)) & 0xFF


def with_checksums(packet: list[int]) -> list[int]:
    """An extended response (byte 1 is 0xF8 or 0xF9): checksum16 over bytes 6..., then
    checksum8 over bytes 1-5, as LabJackPython's setChecksum computes them."""
    total = sum(packet[6:]) & 0xFFFF
    packet[4], packet[5] = total & 0xFF, total >> 8
    packet[0] = checksum8(packet[1:6])
    return packet


class StandInU6:
    """One U6: `volts(channel, t)` is the differential input at AIN`channel` (minus the next
    one) at time t on the device clock (s since the stream started, or since open)."""

    def __init__(
        self,
        serial: int = 360012345,
        volts: Callable[[int, float], float] | None = None,
        clock: Callable[[], float] = time.monotonic,
    ):
        self.serial = serial
        self.volts = volts or (lambda _channel, _t: 0.0)
        self.clock = clock
        self.unplugged = False
        self.silent = False
        self.truncated_calibration = False
        self.short_feedback = False
        self.overflow_after: int | None = None  # the packet number that ends an overflow
        self.overflow_scans = 10  # the scans it discarded, its dummy scan included
        self.drop_packets: set[int] = set()  # packet numbers never delivered
        self.claimed = False
        self.opens = 0
        self.closes = 0
        self.stream: dict | None = None
        self._pending: list[int] = []

    # ---- USB transfers ----------------------------------------------------------------

    # An unplugged U6: the Exodriver's transfers return 0 bytes on a libusb error (never -1,
    # labjackusb.c's LJUSB_DoTransfer), so LabJackPython sees short writes and empty reads.

    def write(self, data: list[int]) -> int:
        if self.unplugged:
            return 0
        self._pending = [] if self.silent else self._respond(data)
        return len(data)

    def read(self, size: int) -> list[int]:
        if self.unplugged:
            return []
        answer, self._pending = self._pending[:size], []
        return answer

    def _respond(self, c: list[int]) -> list[int]:
        if c[:2] == [0xA8, 0xA8]:  # StreamStart
            if self.stream is None:
                return [0xA9, 0xA9, 48, 0]  # STREAM_NOT_CONFIGURED
            self.stream.update(started=time.monotonic(), scan=0, packet=0)
            return [0xA9, 0xA9, 0, 0]
        if c[:2] == [0xB0, 0xB0]:  # StreamStop
            if self.stream is not None:
                self.stream["started"] = None
            return [0xB1, 0xB1, 0, 0]
        if c[1] != 0xF8:
            return [0xB8, 0xB8]  # bad command: as the device answers a bad checksum
        if c[3] == 0x08:  # ConfigU6
            r = [0] * 38
            r[1:4] = [0xF8, 0x10, 0x08]
            r[9:11] = [0x24, 0x01]  # firmware 1.36
            r[11:13] = [0x15, 0x06]  # bootloader 6.21
            r[13:15] = [0x00, 0x02]  # hardware 2.00
            r[15:19] = list(struct.pack("<I", self.serial))
            r[19:21] = [U6_PRODUCT_ID, 0]
            r[21] = 1  # local id
            r[37] = 4  # version info: U6, not Pro
            return with_checksums(r)
        if c[3] == 0x2D:  # ReadMem of the calibration memory
            r = [0] * 40
            r[1:4] = [0xF8, 0x11, 0x2D]
            r[8:40] = self._calibration_block(c[7])
            r = with_checksums(r)
            return r[:20] if self.truncated_calibration else r
        if c[3] == 0x00:  # Feedback
            return self._feedback(c)
        if c[3] == 0x11:  # StreamConfig
            channels = c[6]
            pairs = [(c[14 + 2 * i], c[15 + 2 * i]) for i in range(channels)]
            interval = c[12] | c[13] << 8
            clock = 48e6 if c[11] & 0x08 else 4e6
            if c[11] & 0x02:
                clock /= 256
            self.stream = dict(
                channels=[p[0] for p in pairs],
                gains=[(p[1] >> 4) & 0x3 for p in pairs],
                samples_per_packet=c[8],
                scan_rate=clock / interval,
                started=None,
            )
            return with_checksums([0, 0xF8, 0x01, 0x11, 0, 0, 0, 0])
        r = [0, 0xF8, 0x01, c[3], 0, 0, 1, 0]  # SCRATCH_WRT_FAIL: not emulated
        return with_checksums(r)

    def _calibration_block(self, block: int) -> list[int]:
        if block == 0:
            values = [POSITIVE_SLOPE[0], OFFSET[0], POSITIVE_SLOPE[1], OFFSET[1]]
        elif block == 1:
            values = [POSITIVE_SLOPE[2], OFFSET[2], POSITIVE_SLOPE[3], OFFSET[3]]
        elif block == 2:
            values = [NEGATIVE_SLOPE[0], CENTER, NEGATIVE_SLOPE[1], CENTER]
        elif block == 3:
            values = [NEGATIVE_SLOPE[2], CENTER, NEGATIVE_SLOPE[3], CENTER]
        elif block == 4:
            values = [13200.0, 0.0, 13200.0, 0.0]
        else:
            values = [0.0, 0.0, -92.379, 465.129]  # currents, temperature slope and offset
        return [b for value in values for b in encode_double(value)]

    def _feedback(self, c: list[int]) -> list[int]:
        data, i = [], 7
        while i < len(c):
            if c[i] == 0x02:  # AIN24: channel, resolution | gain << 4, settling | diff << 7
                channel, gain = c[i + 1], (c[i + 2] >> 4) & 0xF
                code = binary(self.volts(channel, self.clock()), gain) * 256  # 24 bits
                data += [code & 0xFF, code >> 8 & 0xFF, code >> 16 & 0xFF]
                i += 4
            elif c[i] == 0:  # padding to a whole word
                i += 1
            else:
                return with_checksums([0, 0xF8, 0x01, 0x00, 0, 0, 1, 0, 0, 0])
        r = [0, 0xF8, 0, 0x00, 0, 0, 0, 0, 0, *data]
        if len(r) % 2:
            r.append(0)
        r[2] = (len(r) - 6) // 2
        r = with_checksums(r)
        return r[:7] if self.short_feedback else r

    # ---- Stream -------------------------------------------------------------------------

    def stream_read(self, size: int, timeout_ms: int) -> bytes:
        """What LJUSB_StreamTO returns: whole packets, as many as asked for once the scan
        clock has made their scans (waiting up to the timeout, then what there is); nothing
        from an unplugged U6 (0 bytes at once, as the Exodriver returns on a USB error)."""
        s = self.stream
        if self.unplugged or s is None or s["started"] is None:
            return b""
        per_packet = s["samples_per_packet"] // len(s["channels"])  # scans
        wanted = max(1, size // (14 + 2 * s["samples_per_packet"]))
        deadline = time.monotonic() + timeout_ms / 1000.0
        packets = []
        while len(packets) < wanted:
            made = int((time.monotonic() - s["started"]) * s["scan_rate"])  # scans so far
            if made >= s["scan"] + self._scans_needed(s, per_packet):
                packet = self._stream_packet(s, per_packet)
                if packet is not None:
                    packets.append(packet)
                continue
            if time.monotonic() >= deadline or self.unplugged:
                break
            time.sleep(0.001)
        return bytes(b for p in packets for b in p)

    def _scans_needed(self, s: dict, per_packet: int) -> int:
        """Scans the next packet's data needs made: the discarded ones too for the packet
        that ends an overflow."""
        if self.overflow_after is not None and s["packet"] == self.overflow_after:
            return self.overflow_scans + per_packet - 1
        return per_packet

    def _stream_packet(self, s: dict, per_packet: int) -> list[int] | None:
        """The next packet, or None when it is lost on the way (its counter is used up)."""
        number = s["packet"]
        s["packet"] += 1
        n = s["samples_per_packet"]
        r = [0] * (14 + 2 * n)
        r[1:4] = [0xF9, 4 + n, 0xC0]
        r[10] = number & 0xFF
        channels = s["channels"]
        scans = []
        if self.overflow_after is not None and number == self.overflow_after:
            # Auto-recovery ended (U3/U6 user's guide, StreamData): errorcode 60, one dummy
            # scan of 0xFFFF samples, and in TimeStamp the scans discarded, the dummy included.
            r[11] = 60
            r[6:10] = list(struct.pack("<I", self.overflow_scans))
            scans.append([0xFFFF] * len(channels))
            s["scan"] += self.overflow_scans
            count = per_packet - 1
        else:
            count = per_packet
        for _ in range(count):
            t = s["scan"] / s["scan_rate"]
            scans.append(
                [binary(self.volts(c, t), g) for c, g in zip(channels, s["gains"], strict=True)]
            )
            s["scan"] += 1
        if number in self.drop_packets:
            return None
        samples = [code for scan in scans for code in scan]
        for j, code in enumerate(samples):
            r[12 + 2 * j], r[13 + 2 * j] = code & 0xFF, code >> 8
        return with_checksums(r)


def binary(volts: float, gain: int) -> int:
    """The 16-bit ADC code of `volts` under the nominal calibration, clipped as the ADC clips."""
    if volts >= 0:
        code = CENTER + volts / POSITIVE_SLOPE[gain]
    else:
        code = CENTER - volts / NEGATIVE_SLOPE[gain]
    return max(0, min(0xFFFF, round(code)))


class _Function:
    """A callable whose restype and errcheck can be set, as on a ctypes function."""

    def __init__(self, body):
        self.body, self.restype, self.errcheck = body, None, None

    def __call__(self, *args):
        return self.body(*args)


class StandInExodriver:
    """The Exodriver's functions LabJackPython calls, over the given U6s."""

    def __init__(self, devices: list[StandInU6]):
        self.devices = devices
        self.handles: dict[int, StandInU6] = {}
        self._next_handle = 100
        self.LJUSB_GetDevCount = _Function(self._count)
        self.LJUSB_OpenDevice = _Function(self._open)
        self.LJUSB_Write = _Function(self._write)
        self.LJUSB_Read = _Function(self._read)
        self.LJUSB_StreamTO = _Function(self._stream)
        self.LJUSB_CloseDevice = _Function(self._close)
        self.LJUSB_IsHandleValid = _Function(lambda h: h in self.handles)
        self.lock = threading.Lock()

    def _plugged(self) -> list[StandInU6]:
        return [d for d in self.devices if not d.unplugged]

    def _count(self, product_id) -> int:
        return len(self._plugged()) if _value(product_id) == U6_PRODUCT_ID else 0

    def _open(self, number, _reserved, product_id):
        plugged = self._plugged()
        if _value(product_id) != U6_PRODUCT_ID or not 1 <= number <= len(plugged):
            _set_errno(19)  # ENODEV
            return None
        device = plugged[number - 1]
        if device.claimed:
            _set_errno(16)  # EBUSY: held by another handle
            return None
        device.claimed = True
        device.opens += 1
        device.stream = None
        with self.lock:
            handle = self._next_handle
            self._next_handle += 1
            self.handles[handle] = device
        return handle

    def _device(self, handle) -> StandInU6:
        device = self.handles.get(_value(handle))
        if device is None:
            raise _exodriver_error(9)  # EBADF
        return device

    def _write(self, handle, buffer, size) -> int:
        data = list(bytes(_array(buffer))[:size])
        try:
            return self._device(handle).write(data)
        except OSError as error:
            raise _exodriver_error(error.errno) from error

    def _read(self, handle, buffer, size) -> int:
        try:
            answer = self._device(handle).read(size)
        except OSError as error:
            raise _exodriver_error(error.errno) from error
        target = _array(buffer)
        for i, b in enumerate(answer):
            target[i] = b
        return len(answer)

    def _stream(self, handle, buffer, size, timeout) -> int:
        try:
            data = self._device(handle).stream_read(size, timeout)
        except OSError as error:
            raise _exodriver_error(error.errno) from error
        ctypes.memmove(_array(buffer), data, len(data))
        return len(data)

    def _close(self, handle) -> None:
        device = self.handles.pop(_value(handle), None)
        if device is not None:
            device.claimed = False
            device.closes += 1
            device.stream = None


class NoExodriver:
    """No Exodriver at all (opening fails as without liblabjackusb), but the close that
    LabJackPython registers at exit for each device it made still finds its function."""

    def LJUSB_CloseDevice(self, _handle):  # noqa: N802, the Exodriver's name
        return None


def _value(x):
    return x.value if hasattr(x, "value") else x


def _array(buffer):
    return buffer._obj if hasattr(buffer, "_obj") else buffer  # ctypes.byref(array)


def _set_errno(number: int) -> None:
    ctypes.set_errno(number)


def _exodriver_error(number: int):
    """What LabJackPython's errcheck raises when an Exodriver call returns -1."""
    import LabJackPython

    return LabJackPython.LabJackException(number, f"Exodriver returned error number {number}")


def install(exodriver: StandInExodriver):
    """Makes LabJackPython use the stand-in; returns what it used before."""
    import contextlib
    import io

    with contextlib.redirect_stdout(io.StringIO()):  # its warning when no Exodriver is found
        import LabJackPython
    previous = LabJackPython.staticLib
    LabJackPython.staticLib = exodriver
    LabJackPython._os_name = "posix"
    return previous

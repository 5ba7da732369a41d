"""The LabJack U6 in stream mode: the device scans the bridges on its own clock and sends the
scans in USB packets, read by a thread of its own (LabJackPython's `streamConfig`,
`streamStart`, `streamData`, `streamStop`).

Every scan is stamped from the scan clock, t0 + k / rate, k counting every scan the device
made (missed ones included), so that the spacing of the stamps is the device's, not the
host's. t0 is anchored to the host clock (`clock`, ROS time in the node) by the earliest
arrival seen: a packet arrives after its last scan was made, never before, so the smallest
arrival - k / rate over the last second is the least delayed. It is anchored again when
that moves by more than `anchor_bound` (the two clocks drift apart), counted in `anchors`.
Stamps never go back.

Missed scans are counted from the stream itself. When the device's buffer overflowed, its
auto-recovery ends with a packet of errorcode 60 that starts with a dummy scan (all samples
0xFFFF) and holds in its TimeStamp the number of scans discarded, the dummy included (U3/U6
user's guide, StreamData); the dummy is dropped and k moves on by that number. A jump of
the packet counter shows USB packets lost on the way.
"""

from __future__ import annotations

import collections
import contextlib
import math
import threading
import time
from collections.abc import Callable, Sequence

from .daq import DaqError
from .labjack_u6 import GAIN_X1000, LabJackU6, _one_line

PACKET_PERIOD = 0.005  # s: scans per packet are chosen so that a packet comes this often
MIN_SCAN_RATE = 25.0  # Hz: below it LabJackPython chooses the packet size itself
# The U6's maximum scan rates at resolution index 1 (datasheet, table 3.2.1): samples per
# second over every channel, by gain index (x1, x10, x100, x1000); one channel alone: 50 k.
MAX_SAMPLE_RATE = {0: 50000.0, 1: 4400.0, 2: 888.0, 3: 356.0}


def max_scan_rate(gain_index: int, channels: int) -> float:
    return 50000.0 if channels == 1 else MAX_SAMPLE_RATE[gain_index] / channels


def scan_clock_settings(rate: float) -> tuple[int, bool, int, float]:
    """(InternalStreamClockFrequency, DivideClockBy256, ScanInterval, the actual scan rate)
    for a wanted rate, with the clocks LabJackPython would choose, the interval rounded to
    the nearest (not down), and the rate the device will really scan at."""
    if rate >= 732.43304:
        clock, internal, divide = 48e6, 1, False
    elif rate >= 61.03515:
        clock, internal, divide = 4e6, 0, False
    else:
        clock, internal, divide = 48e6 / 256, 1, True
    interval = max(1, min(65535, round(clock / rate)))
    return internal, divide, interval, clock / interval


class ScanClock:
    """Stamps for scans k = 0, 1, ...: t0 + k / rate, anchored as the module says."""

    def __init__(self, rate: float, anchor_bound: float = 0.02, window: float = 1.0):
        self.rate = rate
        self.anchor_bound = anchor_bound
        self.window = window
        self.t0: float | None = None
        self.anchors = 0
        self._offsets: collections.deque[tuple[float, float]] = collections.deque()
        self._last = -math.inf

    def arrived(self, last_scan: int, arrival: float) -> None:
        """A packet holding scans up to `last_scan` arrived at host time `arrival`."""
        offset = arrival - last_scan / self.rate
        self._offsets.append((arrival, offset))
        while self._offsets and arrival - self._offsets[0][0] > self.window:
            self._offsets.popleft()
        earliest = min(o for _, o in self._offsets)
        if self.t0 is None:
            self.t0, self.anchors, self._first = offset, 1, arrival
        elif earliest < self.t0 and (
            self.t0 - earliest > self.anchor_bound or arrival - self._first < self.window
        ):
            # Earlier than the anchor: in the first window a less delayed packet refines it;
            # later only a drift beyond the bound moves it, so that the stamps stay evenly
            # spaced.
            if self.t0 - earliest > self.anchor_bound:
                self.anchors += 1
            self.t0 = earliest
        elif (
            earliest - self.t0 > self.anchor_bound and arrival - self._offsets[0][0] >= self.window
        ):
            # Every packet of the last window was later than the bound: the device's clock is
            # slower than the host's.
            self.t0 = earliest
            self.anchors += 1

    def stamp(self, scan: int) -> float:
        stamp = max(self.t0 + scan / self.rate, self._last + 0.5 / self.rate)
        self._last = stamp
        return stamp


class LabJackU6Stream:
    """A DaqDevice whose `read_scans()` returns every scan since the last call, stamped."""

    def __init__(
        self,
        channels: Sequence[int] = (0, 2),
        gain_index: int = GAIN_X1000,
        scan_rate: float = 150.0,
        resolution_index: int = 0,
        u6_module=None,
        serial: int | None = None,
        clock: Callable[[], float] = time.monotonic,
        anchor_bound: float = 0.02,
        max_queue: int = 10000,
    ):
        # The channel checks and the open sequence are command/response mode's.
        self._command = LabJackU6(channels, gain_index, 0, u6_module, serial)
        n = len(self._command.channels)
        if n > 24:
            raise ValueError("channels: at most 24 in one stream")
        limit = max_scan_rate(gain_index, n)
        if not (math.isfinite(scan_rate) and MIN_SCAN_RATE <= scan_rate <= limit):
            raise ValueError(
                f"scan_rate: {MIN_SCAN_RATE:g} to {limit:g} Hz for {n} channel(s) at gain index "
                f"{gain_index} (the U6's stream limit), got {scan_rate!r}"
            )
        if resolution_index not in range(0, 9):
            raise ValueError("resolution_index: 0 (as 1) to 8 in stream mode")
        self.channels = self._command.channels
        self.range_volts = self._command.range_volts
        self.resolution_index = max(1, resolution_index)
        self._clock_settings = scan_clock_settings(scan_rate)
        self.scan_rate = self._clock_settings[3]  # what the device's divider gives
        self._clock = clock
        self._anchor_bound = anchor_bound
        self._queue: collections.deque[tuple[float, list[float]]] = collections.deque(
            maxlen=max_queue
        )
        self._lock = threading.Lock()
        self._thread: threading.Thread | None = None
        self._stop = threading.Event()
        self._error: str | None = None
        self.scan_clock: ScanClock | None = None
        self.missed_scans = 0
        self.lost_packets = 0
        self.dropped_scans = 0  # read by nobody for max_queue scans: the oldest went
        self.serial_number = None

    @property
    def anchors(self) -> int:
        return self.scan_clock.anchors if self.scan_clock else 0

    def open(self) -> None:
        self._command.open()  # closes what it opened on any failure
        device = self._command._device
        self.serial_number = self._command.serial_number
        n = len(self.channels)
        # Whole scans per packet, under 25 samples so that LabJackPython reads one packet at a
        # time (the dummy scan of an auto-recovery packet then opens its block).
        scans_per_packet = max(1, min(24 // n, round(self.scan_rate * PACKET_PERIOD)))
        internal, divide, interval, _ = self._clock_settings
        try:
            with contextlib.suppress(Exception):  # left streaming by a process that died
                device.streamStop()
            device.streamConfig(
                NumChannels=n,
                ResolutionIndex=self.resolution_index,
                SettlingFactor=0,
                SamplesPerPacket=scans_per_packet * n,  # whole scans: a lost packet
                ChannelNumbers=list(self.channels),  # leaves the channels aligned
                ChannelOptions=[0x80 | (self._command.gain_index << 4)] * n,  # differential
                InternalStreamClockFrequency=internal,
                DivideClockBy256=divide,
                ScanInterval=interval,
            )
            device.streamStart()
        except Exception as error:
            self._command.close()
            raise DaqError(f"the LabJack U6 did not start streaming: {_one_line(error)}") from error
        self.scan_clock = ScanClock(self.scan_rate, self._anchor_bound)
        self.missed_scans = self.lost_packets = 0
        self._error = None
        self._stop.clear()
        self._thread = threading.Thread(target=self._read_stream, args=(device,), daemon=True)
        self._thread.start()

    def _read_stream(self, device) -> None:
        n = len(self.channels)
        per_packet = device.streamSamplesPerPacket // n
        packet_period = per_packet / self.scan_rate
        # No data for this long is a device gone: the Exodriver answers a USB error with 0
        # bytes, never an error, so an unplugged U6 reads as an endless silence.
        stall = max(1.0, 10.0 * packet_period)
        scan = -1  # index of the last scan received
        expected_packet = 0  # the first packet after StreamStart
        last_data = time.monotonic()
        try:
            for block in device.streamData():
                if self._stop.is_set():
                    return
                if block is None:
                    if time.monotonic() - last_data > stall:
                        self._error = (
                            f"no scan from the LabJack U6 for {stall:.1f} s (unplugged, or the "
                            "stream stopped)"
                        )
                        return
                    time.sleep(min(0.005, packet_period / 2))  # not a spin on an empty read
                    continue
                last_data = time.monotonic()
                arrival = self._clock()
                if block["firstPacket"] != expected_packet:
                    lost = (block["firstPacket"] - expected_packet) % 256
                    self.lost_packets += lost
                    self.missed_scans += lost * per_packet
                    scan += lost * per_packet
                expected_packet = (block["firstPacket"] + block["numPackets"]) % 256
                columns = [list(block.get(f"AIN{c}", [])) for c in self.channels]
                if block["missed"]:
                    # One packet per block (whole scans, under 25 samples): its first scan is
                    # the dummy, which stands for one of the discarded scans.
                    columns = [c[1:] for c in columns]
                    self.missed_scans += block["missed"]
                    scan += block["missed"]
                count = min(len(c) for c in columns)
                if count == 0:
                    continue
                self.scan_clock.arrived(scan + count, arrival)
                scans = []
                for i in range(count):
                    scan += 1
                    scans.append((self.scan_clock.stamp(scan), [float(c[i]) for c in columns]))
                with self._lock:
                    overflow = len(self._queue) + len(scans) - (self._queue.maxlen or 0)
                    if self._queue.maxlen and overflow > 0:
                        self.dropped_scans += overflow
                    self._queue.extend(scans)
        except Exception as error:  # the USB link, a short packet: the reader's end
            if not self._stop.is_set():
                self._error = f"USB error streaming from the LabJack U6: {_one_line(error)}"

    def read_scans(self) -> list[tuple[float, list[float]]]:
        """Every scan received since the last call, oldest first. Raises DaqError once the
        stream has failed (and closes the device)."""
        with self._lock:
            scans = list(self._queue)
            self._queue.clear()
        if not scans and self._error is not None:
            error = self._error
            self.close()
            raise DaqError(error)
        return scans

    def read_volts(self) -> list[float]:
        """The newest scan (for the calibration commands, which read one at a time)."""
        deadline = time.monotonic() + 1.0
        while time.monotonic() < deadline:
            scans = self.read_scans()
            if scans:
                return scans[-1][1]
            time.sleep(0.5 / self.scan_rate)
        raise DaqError("the LabJack U6 sent no scan for 1 s")

    def close(self) -> None:
        # The reader ends with its current read (at most LabJackPython's 1.5 s timeout); then
        # the stream stops and the device closes, from this thread alone.
        self._stop.set()
        if self._thread is not None and self._thread is not threading.current_thread():
            self._thread.join(timeout=2.0)
        self._thread = None
        device = self._command._device
        if device is not None:
            with contextlib.suppress(Exception):  # already gone with the USB link
                device.streamStop()
        self._command.close()

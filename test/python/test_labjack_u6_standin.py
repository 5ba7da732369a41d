"""LabJackPython's real `u6.U6` on the byte-level stand-in for the Exodriver (u6_standin.py):
the driver's open sequence, command/response readings and stream mode, and every partial
failure a bench shows (a device that answers nothing, a truncated calibration block, a short
read, an overflowing buffer, lost packets, unplug and replug)."""

import time

import LabJackPython
import numpy as np
import pytest
import u6_standin
from tactile_labjack_driver.acquisition import Acquisition
from tactile_labjack_driver.calibration import Calibration, SensorCalibration
from tactile_labjack_driver.daq import DaqError
from tactile_labjack_driver.labjack_u6 import LabJackU6
from tactile_labjack_driver.labjack_u6_stream import LabJackU6Stream

RATE = 150.0  # Hz, scans per second in stream mode (the U6 allows 178 for 2 bridges at x1000)


def bridges(channel, _t):
    return {0: 0.004, 2: -0.002}.get(channel, 0.0)  # V: the left and right bridge


@pytest.fixture
def u6():
    """One stand-in U6 behind the stand-in Exodriver, for the test's duration."""
    device = u6_standin.StandInU6(volts=bridges)
    previous = u6_standin.install(u6_standin.StandInExodriver([device]))
    yield device
    restore(previous)


def restore(previous):
    """The Exodriver as before (none on this machine). U6 objects LabJackPython made along the
    way close themselves at exit: that close finds a driver that has nothing to close."""
    LabJackPython.staticLib = previous or u6_standin.NoExodriver()


def streamed(seconds, **settings):
    """The stream opened with `settings`, its scans over `seconds`, closed; (stream, scans)."""
    stream = LabJackU6Stream(**settings)
    stream.open()
    try:
        return stream, read_for(stream, seconds)
    finally:
        stream.close()


def read_for(stream, seconds):
    """(arrival, stamp, volts) of every scan read in `seconds`, polled every 10 ms."""
    scans, end = [], time.monotonic() + seconds
    while time.monotonic() < end:
        arrival = time.monotonic()
        scans += [(arrival, stamp, volts) for stamp, volts in stream.read_scans()]
        time.sleep(0.01)
    return scans


def poll_for(acquisition, seconds, enough=None):
    """The samples `acquisition.poll_scans()` gives in `seconds` (or until `enough`)."""
    samples, end = [], time.monotonic() + seconds
    while time.monotonic() < end and (enough is None or len(samples) < enough):
        samples += acquisition.poll_scans()
        time.sleep(0.01)
    return samples


# ---- Command/response -----------------------------------------------------------------


def test_the_real_u6_class_opens_and_reads_both_bridges_on_the_stand_in(u6):
    device = LabJackU6()
    device.open()
    assert device.serial_number == u6.serial
    # 24-bit readings through the U6's calibration: within a microvolt.
    assert device.read_volts() == pytest.approx([0.004, -0.002], abs=1e-6)
    device.close()
    assert (u6.opens, u6.closes, u6.claimed) == (1, 1, False)


@pytest.mark.parametrize(
    "fault, message",
    [
        ("silent", "did not answer while opening"),  # no answer to ConfigU6
        ("truncated_calibration", "short or no answer while opening"),  # struct.error
    ],
)
def test_an_open_that_fails_part_way_is_one_line_and_releases_the_device(u6, fault, message):
    setattr(u6, fault, True)
    with pytest.raises(DaqError, match=message) as raised:
        LabJackU6().open()
    assert "\n" not in str(raised.value)
    assert not u6.claimed and u6.closes == 1  # before: claimed for good ("permission denied")
    setattr(u6, fault, False)
    device = LabJackU6()
    device.open()  # the device is back: it opens
    assert device.read_volts() == pytest.approx([0.004, -0.002], abs=1e-6)


def test_a_short_read_is_one_line_and_closes_the_device(u6):
    device = LabJackU6()
    device.open()
    u6.short_feedback = True
    with pytest.raises(DaqError, match="USB error reading the LabJack U6") as raised:
        device.read_volts()
    assert "\n" not in str(raised.value) and not u6.claimed


def test_a_u6_is_chosen_by_its_serial_number_among_several():
    first, second = u6_standin.StandInU6(serial=360000001), u6_standin.StandInU6(serial=360000002)
    previous = u6_standin.install(u6_standin.StandInExodriver([first, second]))
    try:
        device = LabJackU6(serial=360000002)
        device.open()
        assert device.serial_number == 360000002 and second.claimed and not first.claimed
        device.close()
        with pytest.raises(DaqError, match="with serial number 360000003"):
            LabJackU6(serial=360000003).open()
    finally:
        restore(previous)


# ---- Stream mode ----------------------------------------------------------------------


def test_stream_scans_are_stamped_by_the_scan_clock(u6):
    stream, scans = streamed(2.0, scan_rate=RATE)
    arrivals, stamps = np.array([s[0] for s in scans]), np.array([s[1] for s in scans])
    assert len(scans) == pytest.approx(2.0 * RATE, rel=0.1)
    # After the first second (the anchor settles on the least delayed packet) the stamps are
    # exactly 1 / rate apart: the device's clock, not the host's.
    settled = np.diff(stamps[stamps > stamps[0] + 1.0])
    # The rate the device's divider gives: 4 MHz / 26667 = 149.998 Hz.
    assert stream.scan_rate == pytest.approx(4e6 / 26667)
    assert np.abs(settled - 1.0 / stream.scan_rate).max() < 1e-9
    assert (np.diff(stamps) > 0).all()
    # A scan is never stamped after it was read, and is read within 50 ms.
    latency = arrivals - stamps
    assert latency.min() > -1e-3 and np.percentile(latency, 95) < 0.05
    for _, _, volts in scans:
        assert volts == pytest.approx([0.004, -0.002], abs=1e-6)  # 16-bit stream samples


def test_missed_scans_are_counted_from_the_stream(u6):
    u6.overflow_after = 60  # auto-recovery ends in packet 60: 10 scans discarded
    u6.overflow_scans = 10
    u6.drop_packets = {120}  # one scan per packet at 150 Hz: one scan lost on USB
    stream, scans = streamed(1.2, scan_rate=RATE)
    assert (stream.missed_scans, stream.lost_packets) == (11, 1)
    gaps = np.round(np.diff([s[1] for s in scans]) * stream.scan_rate).astype(int)
    # The stamps keep to the scan clock across both: a gap of 11 scans (the 10 discarded and
    # the dummy), one of 2 (the lost packet); no dummy scan (0xFFFF, +10 mV) is published.
    assert sorted(gaps[gaps > 1].tolist()) == [2, 11]
    assert all(volts == pytest.approx([0.004, -0.002], abs=1e-6) for _, _, volts in scans)


def test_an_unplugged_stream_fails_and_the_acquisition_reconnects_after_replug(u6):
    calibration = Calibration([SensorCalibration("left", 0), SensorCalibration("right", 2)])
    acquisition = Acquisition(
        lambda: LabJackU6Stream(scan_rate=RATE), calibration, time.monotonic, backoff_initial=0.05
    )
    before = poll_for(acquisition, 0.3)
    assert len(before) > 30 and acquisition.state == "connected"
    u6.unplugged = True
    end = time.monotonic() + 2.0
    while time.monotonic() < end and acquisition.state == "connected":
        acquisition.poll_scans()
        time.sleep(0.01)
    assert acquisition.state == "disconnected"
    # The Exodriver answers an unplugged U6 with 0 bytes, never an error: a silence of 1 s.
    assert "no scan from the LabJack U6" in acquisition.last_error
    u6.unplugged = False
    after = poll_for(acquisition, 3.0, enough=30)
    assert len(after) >= 30 and acquisition.last_gap is not None
    assert after[0].stamp > before[-1].stamp
    acquisition.close()
    assert not u6.claimed


def test_the_stamps_follow_the_rate_the_device_really_scans_at(u6):
    # 61 Hz: the 48 MHz / 256 clock divides to 3074, so the U6 scans at 60.9954 Hz.
    stream, scans = streamed(2.5, scan_rate=61.0)
    assert stream.scan_rate == pytest.approx(187500.0 / 3074)
    stamps = np.array([s[1] for s in scans])
    settled = np.diff(stamps[stamps > stamps[0] + 1.0])
    assert np.abs(settled - 3074 / 187500.0).max() < 1e-9  # not 1 / 61: 76 ppm apart


@pytest.mark.parametrize(
    "settings",
    [
        dict(scan_rate=200.0),  # above 178 Hz: 2 bridges at x1000
        dict(scan_rate=10.0),  # LabJackPython would choose the packet size itself
        dict(scan_rate=150.0, resolution_index=9),  # the hi-res converter does not stream
        dict(channels=(0, 2, 4), gain_index=3, scan_rate=150.0),  # 118 Hz for 3 at x1000
    ],
)
def test_stream_settings_beyond_the_u6s_are_refused(settings):
    with pytest.raises(ValueError, match=r"scan_rate|resolution_index"):
        LabJackU6Stream(**settings)


def test_a_lost_first_packet_is_counted(u6):
    u6.drop_packets = {0}
    stream, _ = streamed(0.3, scan_rate=RATE)
    assert (stream.lost_packets, stream.missed_scans) == (1, 1)

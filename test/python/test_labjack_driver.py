"""tactile_labjack_driver without a LabJack: the real LabJackPython on a machine without the
Exodriver, a stand-in for the USB device (the only fake: the hardware), the calibration file,
and the acquisition loop on a simulated clock."""

import itertools
import math
import struct
import subprocess
import sys
import types
from pathlib import Path

import LabJackPython
import pytest
from tactile_labjack_driver.acquisition import Acquisition
from tactile_labjack_driver.calibration import (
    Calibration,
    CalibrationError,
    SensorCalibration,
    default_calibration,
    load_calibration,
    save_calibration,
)
from tactile_labjack_driver.daq import DaqError, FakeDaq, constant_volts
from tactile_labjack_driver.labjack_u6 import LabJackU6

# ---- The LabJack U6 ----------------------------------------------------------------------


def test_missing_exodriver_is_one_clear_message_and_the_import_warning_stays_quiet():
    # A fresh interpreter, so that LabJackPython's import-time warning really happens.
    code = (
        "from tactile_labjack_driver.labjack_u6 import LabJackU6\n"
        "from tactile_labjack_driver.daq import DaqError\n"
        "try:\n    LabJackU6().open()\nexcept DaqError as e:\n    raise SystemExit(str(e))\n"
    )
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert run.returncode == 1
    assert "Exodriver (liblabjackusb) is not installed" in run.stderr
    assert run.stdout == ""  # LabJackPython's "Could not load the Exodriver" print is kept out


class FakeU6Device:
    """The USB device behind u6.U6: what LabJackPython would get from the hardware. Its
    method names are LabJackPython's."""

    def __init__(
        self,
        log,
        open_error=None,
        read_error=None,
        raw=(100, 200),
        config_error=None,
        calibration_error=None,
        usb=None,
    ):
        self.log, self.open_error, self.read_error, self.raw = log, open_error, read_error, raw
        self.config_error, self.calibration_error = config_error, calibration_error
        # The USB interface, shared by every U6 object: claimed by an open handle until closed,
        # as the kernel does.
        self.usb = usb if usb is not None else {"claimed": False}
        self.serialNumber = 360012345

    def open(self, devNumber=None, handleOnly=False, loadCalibration=True):  # noqa: N803
        self.log.append(("open", loadCalibration))
        self.opened_with = dict(devNumber=devNumber, handleOnly=handleOnly)
        if self.open_error:
            raise self.open_error
        if self.usb["claimed"]:
            raise LabJackPython.NullHandleException("Device access or claim error. Please check")
        self.usb["claimed"] = True

    def configU6(self):  # noqa: N802
        self.log.append(("configU6",))
        if self.config_error:
            raise self.config_error

    def getCalibrationData(self):  # noqa: N802
        self.log.append(("getCalibrationData",))
        if self.calibration_error:
            raise self.calibration_error

    def getFeedback(self, *commands):  # noqa: N802
        self.log.append(("getFeedback", commands))
        if self.read_error:
            raise self.read_error
        return list(self.raw)

    def binaryToCalibratedAnalogVoltage(self, gain, raw, is16Bits, resolutionIndex):  # noqa: N802, N803
        assert not is16Bits
        return raw * 1e-6 + gain * 1e-3 + resolutionIndex

    def close(self):
        self.log.append(("close",))
        self.usb["claimed"] = False


def fake_u6(log, **device):
    lj = types.SimpleNamespace(
        LabJackException=LabJackPython.LabJackException,
        NullHandleException=LabJackPython.NullHandleException,
        deviceCount=lambda _product: 1,
    )
    module = types.SimpleNamespace(LabJackPython=lj)
    module.U6 = lambda autoOpen: (  # noqa: N803
        FakeU6Device(log, **device) if not autoOpen else pytest.fail("autoOpen must be False")
    )
    module.AIN24 = lambda **kw: ("AIN24", tuple(sorted(kw.items())))
    return module


def test_u6_opens_configures_then_calibrates_and_reads_one_differential_ain24_per_bridge():
    log = []
    device = LabJackU6(channels=(0, 2), u6_module=fake_u6(log))
    device.open()
    volts = device.read_volts()
    assert [entry[0] for entry in log] == ["open", "configU6", "getCalibrationData", "getFeedback"]
    assert log[0] == ("open", False)  # calibration read after configU6, not during open
    assert log and device._device.opened_with["handleOnly"]  # configured by us, not in open
    commands = log[3][1]
    for channel, command in zip((0, 2), commands, strict=True):
        assert dict(command[1]) == dict(
            PositiveChannel=channel, ResolutionIndex=0, GainIndex=3, Differential=True
        )
    assert volts == pytest.approx([100e-6 + 3e-3, 200e-6 + 3e-3])


@pytest.mark.parametrize(
    "error, message",
    [
        (LabJackPython.NullHandleException(), "no LabJack U6 found on USB"),
        (
            LabJackPython.NullHandleException("Device access or claim error. Please check"),
            "permission denied",
        ),
        (LabJackPython.LabJackException(-1, "timeout"), "did not answer while opening"),
    ],
)
def test_u6_open_failures_each_have_one_clear_message(error, message):
    device = LabJackU6(u6_module=fake_u6([], open_error=error))
    with pytest.raises(DaqError, match=message):
        device.open()


def test_a_u6_is_selected_by_serial_number_and_reports_it():
    log = []
    device = LabJackU6(u6_module=fake_u6(log), serial=360012345)
    device.open()
    assert device.serial_number == 360012345
    other = LabJackU6(u6_module=fake_u6(log), serial=360099999)
    with pytest.raises(DaqError, match=r"no LabJack U6 with serial number 360099999 .*360012345"):
        other.open()
    with pytest.raises(ValueError, match="serial"):
        LabJackU6(u6_module=fake_u6(log), serial="360012345")


@pytest.mark.parametrize(
    "failure",
    [
        dict(config_error=IndexError("list index out of range")),  # no answer to configU6
        dict(config_error=LabJackPython.LabJackException(-1, "timeout")),
        dict(calibration_error=struct.error("unpack requires a buffer of 8 bytes")),
    ],
)
def test_a_u6_that_opens_part_way_is_closed_and_the_next_open_succeeds(failure):
    log, usb = [], {"claimed": False}
    broken = LabJackU6(u6_module=fake_u6(log, usb=usb, **failure))
    with pytest.raises(DaqError) as raised:
        broken.open()
    message = str(raised.value)
    assert "\n" not in message and "LabJack U6" in message
    assert log[-1] == ("close",) and not usb["claimed"]
    # The device answers again: a new open claims it (before the fix: "permission denied").
    healthy = LabJackU6(u6_module=fake_u6(log, usb=usb))
    healthy.open()
    assert healthy.read_volts()


@pytest.mark.parametrize(
    "error", [IndexError("list index out of range"), struct.error("short read"), OSError(5, "EIO")]
)
def test_any_error_during_a_read_is_one_line_and_closes_the_device(error):
    log = []
    device = LabJackU6(u6_module=fake_u6(log, read_error=error))
    device.open()
    with pytest.raises(DaqError, match="USB error reading the LabJack U6: ") as raised:
        device.read_volts()
    assert "\n" not in str(raised.value)
    assert log[-1] == ("close",)


def test_the_permission_error_points_to_the_udev_rule():
    denied = LabJackPython.NullHandleException("Device access or claim error. Please check")
    with pytest.raises(DaqError, match=r"udev/install_udev_rule\.sh"):
        LabJackU6(u6_module=fake_u6([], open_error=denied)).open()


def test_a_usb_error_during_a_read_closes_the_device_and_says_so():
    log = []
    device = LabJackU6(u6_module=fake_u6(log, read_error=LabJackPython.LabJackException(-1, "x")))
    device.open()
    with pytest.raises(DaqError, match="USB error reading the LabJack U6"):
        device.read_volts()
    assert log[-1] == ("close",)
    with pytest.raises(DaqError, match="not open"):
        device.read_volts()


@pytest.mark.parametrize(
    "settings, field",
    [
        (dict(channels=()), "channels"),
        (dict(channels=(1,)), "channels"),
        (dict(channels=(14,)), "channels"),
        (dict(gain_index=15), "gain_index"),
        (dict(resolution_index=13), "resolution_index"),
    ],
)
def test_u6_settings_are_checked_before_any_usb_traffic(settings, field):
    with pytest.raises(ValueError, match=field):
        LabJackU6(**settings, u6_module=fake_u6([]))


# ---- Calibration -------------------------------------------------------------------------


def test_volts_become_newtons_with_scale_and_bias():
    sensor = SensorCalibration("left", 0, scale=40.0, bias=0.0125)
    assert sensor.newtons(0.0125) == 0.0
    assert sensor.newtons(0.0375) == pytest.approx(1.0)


def test_the_calibration_file_round_trips_atomically_and_keeps_the_previous_one(tmp_path):
    path = tmp_path / "calibration.yaml"
    first = Calibration([SensorCalibration("left", 0, 40.0, 0.01), SensorCalibration("right", 2)])
    save_calibration(first, path)
    sensor = SensorCalibration("left", 0)
    sensor.set_noise(0.02, 0.21 / 41.0)
    sensor.set_scale(41.0, 0.02, "2026-12-14")
    second = Calibration([sensor])
    save_calibration(second, path)
    assert load_calibration(path) == second
    assert load_calibration(tmp_path / "calibration.yaml.previous") == first
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "calibration.yaml",
        "calibration.yaml.previous",
    ]  # no temporary file left behind


@pytest.mark.parametrize(
    "text, message",
    [
        ("sensors: [", "not YAML"),
        ("- 1\n- 2\n", "'sensors' list"),
        ("sensors: []\n", "at least one"),
        ("sensors:\n- {name: left}\n", "lacks 'channel'"),
        ("sensors:\n- {name: left, channel: 1}\n", "channel"),
        ("sensors:\n- {name: left, channel: 0, scale: 0}\n", "scale"),
        ("sensors:\n- {name: left, channel: 0, bias: .nan}\n", "bias"),
        ("sensors:\n- {name: left, channel: 0, colour: red}\n", "unknown keys"),
        ("sensors:\n- {name: a, channel: 0}\n- {name: a, channel: 2}\n", "duplicates"),
        ("sensors:\n- {name: a, channel: 0, noise_threshold: -1}\n", "noise_threshold"),
        ("sensors:\n- {name: left, channel: false}\n", "channel"),
        ("sensors:\n- {name: left, channel: true}\n", "channel"),
        ("sensors:\n- {name: null, channel: 0}\n", "name"),
        ("sensors:\n- {name: 7, channel: 0}\n", "name"),
        ("sensors:\n- {name: left, channel: 0, scale: yes}\n", "scale"),
        ("sensors:\n- {name: left, channel: 0, bias: '0.1'}\n", "bias"),
        # A threshold under the placeholder scale is in volts, not newtons.
        ("sensors:\n- {name: left, channel: 0, noise_threshold: 3.7e-5}\n", "placeholder"),
        # A threshold computed under another scale than the file's.
        (
            "sensors:\n- {name: left, channel: 0, scale: 6000, scale_date: 2026-12-14, "
            "noise_threshold: 0.2, threshold_scale: 5000}\n",
            "computed under scale 5000",
        ),
        (
            "sensors:\n- {name: left, channel: 0, scale: 6000, scale_date: 2026-12-14, "
            "noise_threshold: 0.2}\n",
            "computed under scale None",
        ),
    ],
)
def test_a_bad_calibration_file_names_what_is_wrong(tmp_path, text, message):
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(CalibrationError, match=message):
        load_calibration(path)


def test_the_file_keeps_its_mode_and_a_new_one_is_world_readable(tmp_path):
    path = tmp_path / "calibration.yaml"
    save_calibration(default_calibration(), path)
    assert path.stat().st_mode & 0o777 == 0o644  # mkstemp's 0600 would lock out the node
    path.chmod(0o640)
    save_calibration(default_calibration(), path)
    assert path.stat().st_mode & 0o777 == 0o640


def test_the_threshold_follows_the_scale_and_is_never_stored_in_volts():
    sensor = SensorCalibration("left", 0)
    sensor.set_noise(15e-6, 37e-6)  # bias first, as on a new bench
    assert sensor.noise_threshold is None and sensor.noise_deviation == 37e-6
    sensor.set_scale(6000.0, 14e-6, "2026-12-14")
    assert sensor.noise_threshold == pytest.approx(37e-6 * 6000.0)
    assert sensor.threshold_scale == 6000.0
    sensor.set_scale(-5000.0, 14e-6, "2026-12-15")  # a new fit: the threshold follows
    assert sensor.noise_threshold == pytest.approx(37e-6 * 5000.0)
    sensor.validate()


def test_a_missing_calibration_file_is_a_calibration_error(tmp_path):
    with pytest.raises(CalibrationError, match="cannot read"):
        load_calibration(tmp_path / "absent.yaml")


# ---- Acquisition -------------------------------------------------------------------------


class Clock:
    def __init__(self):
        self.now = 100.0

    def __call__(self):
        self.now += 0.001  # every look at the clock takes a millisecond
        return self.now


def calibrated():
    return Calibration(
        [SensorCalibration("left", 0, 10.0, 0.1), SensorCalibration("right", 2, 20.0, -0.05)]
    )


def test_samples_are_stamped_at_acquisition_in_newtons_with_increasing_stamps():
    clock = Clock()
    device = FakeDaq(lambda i: (0.1 + 0.01 * i, -0.05), channels=(0, 2))
    acquisition = Acquisition(lambda: device, calibrated(), clock)
    samples = [acquisition.poll() for _ in range(5)]
    stamps = [s.stamp for s in samples]
    assert all(b > a for a, b in itertools.pairwise(stamps))
    assert [s.forces[0] for s in samples] == pytest.approx([0.0, 0.1, 0.2, 0.3, 0.4])
    assert [s.forces[1] for s in samples] == pytest.approx([0.0] * 5)


def test_a_lost_device_never_repeats_old_values_and_reconnects_with_backoff_reporting_the_gap():
    clock = Clock()
    device = FakeDaq(constant_volts(0.2, 0.0), fail_read={3}, fail_open={1, 2})
    acquisition = Acquisition(lambda: device, calibrated(), clock, backoff_initial=0.1)
    results = []
    while clock.now < 101.0:
        results.append(acquisition.poll())
    first_none = results.index(None)
    assert first_none == 3
    assert acquisition.last_gap is not None
    gap = acquisition.last_gap
    # The failed read, then two failed opens: waits of 0.1, 0.2 and 0.4 s before readings resume.
    assert gap.end - gap.start == pytest.approx(0.1 + 0.2 + 0.4, abs=0.01)
    assert "USB error" in gap.reason or "no device" in gap.reason
    resumed = next(i for i in range(first_none, len(results)) if results[i] is not None)
    assert all(r is None for r in results[first_none:resumed])
    assert acquisition.state == "connected"


def test_tare_zeroes_a_biased_signal():
    clock = Clock()
    device = FakeDaq(constant_volts(0.3, 0.1))
    acquisition = Acquisition(lambda: device, calibrated(), clock)
    assert acquisition.poll().forces == pytest.approx([2.0, 3.0])
    assert acquisition.tare(10) == pytest.approx([0.3, 0.1])
    assert acquisition.poll().forces == pytest.approx([0.0, 0.0])


def test_tare_on_a_dead_device_fails_clearly_and_keeps_the_bias():
    device = FakeDaq(constant_volts(0.3, 0.1), fail_open={0})
    calibration = calibrated()
    acquisition = Acquisition(lambda: device, calibration, Clock())
    with pytest.raises(DaqError, match="cannot tare"):
        acquisition.tare(10)
    assert calibration.sensors[0].bias == 0.1


def test_nan_from_the_device_is_a_failure_not_a_sample():
    device = FakeDaq(lambda i: (float("nan"), 0.0))
    acquisition = Acquisition(lambda: device, calibrated(), Clock())
    assert acquisition.poll() is None
    assert acquisition.state == "disconnected"


def test_smoothing_is_a_moving_average():
    device = FakeDaq(lambda i: (0.1 if i == 0 else 0.2, -0.05))
    acquisition = Acquisition(lambda: device, calibrated(), Clock(), smoothing=0.5)
    forces = [acquisition.poll().forces[0] for _ in range(3)]
    assert forces == pytest.approx([0.0, 0.5, 0.75])


def test_the_default_calibration_is_tiagos_two_bridges():
    calibration = default_calibration()
    assert calibration.names == ["left", "right"]
    assert calibration.channels == (0, 2)


def test_the_udev_rule_installs_for_the_u6(tmp_path):
    script = (
        Path(__file__).resolve().parents[2] / "tactile_labjack_driver/udev/install_udev_rule.sh"
    )
    run = subprocess.run(
        ["bash", str(script)],
        env={"UDEV_RULES_DIR": str(tmp_path), "PATH": "/usr/bin:/bin"},
        capture_output=True,
        text=True,
    )
    assert run.returncode == 0, run.stderr
    rule = (tmp_path / "70-labjack-u6.rules").read_text()
    # LabJack's USB vendor id and the U6's product id.
    assert 'ATTRS{idVendor}=="0cd5"' in rule and 'ATTRS{idProduct}=="0006"' in rule
    assert (tmp_path / "70-labjack-u6.rules").stat().st_mode & 0o777 == 0o644


# ---- Saturation and the tare ---------------------------------------------------------------


def test_a_reading_at_the_range_limit_is_no_force_and_is_named():
    volts = iter([(0.005, 0.001), (0.0125, 0.001), (0.005, -0.02), (0.006, 0.001)])
    device = FakeDaq(lambda _i: next(volts), range_volts=0.01)  # the U6's +-10 mV at x1000
    acquisition = Acquisition(lambda: device, calibrated(), Clock(), smoothing=0.5)
    samples = [acquisition.poll() for _ in range(4)]
    assert [s.saturated for s in samples] == [
        [False, False],
        [True, False],
        [False, True],
        [False, False],
    ]
    assert math.isnan(samples[1].forces[0]) and not math.isnan(samples[1].forces[1])
    assert math.isnan(samples[2].forces[1])
    # Back in range: a number again. Left averages its two readings since the clipped one,
    # right restarts from its new reading.
    left = 0.5 * 10.0 * (0.006 - 0.1) + 0.5 * 10.0 * (0.005 - 0.1)
    assert samples[3].forces == pytest.approx([left, 20.0 * (0.001 + 0.05)])
    assert acquisition.saturated_samples == 2


def test_the_u6_reports_its_input_range_per_gain():
    assert [LabJackU6(gain_index=g, u6_module=fake_u6([])).range_volts for g in range(4)] == [
        10.0,
        1.0,
        0.1,
        0.01,
    ]


def test_a_tare_is_taken_while_samples_keep_coming():
    device = FakeDaq(constant_volts(0.3, 0.1))
    acquisition = Acquisition(lambda: device, calibrated(), Clock())
    request = acquisition.request_tare(readings=5, max_force=5.0)
    published = [acquisition.poll() for _ in range(8)]
    assert all(s is not None for s in published)  # nothing held back by the tare
    assert request.done.is_set() and request.biases == pytest.approx([0.3, 0.1])
    assert published[-1].forces == pytest.approx([0.0, 0.0])


def test_a_tare_on_a_loaded_sensor_is_refused_and_keeps_the_bias():
    device = FakeDaq(constant_volts(0.3, 0.1))  # 2 N and 3 N under calibrated()
    calibration = calibrated()
    acquisition = Acquisition(lambda: device, calibration, Clock())
    request = acquisition.request_tare(readings=3, max_force=2.5)
    for _ in range(3):
        acquisition.poll()
    assert request.done.is_set() and request.biases is None
    assert "right reads 3 N" in request.error and "left" not in request.error
    assert [s.bias for s in calibration.sensors] == [0.1, -0.05]


def test_a_tare_ends_with_an_error_when_the_device_fails_during_it():
    device = FakeDaq(constant_volts(0.3, 0.1), fail_read={2})
    acquisition = Acquisition(lambda: device, calibrated(), Clock())
    request = acquisition.request_tare(readings=10, max_force=5.0)
    for _ in range(3):
        acquisition.poll()
    assert request.done.is_set() and "failed during the tare" in request.error


@pytest.mark.parametrize("readings, max_force", [(0, 1.0), (10, 0.0), (10, -1.0)])
def test_a_tare_with_bad_settings_is_refused_before_it_starts(readings, max_force):
    acquisition = Acquisition(lambda: FakeDaq(constant_volts(0, 0)), calibrated(), Clock())
    with pytest.raises(ValueError):
        acquisition.request_tare(readings, max_force)


def test_a_tare_with_a_clipped_reading_is_refused():
    volts = iter([(0.005, 0.001), (0.0125, 0.001), (0.005, 0.001)])
    device = FakeDaq(lambda _i: next(volts), range_volts=0.01)
    calibration = calibrated()
    acquisition = Acquisition(lambda: device, calibration, Clock())
    request = acquisition.request_tare(readings=3, max_force=100.0)
    for _ in range(3):
        acquisition.poll()
    assert request.biases is None and "left at the limit of the input range" in request.error
    assert [s.bias for s in calibration.sensors] == [0.1, -0.05]


def test_a_tare_cancelled_while_it_completes_changes_nothing():
    device = FakeDaq(constant_volts(0.3, 0.1))
    calibration = calibrated()
    acquisition = Acquisition(lambda: device, calibration, Clock())
    request = acquisition.request_tare(readings=1, max_force=100.0)
    # The service gives up (its timeout) just as the loop hands the last reading over.
    original = calibration.sensors[0].newtons

    def cancel_first(volts):
        acquisition.cancel_tare("timed out")
        return original(volts)

    calibration.sensors[0].newtons = cancel_first
    acquisition.poll()
    assert request.biases is None and request.error == "timed out"
    assert [s.bias for s in calibration.sensors] == [0.1, -0.05]


@pytest.mark.parametrize("readings", [float("nan"), "5", 2.5, True])
def test_a_tare_takes_a_whole_number_of_readings(readings):
    acquisition = Acquisition(lambda: FakeDaq(constant_volts(0, 0)), calibrated(), Clock())
    with pytest.raises(ValueError, match="readings"):
        acquisition.request_tare(readings, 1.0)


def test_the_publisher_drops_a_threshold_that_no_longer_matches_its_scale(tmp_path):
    path = tmp_path / "c.yaml"
    path.write_text(
        "sensors:\n- {name: left, channel: 0, scale: 6000, scale_date: 2026-12-14, "
        "noise_threshold: 0.2, threshold_scale: 5000}\n"
    )
    with pytest.raises(CalibrationError, match="computed under scale 5000"):
        load_calibration(path)
    lenient = load_calibration(path, drop_bad_thresholds=True)
    assert lenient.sensors[0].noise_threshold is None and lenient.sensors[0].scale == 6000
    assert "computed under scale 5000" in lenient.dropped[0]
    path.write_text("sensors:\n- {name: left, channel: 0, scale: 0}\n")
    with pytest.raises(CalibrationError, match="scale"):  # anything else still refused
        load_calibration(path, drop_bad_thresholds=True)


@pytest.mark.parametrize(
    "entry, message",
    [
        ("scale_date: ''", "scale_date"),
        ("scale_date: false", "scale_date"),
        ("scale_date: yesterday", "scale_date"),
        ("scale_date: 2024-13-45", "month must be in 1..12"),
        (
            "scale: 6000, scale_date: 2026-12-14, noise_threshold: 99, threshold_scale: 6000, "
            "noise_deviation: 3.0e-5",
            "is not noise_deviation x",
        ),
    ],
)
def test_a_calibration_date_and_threshold_must_be_what_they_say(tmp_path, entry, message):
    path = tmp_path / "c.yaml"
    path.write_text(f"sensors:\n- {{name: left, channel: 0, {entry}}}\n")
    with pytest.raises(CalibrationError, match=message):
        load_calibration(path)


def test_a_threshold_written_by_hand_follows_a_new_scale():
    sensor = SensorCalibration(
        "left",
        0,
        6000.0,
        0.0,
        noise_threshold=0.21,
        scale_date="2026-12-01",
        threshold_scale=6000.0,
    )
    sensor.validate()
    sensor.set_scale(7000.0, 0.0, "2026-12-14")
    assert sensor.noise_threshold == pytest.approx(0.21 * 7000.0 / 6000.0)  # before: None

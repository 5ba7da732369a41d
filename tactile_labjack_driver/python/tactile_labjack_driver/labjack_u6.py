"""The LabJack U6 as a DaqDevice, through LabJackPython's `u6` module.

One `getFeedback` call per reading, with one `AIN24` command per bridge (differential: the
negative input is the next channel, so bridges sit on AIN0/1 and AIN2/3 by default), and the
library's calibrated scalar conversion to volts.
"""

from __future__ import annotations

import contextlib
import io
import struct
import sys
from collections.abc import Sequence
from types import ModuleType

from .daq import DaqError

GAIN_X1000 = 3  # +-10 mV full scale: a load-cell bridge's range
RANGE_VOLTS = {0: 10.0, 1: 1.0, 2: 0.1, 3: 0.01}  # the U6's input range per gain index
UDEV_RULE_HINT = "sudo tactile_labjack_driver/udev/install_udev_rule.sh, in share/ when installed"


def import_u6() -> ModuleType:
    """LabJackPython's u6, with the warning it prints on import (no Exodriver) kept quiet:
    the open() that follows says so in one clear message."""
    with contextlib.redirect_stdout(io.StringIO()):
        try:
            import u6
        except ImportError as error:
            raise DaqError(
                "LabJackPython is not installed: run tools/setup.sh (it pins LabJackPython)"
            ) from error
    return u6


class LabJackU6:
    def __init__(
        self,
        channels: Sequence[int] = (0, 2),
        gain_index: int = GAIN_X1000,
        resolution_index: int = 0,
        u6_module: ModuleType | None = None,
        serial: int | None = None,
    ):
        if not channels:
            raise ValueError("channels: at least one differential channel")
        for channel in channels:
            if channel < 0 or channel > 13 or channel % 2:
                raise ValueError(
                    f"channels: {channel} is not the positive input of a differential pair "
                    "(an even AIN number, 0 to 12)"
                )
        if gain_index not in (0, 1, 2, 3):
            raise ValueError("gain_index: 0 (x1), 1 (x10), 2 (x100) or 3 (x1000)")
        if not 0 <= resolution_index <= 12:
            raise ValueError("resolution_index: 0 (device default) to 12")
        if serial is not None and (isinstance(serial, bool) or not isinstance(serial, int)):
            raise ValueError(f"serial: the U6's serial number (an integer), got {serial!r}")
        self.serial = serial  # None: the first U6 found
        self.channels = tuple(channels)
        self.range_volts = RANGE_VOLTS[gain_index]
        self.gain_index = gain_index
        self.resolution_index = resolution_index
        self._u6 = u6_module
        self._device = None

    def open(self) -> None:
        u6 = self._u6 or import_u6()
        self._u6 = u6
        lj = _labjack_python(u6)
        try:
            device = self._open_first() if self.serial is None else self._open_by_serial()
        except DaqError:
            raise
        except Exception as error:
            raise _open_error(lj, error) from error
        self._device = device
        # LabJackPython reads it from the device while opening.
        self.serial_number = getattr(device, "serialNumber", None) or self.serial
        self._commands = [
            u6.AIN24(
                PositiveChannel=channel,
                ResolutionIndex=self.resolution_index,
                GainIndex=self.gain_index,
                Differential=True,
            )
            for channel in self.channels
        ]

    def _open_one(self, **where):
        """A U6 opened by handle only, then configured here: LabJackPython's own open reads
        the device before the handle is ours, and on a short answer leaves it claimed. Any
        failure from here on closes it."""
        device = self._u6.U6(autoOpen=False)
        with _closed_on_failure(device):
            device.open(handleOnly=True, loadCalibration=False, **where)
            device.configU6()  # also reads the serial number
        return device

    def _calibrated(self, device):
        with _closed_on_failure(device):
            device.getCalibrationData()
        return device

    def _open_first(self):
        return self._calibrated(self._open_one())

    def _open_by_serial(self):
        """Each U6 on USB in turn, until the one with the serial number (closing the others)."""
        count = _labjack_python(self._u6).deviceCount(6)
        seen, errors = [], []
        for number in range(1, count + 1):
            try:
                device = self._open_one(devNumber=number)
            except Exception as error:
                errors.append(_one_line(error))
                continue
            if device.serialNumber == self.serial:
                return self._calibrated(device)
            seen.append(str(device.serialNumber))
            _close_quietly(device)
        found = f"U6s found: {', '.join(seen)}" if seen else "no U6 answered"
        if errors:
            found += f"; {len(errors)} could not be opened ({errors[0]}; permission: "
            found += f"{UDEV_RULE_HINT}, or another process holds it)"
        raise DaqError(f"no LabJack U6 with serial number {self.serial} on USB ({found})")

    def read_volts(self) -> list[float]:
        if self._device is None:
            raise DaqError("the LabJack U6 is not open")
        try:
            raw = self._device.getFeedback(*self._commands)
            return [
                float(
                    self._device.binaryToCalibratedAnalogVoltage(
                        self.gain_index,
                        value,
                        is16Bits=False,
                        resolutionIndex=self.resolution_index,
                    )
                )
                for value in raw
            ]
        except Exception as error:  # LabJackException, OSError, a short or empty answer
            self.close()
            raise DaqError(f"USB error reading the LabJack U6: {_one_line(error)}") from error

    def close(self) -> None:
        device, self._device = self._device, None
        if device is not None:
            _close_quietly(device)


@contextlib.contextmanager
def _closed_on_failure(device):
    """Closes `device` if the block fails, and lets the failure through."""
    try:
        yield
    except Exception:
        _close_quietly(device)
        raise


def _close_quietly(device) -> None:
    with contextlib.suppress(Exception):  # already gone with the USB link
        device.close()


def _one_line(error: BaseException) -> str:
    """`error` as one line; the type is named unless it is LabJackPython's own."""
    text = " ".join(str(error).split())
    module = sys.modules.get("LabJackPython")
    if text and module is not None and isinstance(error, module.LabJackException):
        return text
    return f"{type(error).__name__}: {text}" if text else type(error).__name__


def _open_error(lj: ModuleType, error: Exception) -> DaqError:
    """The one-line DaqError for a failure while opening the first U6, with what to do about
    it (a U6 chosen by serial number is looked for by `_open_by_serial`, which says itself)."""
    if isinstance(error, lj.NullHandleException):
        if "access or claim" in str(error):
            return DaqError(
                "permission denied opening the LabJack U6 (or another process holds it): "
                f"install the udev rule ({UDEV_RULE_HINT}) and replug, or close the other program"
            )
        return DaqError("no LabJack U6 found on USB: check the cable and power")
    if isinstance(error, AttributeError):  # LabJackPython found no liblabjackusb on import
        return DaqError(
            "the LabJack Exodriver (liblabjackusb) is not installed: build it from "
            "https://github.com/labjack/exodriver and install its udev rules"
        )
    if isinstance(error, lj.LabJackException):
        return DaqError(f"the LabJack U6 did not answer while opening: {_one_line(error)}")
    if isinstance(error, (IndexError, struct.error)):
        return DaqError(
            f"the LabJack U6 gave a short or no answer while opening ({_one_line(error)})"
        )
    return DaqError(f"the LabJack U6 failed while opening: {_one_line(error)}")


def _labjack_python(u6: ModuleType) -> ModuleType:
    """The module holding LabJackPython's exceptions, which u6 imported as LabJackPython."""
    return getattr(u6, "LabJackPython", None) or sys.modules["LabJackPython"]

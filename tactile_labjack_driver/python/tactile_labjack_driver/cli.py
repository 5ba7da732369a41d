"""`tactile-labjack`: calibrate the fingertip load cells, on the LabJack U6 or the fake bench.

  tactile-labjack bias         unloaded readings: Table I, a noise threshold, the biases
  tactile-labjack scale        known weights: the volts-to-newtons fit per sensor
  tactile-labjack sensitivity  the coin procedure: the first-touch sensitivity
  tactile-labjack monitor      a live view of each bridge, to check the wiring first

Each reads and writes the calibration file (`--calibration`, atomic, the old one kept as
`.previous`). `--device fake` runs against simulated load cells (Table I's noise), so the
procedures can be tried without hardware; `sensitivity --scripted` needs no person at all.
"""

from __future__ import annotations

import argparse
import datetime
import math
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import yaml
from tqdm import tqdm

from . import procedures
from .acquisition import saturation_limit
from .calibration import (
    CalibrationError,
    default_calibration,
    load_calibration,
    save_calibration,
)
from .daq import DaqError, FakeLoadCells
from .labjack_u6 import LabJackU6

# Where the fake bench writes (in the current directory, never over the robot's).
FAKE_CALIBRATION = Path("out/fake_labjack_calibration.yaml")
PACKAGE = "tactile_grasp_controller"


def robot_calibration_path() -> Path:
    """The file launch/tiago_tactile_gripper.launch reads: the package's
    config/labjack_calibration.yaml, found through ROS (rospkg) or, from a source tree, next
    to this module; never relative to the current directory."""
    try:
        import rospkg

        return Path(rospkg.RosPack().get_path(PACKAGE)) / "config" / "labjack_calibration.yaml"
    except Exception:  # rospkg missing, or the package not on ROS_PACKAGE_PATH
        pass
    for parent in Path(__file__).resolve().parents:
        manifest = parent / "package.xml"
        if manifest.exists() and f"<name>{PACKAGE}</name>" in manifest.read_text():
            return parent / "config" / "labjack_calibration.yaml"
    raise CalibrationError(
        f"cannot find the {PACKAGE} package (source its workspace): give --calibration"
    )


def _open_device(args, calibration):
    if args.device == "fake":
        device = FakeLoadCells(channels=calibration.channels, seed=args.seed)
        clock = device.clock
    else:
        device = LabJackU6(calibration.channels)
        clock = time.monotonic
    device.open()
    return device, clock


def _load(path: Path):
    if path.exists():
        return load_calibration(path)
    print(f"{path} does not exist: starting from TIAGo's two uncalibrated sensors")
    return default_calibration()


def _sensor_index(calibration, name):
    if name not in calibration.names:
        raise CalibrationError(f"--sensor {name}: the calibration has {calibration.names}")
    return calibration.names.index(name)


def _prompt(message: str) -> None:
    input(f"{message} [Enter] ")


def run_bias(args) -> int:
    calibration = _load(args.calibration)
    unscaled = [s.name for s in calibration.sensors if not s.scaled]
    if unscaled:
        print(
            f"note: {', '.join(unscaled)} still have the placeholder scale: their noise is kept "
            "in volts and becomes a threshold in newtons when `tactile-labjack scale` fits them"
        )
    device, _ = _open_device(args, calibration)
    rows = np.empty((args.readings, len(calibration.sensors)))
    try:
        for i in tqdm(range(args.readings), desc="unloaded readings", unit="reading"):
            rows[i] = device.read_volts()
    finally:
        device.close()
    _check_in_range(device, calibration.names, rows)
    stats = procedures.bias_statistics(
        rows, calibration.names, [abs(s.scale) for s in calibration.sensors], args.margin
    )
    flat = [s.name for s in stats if s.max_deviation == 0.0]
    if flat:
        raise CalibrationError(
            f"{', '.join(flat)}: every unloaded reading is the same, which a live bridge never "
            "gives: check the wiring (tactile-labjack monitor)"
        )
    for sensor, s in zip(calibration.sensors, stats, strict=True):
        sensor.set_noise(s.mean, args.margin * s.max_deviation)
    print(f"\nTable I ({args.readings} unloaded readings, V)")
    print("| sensor | mean | std | max | recommended f_theta [N] |")
    print("| --- | --- | --- | --- | --- |")
    for sensor, s in zip(calibration.sensors, stats, strict=True):
        threshold = f"{sensor.noise_threshold:.3f}" if sensor.scaled else "(no scale yet)"
        print(f"| {s.name} | {s.mean:.6g} | {s.std:.6g} | {s.max:.6g} | {threshold} |")
    print(f"\nRule: {procedures.THRESHOLD_RULE}, margin {args.margin}.")
    thresholds = [s.noise_threshold for s in calibration.sensors if s.noise_threshold]
    if thresholds:
        print(
            "Controller noise_threshold (one for all sensors, the largest): "
            f"{max(thresholds):.4g} N"
        )
    return _save(calibration, args.calibration, "biases", {"unloaded_volts": rows.tolist()})


def _average(device, readings, index, label, name):
    values = [device.read_volts()[index] for _ in tqdm(range(readings), desc=label, leave=False)]
    _check_in_range(device, [name], np.asarray(values)[:, None])
    return float(np.mean(values))


def _check_in_range(device, names, rows) -> None:
    """Refuses readings (rows x sensors) at the limit of the device's input range: clipped,
    they would bias the fit or the noise, and the publisher would give NaN there."""
    limit = saturation_limit(device)
    range_volts = getattr(device, "range_volts", math.inf)
    peaks = np.abs(np.asarray(rows, dtype=float)).max(axis=0)
    clipped = [f"{n} reads {p:.4g} V" for n, p in zip(names, peaks, strict=True) if p >= limit]
    if clipped:
        raise CalibrationError(
            f"{', '.join(clipped)}, at the limit of the +-{range_volts:g} V input range (the "
            "readings are clipped): take weight off, or check the bridge's offset"
        )


def run_scale(args) -> int:
    calibration = _load(args.calibration)
    index = _sensor_index(calibration, args.sensor)
    device, _ = _open_device(args, calibration)
    loads = [0.0] + [g * 1e-3 * procedures.G for g in args.grams]
    volts = []
    try:
        for grams, load in zip([0.0, *args.grams], loads, strict=True):
            message = (
                f"put {grams:g} g on sensor '{args.sensor}'"
                if grams
                else (f"take everything off sensor '{args.sensor}'")
            )
            if args.device == "fake":
                device.loads[index] = load
                print(message)
            else:
                _prompt(message)
            volts.append(_average(device, args.readings, index, f"{grams:g} g", args.sensor))
    finally:
        device.close()
    fit = procedures.fit_scale(volts, loads)
    print(f"\nsensor '{args.sensor}': force [N] = {fit.scale:.6g} N/V * (volts - {fit.bias:.6g} V)")
    print("| load [g] | load [N] | reading [V] | residual [N] |")
    print("| --- | --- | --- | --- |")
    for grams, load, v, r in zip([0.0, *args.grams], loads, volts, fit.residuals, strict=True):
        print(f"| {grams:g} | {load:.4f} | {v:.6g} | {r:+.4f} |")
    print(f"R^2 = {fit.r_squared:.6f}")
    sensor = calibration.sensors[index]
    sensor.set_scale(fit.scale, fit.bias, datetime.date.today().isoformat())
    if sensor.noise_threshold is not None:
        print(f"noise threshold under the new scale: {sensor.noise_threshold:.4g} N")
    readings = {"sensor": args.sensor, "grams": [0.0, *args.grams], "volts": volts}
    return _save(calibration, args.calibration, "scale and bias", readings)


def _save(calibration, path: Path, what: str, readings: dict) -> int:
    """Writes the calibration; if that fails, one line, and the results with the readings go
    next to it (or to the temporary directory) so that the work is not lost."""
    try:
        print(f"{what} written to {save_calibration(calibration, path)}")
        return 0
    except OSError as error:
        stamp = datetime.datetime.now().strftime("%Y%m%d-%H%M%S")
        document = {
            "sensors": [vars(s) for s in calibration.sensors],
            "readings": readings,
        }
        for directory in (path.parent, Path(tempfile.gettempdir())):
            rescue = directory / f"{path.name}.unsaved-{stamp}.yaml"
            try:
                rescue.write_text(yaml.safe_dump(document, sort_keys=False))
            except OSError:
                continue
            print(
                f"tactile-labjack: cannot write {path} ({error.strerror or error}); the results "
                f"and readings are in {rescue}",
                file=sys.stderr,
            )
            return 2
        print(f"tactile-labjack: cannot write {path} ({error.strerror or error})", file=sys.stderr)
        return 2


def _sensitivity_of(args, device, clock, calibration, index, threshold, masses):
    """The coin procedure on one sensor; returns its SensitivityResult."""
    sensor = calibration.sensors[index]
    bar = None

    def add_load(label, total):
        nonlocal bar
        if bar is not None:
            bar.close()
        if args.device == "fake":
            device.loads = [0.0] * len(device.loads)
            device.loads[index] = total
        else:
            _prompt(f"add {label} on sensor '{sensor.name}' (total {total:.3f} N), hands off")
        bar = tqdm(
            total=args.hold * args.repeats,
            desc=f"{sensor.name}: {label} ({total:.3f} N) above f_theta",
            bar_format="{l_bar}{bar}| {n:.0f}/{total:.0f} s",
        )

    def samples():
        while True:
            volts = device.read_volts()
            yield clock(), sensor.newtons(volts[index])

    def progress(held):
        if held - bar.n >= 1.0 or held >= args.hold * args.repeats:  # once a second of data
            bar.update(held - bar.n)

    try:
        return procedures.find_sensitivity(
            masses, add_load, samples, threshold, args.hold, args.settle, progress, args.repeats
        )
    finally:
        if bar is not None:
            bar.close()


def run_sensitivity(args) -> int:
    calibration = _load(args.calibration)
    names = args.sensor.split(",") if args.sensor else calibration.names
    indices = [_sensor_index(calibration, name) for name in names]
    unscaled = [calibration.names[i] for i in indices if not calibration.sensors[i].scaled]
    if unscaled:
        raise CalibrationError(
            f"{', '.join(unscaled)}: no fitted scale, so no force to compare: run "
            "`tactile-labjack scale` first"
        )
    # The controller uses one f_theta for all sensors: the largest recommended one.
    recommended = [s.noise_threshold for s in calibration.sensors if s.noise_threshold]
    if args.threshold is not None:
        threshold = args.threshold
    elif recommended:
        threshold = max(recommended)
    else:
        raise CalibrationError(
            "no noise threshold in the calibration: run `tactile-labjack bias`, or give --threshold"
        )
    masses = (
        [(f"{g:g} g", g * 1e-3) for g in args.grams]
        if args.grams
        else procedures.coin_masses(args.coins)
    )
    device, clock = _open_device(args, calibration)
    results = {}
    try:
        for index in indices:
            if index != indices[0] and args.device != "fake":
                _prompt(f"take the coins off; next: sensor '{calibration.names[index]}'")
            results[calibration.names[index]] = _sensitivity_of(
                args, device, clock, calibration, index, threshold, masses
            )
    finally:
        device.close()
    code = 0
    for name, result in results.items():
        print(
            f"\nsensor '{name}', f_theta {threshold:.3f} N, held {args.hold:g} s, "
            f"{args.repeats} window(s) per load"
        )
        print("| added | load [N] | passed windows | pass rate | lowest reading [N] | passed |")
        print("| --- | --- | --- | --- | --- | --- |")
        for t in result.trials:
            print(
                f"| {t.label} | {t.load:.3f} | {t.passes}/{t.repeats} | {t.pass_rate:.2f} | "
                f"{t.min_force:.3f} | {'yes' if t.passed else 'no'} |"
            )
    print()
    today = datetime.date.today().isoformat()
    for name, result in results.items():
        sensor = calibration.sensors[calibration.names.index(name)]
        sensor.sensitivity = {
            "first_passing": result.sensitivity,
            "last_failing": result.last_failing,
            "threshold": threshold,
            "hold": args.hold,
            "repeats": args.repeats,
            "pass_rates": {round(t.load, 6): t.pass_rate for t in result.trials},
            "date": today,
        }
        if result.sensitivity is None:
            print(f"'{name}': no load stayed above f_theta: add heavier coins or check it")
            code = 1
        else:
            below = (
                f"above {result.last_failing:.2f} N (the last load that failed a window)"
                if result.last_failing is not None
                else "the first load tried"
            )
            print(f"first-touch sensitivity of '{name}': {result.sensitivity:.2f} N, {below}")
    saved = _save(calibration, args.calibration, "sensitivity", {"threshold": threshold})
    return code or saved


def run_monitor(args) -> int:
    from .monitor import Monitor

    calibration = _load(args.calibration)
    units = ["N" if s.scaled else "V" for s in calibration.sensors]
    # Full scale of a bar: 2 N on a fitted sensor, the input range in volts otherwise.
    full = [2.0 if s.scaled else 0.01 for s in calibration.sensors]
    monitor = Monitor(calibration.names, units, full, args.rate)
    device, clock = _open_device(args, calibration)
    if isinstance(device, FakeLoadCells):
        device.rate = args.rate  # its simulated clock keeps the monitor's pace
    limit = saturation_limit(device)
    interactive = sys.stdout.isatty()
    shown = 0
    start = time.monotonic()
    try:
        while args.seconds is None or time.monotonic() - start < args.seconds:
            try:
                volts = device.read_volts()
            except DaqError:
                monitor.failed()
                device.close()
                time.sleep(0.5)
                device.open()
                continue
            values = [
                s.newtons(v) if s.scaled else v
                for s, v in zip(calibration.sensors, volts, strict=True)
            ]
            monitor.add(clock(), values, [abs(v) >= limit for v in volts])
            lines = monitor.render()
            if interactive:
                if shown:
                    sys.stdout.write(f"\x1b[{shown}F")  # back to the first line of the view
                sys.stdout.write("\n".join(line + "\x1b[K" for line in lines) + "\n")
                shown = len(lines)
            time.sleep(1.0 / args.rate)
    except KeyboardInterrupt:
        pass
    finally:
        device.close()
    if not interactive:  # piped or logged: the last view once
        print("\n".join(monitor.render()))
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="tactile-labjack",
        description=__doc__.split("\n\n")[0],
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog=__doc__.split("\n\n", 1)[1],
    )
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("--device", choices=("u6", "fake"), help="default u6")
    common.add_argument(
        "--calibration",
        type=Path,
        help=f"default: the package's config/labjack_calibration.yaml (the one the launch file "
        f"reads), or {FAKE_CALIBRATION} with the fake device",
    )
    common.add_argument("--seed", type=int, default=1, help="the fake device's noise")
    commands = parser.add_subparsers(dest="command", required=True)

    bias = commands.add_parser("bias", parents=[common], help="unloaded readings")
    bias.add_argument("--readings", type=int, default=10000)
    bias.add_argument("--margin", type=float, default=2.0, help="of the threshold rule")
    bias.set_defaults(run=run_bias)

    scale = commands.add_parser("scale", parents=[common], help="known weights")
    scale.add_argument("--sensor", required=True)
    scale.add_argument(
        "--grams",
        type=lambda s: [float(g) for g in s.split(",")],
        default=[50.0, 100.0, 200.0],
        help="comma-separated weights, g",
    )
    scale.add_argument("--readings", type=int, default=500, help="averaged per weight")
    scale.set_defaults(run=run_scale)

    sens = commands.add_parser("sensitivity", parents=[common], help="the coin procedure")
    sens.add_argument("--sensor", help="name, or comma-separated names; default: every sensor")
    sens.add_argument(
        "--coins",
        type=lambda s: s.split(","),
        default=list(procedures.DEFAULT_COINS),
        help=f"added one by one; known: {','.join(procedures.EURO_COINS_G)}",
    )
    sens.add_argument(
        "--grams",
        type=lambda s: [float(g) for g in s.split(",")],
        help="masses to add instead of coins, g",
    )
    sens.add_argument("--threshold", type=float, help="N; default: the calibration's")
    sens.add_argument("--hold", type=float, default=30.0, help="s above the threshold")
    sens.add_argument("--settle", type=float, default=2.0, help="s ignored after each coin")
    sens.add_argument(
        "--repeats", type=int, default=3, help="hold windows per load; all must pass (1: the paper)"
    )
    sens.add_argument("--scripted", action="store_true", help="fake device, no prompts")
    sens.set_defaults(run=run_sensitivity)

    monitor = commands.add_parser("monitor", parents=[common], help="a live view of the bridges")
    monitor.add_argument("--rate", type=float, default=20.0, help="readings per second, Hz")
    monitor.add_argument("--seconds", type=float, help="stop after this long (default: Ctrl-C)")
    monitor.set_defaults(run=run_monitor)
    return parser


def validate(args) -> None:
    """Every argument, before any reading is taken (a bad one found after a trial wastes it)."""

    def positive(name, value, minimum=0.0, strict=True):
        if value is None:
            return
        ok = math.isfinite(value) and (value > minimum if strict else value >= minimum)
        if not ok:
            raise ValueError(f"--{name}: {'>' if strict else '>='} {minimum:g}, got {value!r}")

    if getattr(args, "scripted", False):
        if args.device == "u6":
            raise ValueError("--scripted runs the fake bench: it cannot be used with --device u6")
        args.device = "fake"
    args.device = args.device or "u6"
    if hasattr(args, "readings"):
        minimum = 2 if args.command == "bias" else 1
        if args.readings < minimum:
            raise ValueError(f"--readings: at least {minimum}, got {args.readings}")
    for grams in getattr(args, "grams", None) or []:
        positive("grams", grams)
    if args.command == "scale" and len(set(args.grams)) != len(args.grams):
        raise ValueError(f"--grams: each weight once, got {args.grams}")
    positive("threshold", getattr(args, "threshold", None))
    positive("hold", getattr(args, "hold", None))
    positive("settle", getattr(args, "settle", None), strict=False)
    if getattr(args, "repeats", 1) < 1:
        raise ValueError(f"--repeats: at least 1, got {args.repeats}")
    if args.command == "monitor":
        positive("rate", args.rate)
        positive("seconds", args.seconds)
    if hasattr(args, "margin"):
        positive("margin", args.margin, 1.0, strict=False)
    if args.calibration is None:
        args.calibration = FAKE_CALIBRATION if args.device == "fake" else robot_calibration_path()


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        validate(args)
        return args.run(args)
    except (DaqError, CalibrationError, ValueError) as error:
        print(f"tactile-labjack {args.command}: {error}", file=sys.stderr)
        return 2
    except (KeyboardInterrupt, EOFError):
        print(f"\ntactile-labjack {args.command}: interrupted, nothing written", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())

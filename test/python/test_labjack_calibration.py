"""The calibration procedures against numpy and known answers, and `tactile-labjack` on the
fake bench (simulated load cells and clock: the 30 s holds take no time)."""

import os
import shutil
import subprocess
import tempfile
from pathlib import Path

import numpy as np
import pytest
import yaml
from tactile_labjack_driver.calibration import load_calibration
from tactile_labjack_driver.daq import FakeLoadCells

from tactile_labjack_driver import cli, procedures


def test_bias_statistics_are_numpys_and_the_threshold_follows_the_stated_rule():
    rng = np.random.default_rng(7)
    volts = np.column_stack([rng.normal(0.0158, 0.0046, 10000), rng.normal(0.0027, 0.0037, 10000)])
    stats = procedures.bias_statistics(volts, ["left", "right"], [6.3, -6.3], margin=2.0)
    for i, s in enumerate(stats):
        assert s.mean == pytest.approx(np.mean(volts[:, i]), rel=1e-12)
        assert s.std == pytest.approx(np.std(volts[:, i], ddof=1), rel=1e-12)
        assert s.max == np.max(volts[:, i])
        deviation = np.max(np.abs(volts[:, i] - np.mean(volts[:, i])))
        assert s.recommended_threshold == pytest.approx(2.0 * deviation * 6.3)
    # Known statistics are recovered from the synthetic data.
    assert stats[0].mean == pytest.approx(0.0158, abs=1e-4)
    assert stats[0].std == pytest.approx(0.0046, rel=0.03)


@pytest.mark.parametrize(
    "volts, margin",
    [(np.zeros((1, 2)), 2.0), (np.zeros((10, 3)), 2.0), (np.zeros((10, 2)), 0.5)],
)
def test_bias_statistics_refuse_unusable_input(volts, margin):
    with pytest.raises(ValueError):
        procedures.bias_statistics(volts, ["left", "right"], [1.0, 1.0], margin)


def test_the_scale_fit_recovers_a_known_line():
    loads = np.array([0.0, 0.49, 0.98, 1.96])
    volts = 0.012 + loads / 40.0
    fit = procedures.fit_scale(volts, loads)
    assert fit.scale == pytest.approx(40.0)
    assert fit.bias == pytest.approx(0.012)
    assert fit.r_squared == pytest.approx(1.0)
    assert np.abs(fit.residuals).max() < 1e-12


def test_the_scale_fit_reports_residuals_and_r_squared_of_noisy_readings():
    loads = np.linspace(0.0, 2.0, 9)
    noise = np.array([1, -1, 2, -2, 0, 1, -1, 2, -2]) * 1e-4
    fit = procedures.fit_scale(0.01 + loads / 40.0 + noise, loads)
    assert fit.scale == pytest.approx(40.0, rel=0.01)
    assert 0.999 < fit.r_squared < 1.0
    assert max(abs(r) for r in fit.residuals) > 0.0


@pytest.mark.parametrize(
    "volts, loads",
    [([0.1], [1.0]), ([0.1, 0.2], [1.0, 1.0]), ([0.1, 0.1], [0.0, 1.0]), ([0.1, np.nan], [0, 1])],
)
def test_the_scale_fit_refuses_what_cannot_give_a_line(volts, loads):
    with pytest.raises(ValueError):
        procedures.fit_scale(volts, loads)


class Bench:
    """A noise-free sensor at 100 Hz on a simulated clock, whose reading is the load on it,
    with optional dips (start s, end s, force N) in time since the load was added."""

    def __init__(self, dips=None):
        self.load, self.time, self.added_at, self.dips, self.adds = 0.0, 0.0, 0.0, dips or {}, []

    def add_load(self, label, total):
        self.load, self.added_at = total, self.time
        self.adds.append(label)

    def samples(self):
        while True:
            self.time += 0.01
            force = self.load
            for start, end, value in self.dips.get(len(self.adds), []):
                if start <= self.time - self.added_at < end:
                    force = value
            yield self.time, force


def test_the_coin_procedure_finds_the_smallest_load_that_stays_above_f_theta_for_30_s():
    bench = Bench()
    masses = procedures.coin_masses(["1c", "2c", "5c", "10c", "20c", "50c", "1e", "2e"])
    result = procedures.find_sensitivity(masses, bench.add_load, bench.samples, threshold=0.21)
    # Cumulative: 1c..50c weigh 26.92 g = 0.264 N, the first load above 0.21 N.
    assert result.sensitivity == pytest.approx(26.92e-3 * procedures.G)
    assert [t.passed for t in result.trials] == [False] * 5 + [True]
    assert result.trials[-1].held == pytest.approx(30.0, abs=0.011)
    assert bench.adds == ["1c", "2c", "5c", "10c", "20c", "50c"]
    # Simulated seconds: 2 s of settling per load, then the 30 s hold; no real time passes.
    assert bench.time == pytest.approx(6 * 2.0 + 30.0, abs=0.2)


def test_a_load_that_dips_below_f_theta_within_30_s_is_rejected():
    # The 50c load (6th) dips at 20 s after it was put on; the next coin passes.
    bench = Bench(dips={6: [(22.0, 22.05, 0.2)]})
    masses = procedures.coin_masses(["1c", "2c", "5c", "10c", "20c", "50c", "1e"])
    result = procedures.find_sensitivity(masses, bench.add_load, bench.samples, 0.21, settle=2.0)
    dipped = result.trials[5]
    assert not dipped.passed
    assert dipped.held == pytest.approx(20.0, abs=0.011)
    assert dipped.min_force == pytest.approx(0.2)
    assert result.sensitivity == pytest.approx(34.42e-3 * procedures.G)


def test_no_load_passing_is_reported_as_none():
    bench = Bench()
    result = procedures.find_sensitivity(
        procedures.coin_masses(["1c"]), bench.add_load, bench.samples, 0.21
    )
    assert result.sensitivity is None


@pytest.mark.parametrize(
    "kwargs",
    [dict(threshold=0.0), dict(threshold=0.21, hold=0.0), dict(threshold=0.21, settle=-1.0)],
)
def test_the_coin_procedure_refuses_bad_settings(kwargs):
    bench = Bench()
    with pytest.raises(ValueError):
        procedures.find_sensitivity([("x", 0.01)], bench.add_load, bench.samples, **kwargs)


def test_unknown_coins_are_named():
    with pytest.raises(ValueError, match="3c"):
        procedures.coin_masses(["1c", "3c"])


def test_the_fake_load_cells_follow_table_one():
    cells = FakeLoadCells(seed=3)
    cells.open()
    volts = np.array([cells.read_volts() for _ in range(20000)])
    assert volts.mean(axis=0) == pytest.approx([15.77e-6, 2.73e-6], abs=1e-7)
    assert volts.std(axis=0) == pytest.approx([4.59e-6, 3.67e-6], rel=0.03)
    assert cells.clock() == pytest.approx(200.0)  # 20,000 readings at 100 Hz


# ---- The command line on the fake bench ---------------------------------------------------


def test_a_new_user_calibrates_the_fake_bench_end_to_end(tmp_path, capsys):
    path = tmp_path / "calibration.yaml"
    common = ["--device", "fake", "--calibration", str(path)]
    for sensor in ("left", "right"):
        assert cli.main(["scale", "--sensor", sensor, *common]) == 0
    assert "R^2 = 0.99999" in capsys.readouterr().out
    assert cli.main(["bias", "--readings", "10000", *common]) == 0
    out = capsys.readouterr().out
    assert "| left |" in out and "Controller noise_threshold" in out
    assert (tmp_path / "calibration.yaml.previous").exists()
    calibration = load_calibration(path)
    scales = [s.scale for s in calibration.sensors]
    assert scales == pytest.approx([0.21 / 33.22e-6] * 2, rel=0.01)
    thresholds = [s.noise_threshold for s in calibration.sensors]
    assert all(0.1 < t < 0.3 for t in thresholds)  # the paper's f_theta is 0.21 N
    assert cli.main(["sensitivity", "--scripted", *common]) == 0  # every sensor in turn
    out = capsys.readouterr().out
    lines = [x for x in out.splitlines() if x.startswith("first-touch sensitivity")]
    assert [x.split("'")[1] for x in lines] == ["left", "right"]
    for line in lines:
        sensitivity = float(line.split(":")[1].split()[0])
        assert 0.25 < sensitivity < 0.45  # the paper found 0.35 N and 0.38 N


def test_sensitivity_with_nothing_heavy_enough_exits_1(tmp_path, capsys):
    path = tmp_path / "calibration.yaml"
    args = ["--device", "fake", "--calibration", str(path)]
    assert cli.main(["scale", "--sensor", "left", *args]) == 0
    code = cli.main(
        [
            "sensitivity",
            "--scripted",
            "--sensor",
            "left",
            "--coins",
            "1c",
            "--threshold",
            "0.21",
            *args,
        ]
    )
    assert code == 1
    assert "no load stayed above f_theta" in capsys.readouterr().out


def test_the_real_device_without_the_exodriver_is_one_clear_line(tmp_path, capsys):
    code = cli.main(["bias", "--calibration", str(tmp_path / "c.yaml"), "--readings", "10"])
    assert code == 2
    err = capsys.readouterr().err
    assert err.startswith("tactile-labjack bias: ") and "Exodriver" in err
    assert not (tmp_path / "c.yaml").exists()


def test_an_unknown_sensor_is_named(tmp_path, capsys):
    code = cli.main(
        [
            "scale",
            "--device",
            "fake",
            "--sensor",
            "thumb",
            "--calibration",
            str(tmp_path / "c.yaml"),
        ]
    )
    assert code == 2
    assert "thumb" in capsys.readouterr().err


def test_the_fake_bench_never_writes_over_the_robots_calibration(tmp_path, monkeypatch):
    robot = cli.robot_calibration_path()
    before = robot.read_bytes()
    monkeypatch.chdir(tmp_path)
    assert cli.main(["scale", "--device", "fake", "--sensor", "left"]) == 0
    assert (tmp_path / cli.FAKE_CALIBRATION).exists()
    assert robot.read_bytes() == before


def test_bias_before_scale_gives_the_same_threshold_and_sensitivity_as_scale_first(
    tmp_path, capsys
):
    results = {}
    for order in (("scale", "bias"), ("bias", "scale")):
        path = tmp_path / f"{order[0]}_first.yaml"
        common = ["--device", "fake", "--calibration", str(path)]
        for step in order:
            if step == "bias":
                assert cli.main(["bias", "--readings", "10000", *common]) == 0
            else:
                for sensor in ("left", "right"):
                    assert cli.main(["scale", "--sensor", sensor, *common]) == 0
        calibration = load_calibration(path)
        thresholds = [s.noise_threshold for s in calibration.sensors]
        assert all(0.1 < t < 0.3 for t in thresholds), (order, thresholds)  # N, not V
        capsys.readouterr()
        assert cli.main(["sensitivity", "--scripted", *common]) == 0
        out = capsys.readouterr().out
        results[order] = [
            float(x.split(":")[1].split()[0])
            for x in out.splitlines()
            if x.startswith("first-touch sensitivity")
        ]
    for sensitivities in results.values():
        assert all(0.25 < s < 0.45 for s in sensitivities), results  # before: 0.13 / 0.09 N


def test_bias_under_the_placeholder_scale_stores_no_threshold(tmp_path, capsys):
    path = tmp_path / "c.yaml"
    assert (
        cli.main(["bias", "--device", "fake", "--readings", "100", "--calibration", str(path)]) == 0
    )
    assert "placeholder scale" in capsys.readouterr().out
    for sensor in load_calibration(path).sensors:
        assert sensor.noise_threshold is None and sensor.noise_deviation > 0.0
    code = cli.main(["sensitivity", "--scripted", "--calibration", str(path)])
    assert code == 2
    assert "no fitted scale" in capsys.readouterr().err


@pytest.mark.parametrize(
    "argv, message",
    [
        (["scale", "--sensor", "left", "--grams", "10,20,-5"], "--grams"),
        (["scale", "--sensor", "left", "--grams", "10,nan"], "--grams"),
        (["scale", "--sensor", "left", "--grams", "10,10"], "each weight once"),
        (["scale", "--sensor", "left", "--readings", "0"], "--readings"),
        (["bias", "--readings", "1"], "--readings"),
        (["bias", "--margin", "0.5"], "--margin"),
        (["sensitivity", "--threshold", "0"], "--threshold"),
        (["sensitivity", "--hold", "-1"], "--hold"),
        (["sensitivity", "--grams", "5,0"], "--grams"),
    ],
)
def test_every_argument_is_checked_before_any_reading(tmp_path, capsys, monkeypatch, argv, message):
    monkeypatch.setattr(cli, "_open_device", lambda *a: pytest.fail("a reading was taken"))
    code = cli.main([*argv, "--device", "fake", "--calibration", str(tmp_path / "c.yaml")])
    assert code == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "c.yaml").exists()


def test_scripted_with_the_real_device_is_refused(tmp_path, capsys):
    code = cli.main(["sensitivity", "--scripted", "--device", "u6", "--calibration", "x.yaml"])
    assert code == 2
    assert "--scripted" in capsys.readouterr().err


def test_a_write_failure_is_one_line_and_keeps_the_readings(tmp_path, capsys, monkeypatch):
    # /proc takes no new file, not even from root; the rescue then goes to the temporary
    # directory (here the test's).
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    target = Path("/proc/labjack_calibration.yaml")
    code = cli.main(["bias", "--device", "fake", "--readings", "50", "--calibration", str(target)])
    assert code == 2
    err = [x for x in capsys.readouterr().err.splitlines() if x.startswith("tactile-labjack")]
    assert len(err) == 1 and err[0].startswith(f"tactile-labjack: cannot write {target}")
    rescue = Path(err[0].split(" are in ")[1])
    assert rescue.parent == tmp_path
    saved = yaml.safe_load(rescue.read_text())
    assert len(saved["readings"]["unloaded_volts"]) == 50
    assert [s["name"] for s in saved["sensors"]] == ["left", "right"]


def test_the_robots_calibration_is_the_packages_whatever_the_current_directory(
    tmp_path, monkeypatch
):
    monkeypatch.chdir(tmp_path)
    repository = Path(__file__).resolve().parents[2]
    assert cli.robot_calibration_path() == repository / "config" / "labjack_calibration.yaml"


# ---- Sensitivity as a measured bracket ------------------------------------------------------


def test_each_load_is_tried_in_repeated_windows_and_the_bracket_is_reported():
    # The 50c load (6th) dips once, in its second 30 s window (2 s settle + 30 + 10 s).
    bench = Bench(dips={6: [(41.995, 42.004, 0.2)]})  # one reading
    masses = procedures.coin_masses(["1c", "2c", "5c", "10c", "20c", "50c", "1e"])
    result = procedures.find_sensitivity(
        masses, bench.add_load, bench.samples, 0.21, settle=2.0, repeats=3
    )
    dipped = result.trials[5]
    assert (dipped.passes, dipped.repeats, dipped.passed) == (2, 3, False)
    assert dipped.pass_rate == pytest.approx(2 / 3)
    assert result.sensitivity == pytest.approx(34.42e-3 * procedures.G)  # 1e: all 3 windows
    assert result.trials[6].passes == 3
    assert result.last_failing == pytest.approx(26.92e-3 * procedures.G)  # the dipped 50c
    # With one window (the paper's) the same bench calls 50c the sensitivity: its one window
    # had no dip.
    once = Bench(dips={6: [(41.995, 42.004, 0.2)]})
    single = procedures.find_sensitivity(masses, once.add_load, once.samples, 0.21)
    assert single.sensitivity == pytest.approx(26.92e-3 * procedures.G)


def test_repeats_below_one_are_refused():
    bench = Bench()
    with pytest.raises(ValueError, match="repeats"):
        procedures.find_sensitivity([("x", 0.01)], bench.add_load, bench.samples, 0.21, repeats=0)


def test_the_sensitivity_bracket_is_saved_in_the_calibration_with_its_date(tmp_path, capsys):
    path = tmp_path / "c.yaml"
    common = ["--device", "fake", "--calibration", str(path)]
    for sensor in ("left", "right"):
        assert cli.main(["scale", "--sensor", sensor, *common]) == 0
    assert cli.main(["bias", "--readings", "10000", *common]) == 0
    assert cli.main(["sensitivity", "--scripted", "--repeats", "5", *common]) == 0
    out = capsys.readouterr().out
    assert "| passed windows | pass rate |" in out and "(the last load that failed a window)" in out
    for sensor in load_calibration(path).sensors:
        saved = sensor.sensitivity
        assert saved["repeats"] == 5 and len(saved["date"]) == 10
        assert saved["last_failing"] < saved["first_passing"]
        assert 0.25 < saved["first_passing"] < 0.45  # the paper: 0.35 N and 0.38 N
        assert saved["pass_rates"][round(saved["first_passing"], 6)] == 1.0


# ---- Clipped readings, ownership ------------------------------------------------------------


def clipped_bench(monkeypatch, left_volts):
    """The CLI on a device with the U6's +-10 mV input range at x1000, left reading
    `left_volts(load)` (clipped as the ADC clips) and right a live bridge."""
    from tactile_labjack_driver.daq import FakeDaq

    bench = FakeLoadCells(seed=3)

    def script(_index):
        live = bench.read_volts() if bench.is_open else [0.0, 0.0]
        return [left_volts(bench.loads[0]), live[1]]

    def open_device(_args, _calibration):
        bench.open()
        device = FakeDaq(script, range_volts=0.01)
        device.loads = bench.loads
        device.open()
        return device, bench.clock

    monkeypatch.setattr(cli, "_open_device", open_device)


def test_bias_on_a_clipped_bridge_is_refused_by_name(tmp_path, capsys, monkeypatch):
    clipped_bench(monkeypatch, lambda _load: 0.0125)  # an offset beyond the range
    path = tmp_path / "c.yaml"
    code = cli.main(["bias", "--device", "fake", "--readings", "100", "--calibration", str(path)])
    assert code == 2
    err = [x for x in capsys.readouterr().err.splitlines() if x.startswith("tactile-labjack")]
    assert len(err) == 1 and "left reads 0.01 V, at the limit of the +-0.01 V input range" in err[0]
    assert "right" not in err[0] and not path.exists()


def test_a_scale_fit_with_a_clipped_load_is_refused(tmp_path, capsys, monkeypatch):
    # 9.7 mV of offset: the 200 g load would read beyond 10 mV.
    clipped_bench(monkeypatch, lambda load: 0.0097 + load / 6327.0)
    path = tmp_path / "c.yaml"
    code = cli.main(["scale", "--device", "fake", "--sensor", "left", "--calibration", str(path)])
    assert code == 2
    assert "at the limit of the +-0.01 V input range" in capsys.readouterr().err
    assert not path.exists()


def test_bias_with_a_dead_bridge_is_refused(tmp_path, capsys, monkeypatch):
    clipped_bench(monkeypatch, lambda _load: 0.0)  # the same reading every time
    code = cli.main(
        ["bias", "--device", "fake", "--readings", "100", "--calibration", str(tmp_path / "c.yaml")]
    )
    assert code == 2
    assert "left: every unloaded reading is the same" in capsys.readouterr().err


@pytest.mark.skipif(os.geteuid() != 0 or not shutil.which("setpriv"), reason="needs root")
def test_a_previous_file_left_by_sudo_does_not_stop_the_next_save():
    from tactile_labjack_driver.calibration import default_calibration, save_calibration

    from tactile_labjack_driver import calibration

    directory = Path(tempfile.mkdtemp(prefix="tgc_sudo_"))  # pytest's own is root's only
    directory.chmod(0o777)
    path = directory / "c.yaml"
    save_calibration(default_calibration(), path)  # as root: the file and, next, .previous
    save_calibration(default_calibration(), path)
    os.chown(path, 65534, 65534)  # the file the user owns; .previous stays root's
    # The module copied where user nobody can read it (a checkout may sit in a private
    # directory), run by Debian's Python (PyYAML is Debian's too).
    shutil.copy(calibration.__file__, directory / "calibration_copy.py")
    code = (
        "import calibration_copy as c\n"
        f"c.save_calibration(c.default_calibration(), {str(path)!r})\n"
    )
    nobody = ["setpriv", "--reuid=65534", "--regid=65534", "--clear-groups"]
    run = subprocess.run(
        [*nobody, "/usr/bin/python3", "-c", code],
        capture_output=True,
        text=True,
        cwd=directory,
        env={"PATH": "/usr/bin:/bin", "HOME": str(directory), "PYTHONPATH": str(directory)},
    )
    try:
        assert run.returncode == 0, run.stderr  # before: PermissionError on .previous
        assert (directory / "c.yaml.previous").stat().st_uid == 65534  # the file's, as copied
    finally:
        shutil.rmtree(directory)

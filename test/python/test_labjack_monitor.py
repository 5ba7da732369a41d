"""`tactile-labjack monitor`: the bars, the rate and the missed readings, and the command on
the fake bench."""

import pytest
from tactile_labjack_driver.monitor import BAR, Monitor, bar

from tactile_labjack_driver import cli


def test_a_bar_grows_from_zero_towards_the_value_and_saturates_at_full_scale():
    assert bar(0.0, 1.0) == "[" + " " * BAR + "|" + " " * BAR + "]"
    half = bar(0.5, 1.0)
    assert half[BAR + 1] == "|" and half[BAR + 2 : BAR + 2 + BAR // 2] == "#" * (BAR // 2)
    assert bar(-2.0, 1.0) == "[" + "#" * BAR + "|" + " " * BAR + "]"
    assert bar(float("nan"), 1.0) == "?" * (2 * BAR + 1)


def test_the_rate_and_the_missed_readings_follow_the_stamps():
    monitor = Monitor(["left"], ["N"], [2.0], expected_rate=100.0)
    for k in range(50):
        monitor.add(k * 0.01, [0.1])
    assert monitor.rate() == pytest.approx(100.0)
    assert monitor.missed == 0
    monitor.add(0.49 + 0.05, [0.1])  # 50 ms late: four readings did not come
    assert monitor.missed == 4
    monitor.failed()
    assert monitor.missed == 5
    lines = monitor.render()
    assert lines[0].startswith("left [") and lines[0].endswith("+0.1 N")
    assert "55 missed" not in lines[1] and "5 missed" in lines[1]


def test_saturation_is_shown():
    monitor = Monitor(["left", "right"], ["V", "V"], [0.01, 0.01], expected_rate=10.0)
    monitor.add(0.0, [0.0101, 0.001], [True, False])
    lines = monitor.render()
    assert lines[0].endswith("SATURATED") and not lines[1].endswith("SATURATED")


def test_the_monitor_runs_on_the_fake_bench(tmp_path, capsys):
    calibration = ["--calibration", str(tmp_path / "c.yaml")]
    code = cli.main(
        ["monitor", "--device", "fake", "--seconds", "0.5", "--rate", "40", *calibration]
    )
    assert code == 0
    lines = capsys.readouterr().out.splitlines()[-3:]
    assert lines[0].lstrip().startswith("left [") and lines[0].endswith(" V")  # no scale yet
    assert lines[1].lstrip().startswith("right [")
    assert "(expected 40)" in lines[2] and " 0 missed" in lines[2]
    rate = float(lines[2].split("Hz")[0])
    assert rate == pytest.approx(40.0, rel=0.05)  # the fake bench's clock, paced by --rate
    assert not (tmp_path / "c.yaml").exists()  # it only looks


@pytest.mark.parametrize("argv", [["--rate", "0"], ["--seconds", "-1"]])
def test_bad_monitor_arguments_are_one_line(capsys, argv):
    assert cli.main(["monitor", "--device", "fake", *argv]) == 2
    assert "tactile-labjack monitor: --" in capsys.readouterr().err

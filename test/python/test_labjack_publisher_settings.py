"""The LabJack publisher's parameters: defaults, and every bad value refused at start with the
parameter's name (before: ~rate 0 busy-looped, ~tare_readings 0 raised inside the service)."""

import pytest
from tactile_labjack_driver.publisher_settings import PublisherSettings, read_settings


def settings(**params):
    return read_settings(lambda name, default: params.get(name.replace("/", "_"), default))


def test_the_defaults_are_a_bounded_rate_and_a_named_frame():
    s = settings()
    assert s == PublisherSettings()
    assert 0.0 < s.rate <= 1000.0
    assert s.frame_id == "gripper_link"
    assert s.tare_readings >= 1 and s.tare_max_force > 0.0 and not s.save_tare


@pytest.mark.parametrize(
    "params, name",
    [
        (dict(rate=0), "~rate"),  # the launch file's old default: a busy loop
        (dict(rate=-5), "~rate"),
        (dict(rate=5000), "~rate"),
        (dict(rate=float("nan")), "~rate"),
        (dict(rate="fast"), "~rate"),
        (dict(tare_readings=0), "~tare_readings"),
        (dict(tare_readings=2.5), "~tare_readings"),
        (dict(tare_max_force=0), "~tare_max_force"),
        (dict(save_tare="yes"), "~save_tare"),
        (dict(save_tare=True), "~save_tare"),  # without ~calibration
        (dict(smoothing=0), "~smoothing"),
        (dict(device="u3"), "~device"),
        (dict(serial="abc"), "~serial"),
        (dict(gain_index=True), "~gain_index"),
        (dict(fake_noise=-1), "~fake/noise"),
    ],
)
def test_a_bad_parameter_is_refused_by_name(params, name):
    with pytest.raises(ValueError, match=name):
        settings(**params)


def test_a_serial_number_selects_the_u6():
    assert settings(serial=360012345).serial == 360012345
    assert settings(serial="").serial is None

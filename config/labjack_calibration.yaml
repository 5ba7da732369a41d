# The LabJack U6 calibration used by launch/tiago_tactile_gripper.launch: force [N] =
# scale [N/V] * (volts - bias [V]). These are placeholders: `tactile-labjack scale` and
# `tactile-labjack bias` overwrite this file with your sensors' values (keeping the old one as
# labjack_calibration.yaml.previous). Differential bridges on AIN0/1 (left) and AIN2/3 (right).
sensors:
- {name: left, channel: 0, scale: 1.0, bias: 0.0}
- {name: right, channel: 2, scale: 1.0, bias: 0.0}

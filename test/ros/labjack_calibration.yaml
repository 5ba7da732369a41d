# A calibration for the publisher's rostest: force [N] = scale [N/V] * (volts - bias [V]).
sensors:
- {name: left, channel: 0, scale: 10.0, bias: 0.1}
- {name: right, channel: 2, scale: 20.0, bias: 0.0}

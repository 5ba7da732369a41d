"""tactile_labjack_driver: load cells read through a LabJack U6, calibrated into newtons.

Layers: `daq` (the device interface, the fake device), `labjack_u6` (the real device),
`calibration` (volts to newtons, the calibration file), `acquisition` (sampling, stamps,
smoothing, reconnection); the rospy publisher node is a thin shell over `acquisition`.
"""

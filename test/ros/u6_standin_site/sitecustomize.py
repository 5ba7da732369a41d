"""For the stream rostest only (its launch puts this directory first on the node's
PYTHONPATH): with TGC_U6_STANDIN set, LabJackPython's Exodriver is the byte-level stand-in
(test/python/u6_standin.py) with one U6, configured by that JSON variable:
  volts          {"<channel>": V}: the bridges' differential inputs
  overflow_after the stream packet whose auto-recovery ends an overflow; overflow_scans
  unplug_file    while this file exists the U6 is unplugged (the test creates and removes it)
"""

import json
import os
import sys

_config = os.environ.get("TGC_U6_STANDIN")
if _config:
    here = os.path.dirname(os.path.abspath(__file__))
    sys.path.insert(0, os.path.join(here, "..", "..", "python"))
    import u6_standin

    config = json.loads(_config)
    volts = {int(k): float(v) for k, v in config.get("volts", {}).items()}

    class _BenchU6(u6_standin.StandInU6):
        unplug_file = config.get("unplug_file")

        @property
        def unplugged(self):
            return bool(self.unplug_file) and os.path.exists(self.unplug_file)

        @unplugged.setter
        def unplugged(self, _value):
            pass  # the file decides

    _device = _BenchU6(volts=lambda channel, _t: volts.get(channel, 0.0))
    _device.overflow_after = config.get("overflow_after")
    _device.overflow_scans = int(config.get("overflow_scans", 10))
    u6_standin.install(u6_standin.StandInExodriver([_device]))

#!/usr/bin/env python3
"""The LabJack U6 load-cell publisher: TactileForces on /tactile_forces (see
tactile_labjack_driver/python/tactile_labjack_driver/publisher_node.py for its parameters)."""

import sys

from tactile_labjack_driver.publisher_node import main

if __name__ == "__main__":
    sys.exit(main())

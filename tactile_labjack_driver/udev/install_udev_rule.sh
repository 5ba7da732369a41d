#!/usr/bin/env bash
# Installs the LabJack U6 udev rule beside this script (70-labjack-u6.rules), so that the U6
# opens without root. Run with sudo, then unplug and replug the U6. The same in the source tree
# (tactile_labjack_driver/udev/) and in the installed package (share/.../udev/).
set -euo pipefail
rule="$(cd "$(dirname "$0")" && pwd)/70-labjack-u6.rules"
target=${UDEV_RULES_DIR:-/etc/udev/rules.d}
if [ ! -w "$target" ]; then
  echo "install_udev_rule: cannot write $target: run it with sudo" >&2
  exit 1
fi
install -m 0644 "$rule" "$target/70-labjack-u6.rules"
if command -v udevadm >/dev/null 2>&1; then
  udevadm control --reload-rules 2>/dev/null || true
  udevadm trigger --subsystem-match=usb 2>/dev/null || true
fi
echo "installed $target/70-labjack-u6.rules: unplug and replug the U6 (and be in group plugdev)"

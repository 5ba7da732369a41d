# Source this (`source tools/env.sh`) for a shell that runs the package's nodes and launch
# files: Debian's ROS with the build's devel space, then the project's venv (the LabJack
# driver, LabJackPython and the tools). Source your ros_control installation before it.
_tgc_root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
export PATH="/usr/bin:${PATH}"
source "${_tgc_root}/build/devel/setup.bash"
source "${_tgc_root}/.venv/bin/activate"
unset _tgc_root

"""The Python packages as catkin sees them (catkin_python_setup() in CMakeLists.txt): relays in
the devel space, `setup.py install` into the install space (the bindings `_core` are installed by
CMake). pip (the venv of `make demo` and `make test`) reads pyproject.toml instead: its isolated
build has no catkin_pkg, and pyproject.toml holds the metadata either way."""

from pathlib import Path

from setuptools import find_packages, setup

ROOTS = {
    "tactile_grasp_controller": "tactile_grasp_controller/python",
    "tactile_labjack_driver": "tactile_labjack_driver/python",
}

try:
    from catkin_pkg.python_setup import generate_distutils_setup
except ImportError:  # pip
    setup()
else:
    here = Path(__file__).resolve().parent
    catkin = generate_distutils_setup(
        packages=[package for root in ROOTS.values() for package in find_packages(here / root)],
        package_dir={name: f"{root}/{name}" for name, root in ROOTS.items()},
    )
    # package.xml's name and version (checked by catkin) and the layout; the rest of the
    # metadata is pyproject.toml's, which setuptools would warn about overriding.
    setup(**{key: catkin[key] for key in ("name", "version", "packages", "package_dir")})

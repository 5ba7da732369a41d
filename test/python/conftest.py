"""Shared fixtures of the Python tests. The simulations behind the regression guards run once
per session."""

from pathlib import Path

import pytest

# First of all the tests' imports: the simulation package sets MuJoCo's off-screen GL backend
# before any test module imports mujoco.
from tactile_grasp_controller.simulation import experiments

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture
def repo_root() -> Path:
    return ROOT


@pytest.fixture(scope="session")
def experiment1():
    return experiments.run_experiment("experiment1", trials=3)


@pytest.fixture(scope="session")
def experiment2():
    return experiments.run_experiment("experiment2", trials=3)


@pytest.fixture(scope="session")
def experiment3():
    return experiments.run_experiment("experiment3", trials=3)

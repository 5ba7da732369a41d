"""The analysis's two bag readers as a pytest parameter: the compiled one (skipped, with the
reason, where it was not built) and rosbags."""

import pytest
from tactile_grasp_controller.analysis import column_batches

COMPILED = pytest.param(
    True,
    marks=pytest.mark.skipif(
        not column_batches.compiled_reader_available(), reason="_bag_columns not built"
    ),
    id="compiled",
)
READERS = pytest.mark.parametrize("compiled", [COMPILED, pytest.param(False, id="rosbags")])

"""Shared test fixtures: Agg backend, paths to the committed test data."""
from __future__ import annotations

import os
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
os.environ.setdefault("MPLBACKEND", "Agg")

import pytest  # noqa: E402
from hypothesis import settings  # noqa: E402

# The property tests draw the same examples on every machine and run (a CI result does not hang on
# the draw); HYPOTHESIS_PROFILE=explore searches afresh, with hypothesis' example database.
settings.register_profile("repeatable", derandomize=True, database=None)
settings.register_profile("explore", derandomize=False)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "repeatable"))

REPO = Path(__file__).resolve().parents[1]
DATA = REPO / "tests" / "data"
SAMPLE = REPO / "sample_data"


# Tests whose results go through LAPACK/BLAS or long floating-point sums (identification,
# eigen-solutions, FRF estimation, least-squares fits, integration) carry ``pytestmark =
# pytest.mark.numerics`` in their module, so that .ci/run runs them again under a second OpenBLAS
# core type (OPENBLAS_CORETYPE).


@pytest.fixture(autouse=True, scope="session")
def _register_of_written_files(tmp_path_factory):
    """The register of written files (modalid.outputs) of the test session, not the user's."""
    old = os.environ.get("MODALID_STATE_DIR")
    os.environ["MODALID_STATE_DIR"] = str(tmp_path_factory.mktemp("modalid-state"))
    yield
    if old is None:
        os.environ.pop("MODALID_STATE_DIR", None)
    else:
        os.environ["MODALID_STATE_DIR"] = old


@pytest.fixture
def data_dir() -> Path:
    return DATA


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    import matplotlib.pyplot as plt
    plt.close("all")

"""Paths of the committed test data, and edited copies of the golden model file."""
import shutil
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
DATA = REPO / "tests" / "data"
SAMPLE = REPO / "sample_data"
GOLDEN_V1 = DATA / "golden" / "racket_v1.h5"


def golden_variant(tmp_path, name, edit):
    """A copy of the version-1 golden model file named ``name`` in ``tmp_path``, edited by ``edit(h5py.File)``."""
    import h5py
    p = tmp_path / name
    shutil.copy(GOLDEN_V1, p)
    with h5py.File(p, "r+") as f:
        edit(f)
    return p

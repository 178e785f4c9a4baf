import os
import tempfile
from importlib import metadata
from pathlib import Path

import pytest

pytest_plugins = ["pytester"]  # tests/test_pytest_plugin.py runs pytest on a repository of its own

os.environ.setdefault("MPLBACKEND", "Agg")
# the tests never read or fill the user's own cache: one fresh cache directory per test session
os.environ.setdefault("LYAPCERT_CACHE_DIR", tempfile.mkdtemp(prefix="lyapcert-test-cache-"))


@pytest.fixture(autouse=True)
def own_hints(tmp_path_factory, monkeypatch):
    """Every test measures into a hints directory of its own: a scheduling estimate read from times, overheads
    or links that an earlier test recorded would make a test pass in one order, or on one machine, only."""
    monkeypatch.setenv("LYAPCERT_HINTS_DIR", str(tmp_path_factory.mktemp("hints")))


def pytest_collection_modifyitems(config, items):
    """The tests marked slow first: with two test processes (pytest -n 2), the longest, the whole check, starts at
    once instead of ending the run alone. The order of the others is kept."""
    items.sort(key=lambda item: item.get_closest_marker("slow") is None)


@pytest.fixture
def ur5_urdf() -> Path:
    """The UR5 of the example-robot-data package (a data-only distribution: located, not imported); skips
    where it is not installed."""
    try:
        distribution = metadata.distribution("example-robot-data")
    except metadata.PackageNotFoundError:
        pytest.skip("example-robot-data is not installed")
    path = Path(distribution.locate_file(
        "cmeel.prefix/share/example-robot-data/robots/ur_description/urdf/ur5_robot.urdf"))
    if not path.exists():
        pytest.skip(f"the UR5 URDF is not at {path}")
    return path

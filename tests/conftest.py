import os
import tempfile

pytest_plugins = ["pytester"]  # tests/test_pytest_plugin.py runs pytest on a repository of its own

os.environ.setdefault("MPLBACKEND", "Agg")
# the tests never read or fill the user's own cache: one fresh cache directory per test session
os.environ.setdefault("LYAPCERT_CACHE_DIR", tempfile.mkdtemp(prefix="lyapcert-test-cache-"))


def pytest_collection_modifyitems(config, items):
    """The tests marked slow first: with two test processes (pytest -n 2), the longest, the whole check, starts at
    once instead of ending the run alone. The order of the others is kept."""
    items.sort(key=lambda item: item.get_closest_marker("slow") is None)

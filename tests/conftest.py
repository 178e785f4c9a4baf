import os
import tempfile

os.environ.setdefault("MPLBACKEND", "Agg")
# the tests never read or fill the user's own cache: one fresh cache directory per test session
os.environ.setdefault("LYAPCERT_CACHE_DIR", tempfile.mkdtemp(prefix="lyapcert-test-cache-"))

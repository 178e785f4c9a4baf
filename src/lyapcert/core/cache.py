"""The on-disk cache of gain-independent work (symbolic identities and other pure derivations).

An entry is found by the SHA-256 of its namespace and key *together with* the fingerprint of the code
(every source file of lyapcert and its proofs) and the versions of the packages that compute it, so an
edit of lyapcert or an upgrade of sympy makes every old entry unreachable (stale entries are never read).
Each entry file carries an HMAC-SHA256 of its bytes under a secret key kept in the cache directory
(mode 0600): a truncated, edited or foreign file fails the check, is counted, removed and recomputed,
never trusted. The key guards against corruption and against files planted by other users, not against
someone who can already write the user's own files.

The cache changes how long a run takes, never what it returns: a hit returns exactly the value that the
computation returned when the entry was written (the tests compare cold, warm and bypassed runs).
Location: ``$LYAPCERT_CACHE_DIR``, else the user's cache directory (platformdirs), ``lyapcert``.
``LYAPCERT_NO_CACHE=1`` (the CLI's ``--no-cache``) bypasses it: nothing read, nothing written.
"""

from __future__ import annotations

import copy
import hashlib
import hmac
import os
import pickle
import secrets
import tempfile
from collections import OrderedDict
from contextlib import contextmanager
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import Any, Callable
from importlib import metadata, util

from lyapcert.core.affinity import note_made, note_missed, note_reused

__all__ = ["DiskCache", "active_cache", "bypassed", "configure", "register_memo", "forget_memos", "ProcessMemo", "cached", "code_fingerprint", "CACHE_DIR_ENV", "NO_CACHE_ENV"]

CACHE_DIR_ENV = "LYAPCERT_CACHE_DIR"
NO_CACHE_ENV = "LYAPCERT_NO_CACHE"
_MAGIC = b"lyapcert-cache/1\n"
_PACKAGES = ("sympy", "numpy", "scipy", "mpmath", "cvxpy", "clarabel", "numba", "llvmlite", "python-flint", "symengine")


@lru_cache(maxsize=1)
def code_fingerprint() -> str:
    """SHA-256 over the bytes of every .py file of lyapcert (library and proofs), and the package versions."""
    digest = hashlib.sha256()
    roots = [Path(__file__).resolve().parents[1]]  # the lyapcert package
    proofs = util.find_spec("lyapcert.proofs")  # located, not imported
    if proofs is not None and proofs.submodule_search_locations:
        roots += [Path(p) for p in proofs.submodule_search_locations]
    for root in roots:
        for path in sorted(root.rglob("*.py")):
            digest.update(str(path.relative_to(root)).encode() + b"\0" + path.read_bytes() + b"\0")
    for name in _PACKAGES:
        try:
            version = metadata.version(name)
        except metadata.PackageNotFoundError:
            version = "absent"
        digest.update(f"{name}={version}\0".encode())
    return digest.hexdigest()


def default_directory() -> Path:
    if os.environ.get(CACHE_DIR_ENV):
        return Path(os.environ[CACHE_DIR_ENV])
    import platformdirs

    return Path(platformdirs.user_cache_dir("lyapcert", appauthor=False))


@dataclass
class CacheStats:
    hits: int = 0
    misses: int = 0
    written: int = 0
    rejected: int = 0  # corrupted or foreign entries, removed and recomputed

    def to_dict(self) -> dict:
        return dict(self.__dict__)


@dataclass
class DiskCache:
    directory: Path
    stats: CacheStats = field(default_factory=CacheStats)

    def _key(self) -> bytes | None:
        """The secret key, made on first use; None when the directory gives no usable one (the key is a
        directory, the directory is a file or not writable): the cache then holds nothing, each lookup a miss."""
        try:
            return self._read_or_make_key()
        except OSError:
            return None

    def _read_or_make_key(self) -> bytes | None:
        self.directory.mkdir(parents=True, exist_ok=True)
        path = self.directory / "key"
        try:
            key = path.read_bytes()
            if len(key) == 32:
                return key
        except FileNotFoundError:
            pass
        key = secrets.token_bytes(32)
        fd, tmp = tempfile.mkstemp(dir=self.directory, prefix=".key-")
        with os.fdopen(fd, "wb") as handle:
            handle.write(key)
        os.chmod(tmp, 0o600)
        try:
            os.link(tmp, path)  # first writer wins; everyone then reads the same key
        except FileExistsError:
            pass
        finally:
            os.unlink(tmp)
        key = path.read_bytes()
        return key if len(key) == 32 else None

    def _entry(self, namespace: str, key: bytes) -> Path:
        name = hashlib.sha256(namespace.encode() + b"\0" + key + b"\0" + code_fingerprint().encode()).hexdigest()
        return self.directory / "entries" / name[:2] / name

    def get(self, namespace: str, key: bytes) -> tuple[bool, Any]:
        path = self._entry(namespace, key)
        try:
            data = path.read_bytes()
        except (FileNotFoundError, NotADirectoryError):
            self.stats.misses += 1
            return False, None
        except OSError:
            self.stats.misses += 1
            return False, None
        secret = self._key()
        if secret is None:  # nothing can be authenticated: nothing is trusted
            self.stats.misses += 1
            return False, None
        tag, payload = data[len(_MAGIC):len(_MAGIC) + 32], data[len(_MAGIC) + 32:]
        expected = hmac.new(secret, namespace.encode() + b"\0" + key + b"\0" + payload, "sha256").digest()
        if not data.startswith(_MAGIC) or not hmac.compare_digest(tag, expected):
            self._reject(path)
            return False, None
        try:
            value = pickle.loads(payload)  # authenticated above: only bytes this cache's key signed are loaded
        except Exception:  # noqa: BLE001 - an entry that does not load is recomputed, whatever the reason
            self._reject(path)
            return False, None
        self.stats.hits += 1
        return True, value

    def _reject(self, path: Path) -> None:
        self.stats.rejected += 1
        self.stats.misses += 1
        try:
            path.unlink()
        except OSError:
            pass

    def put(self, namespace: str, key: bytes, value: Any) -> None:
        try:
            payload = pickle.dumps(value, protocol=pickle.HIGHEST_PROTOCOL)
        except (pickle.PicklingError, TypeError, AttributeError):
            return  # not storable: computed again next time
        secret = self._key()
        if secret is None:
            return  # no key to sign with: computed again next time
        try:
            tag = hmac.new(secret, namespace.encode() + b"\0" + key + b"\0" + payload, "sha256").digest()
            path = self._entry(namespace, key)
            path.parent.mkdir(parents=True, exist_ok=True)
            fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=".tmp-")
            with os.fdopen(fd, "wb") as handle:
                handle.write(_MAGIC + tag + payload)
            os.replace(tmp, path)  # readers see the old entry or the whole new one, never a part
            self.stats.written += 1
        except OSError:
            pass  # a read-only or full cache directory slows the run down, nothing more


_ACTIVE: DiskCache | None | bool = True  # True: not configured yet, use the environment


_MEMO_CLEARERS: list[Callable[[], None]] = []


def register_memo(clear: Callable[[], None]) -> None:
    """An in-process memo of decisions (such as the identity decisions) to forget whenever this process's cache
    changes: a run with another cache, or none, then starts from nothing remembered."""
    _MEMO_CLEARERS.append(clear)


def forget_memos() -> None:
    for clear in _MEMO_CLEARERS:
        clear()


class ProcessMemo:
    """Values computed in this process, by a key naming everything they depend on, least recently used dropped
    first. A hit returns a deep copy, so a caller that annotates its value (a Result's seconds, say) never
    changes what the next hit returns. Registered with :func:`register_memo`, so it is forgotten whenever the
    process's cache changes."""

    def __init__(self, limit: int = 1024):
        self._entries: OrderedDict = OrderedDict()
        self._limit = limit
        register_memo(self._entries.clear)

    def get(self, key) -> Any:
        """The value kept under ``key`` (a copy), or None."""
        value = self._entries.get(key)
        if value is None:
            note_missed((id(self), key))
            return None
        note_reused((id(self), key))
        self._entries.move_to_end(key)
        return copy.deepcopy(value)

    def put(self, key, value) -> None:
        note_made((id(self), key))
        self._entries[key] = copy.deepcopy(value)
        if len(self._entries) > self._limit:
            self._entries.popitem(last=False)

    def clear(self) -> None:
        self._entries.clear()

    def __len__(self) -> int:
        return len(self._entries)


def configure(enabled: bool = True, directory: Path | str | None = None) -> DiskCache | None:
    """Set this process's cache (``enabled=False``: bypass). Returns it."""
    global _ACTIVE
    before = _ACTIVE.directory if isinstance(_ACTIVE, DiskCache) else _ACTIVE
    _ACTIVE = DiskCache(Path(directory) if directory else default_directory()) if enabled else None
    if (_ACTIVE.directory if _ACTIVE is not None else None) != before:
        forget_memos()
    return _ACTIVE


@contextmanager
def bypassed():
    """Nothing read from or written to the disk cache inside this block, and nothing remembered in this process
    from before it used (recheck trusts no stored value)."""
    global _ACTIVE
    previous, _ACTIVE = _ACTIVE, None
    forget_memos()
    try:
        yield
    finally:
        _ACTIVE = previous


def active_cache() -> DiskCache | None:
    if _ACTIVE is True:
        return configure(os.environ.get(NO_CACHE_ENV, "") in ("", "0"))
    return _ACTIVE


def cached(namespace: str, key: bytes, compute: Callable[[], Any]) -> Any:
    """compute(), or the value an earlier compute() with the same namespace, key and code stored."""
    cache = active_cache()
    if cache is None:
        return compute()
    found, value = cache.get(namespace, key)
    if found:
        return value
    value = compute()
    cache.put(namespace, key, value)
    return value

"""A cache of derived arrays that are expensive to build (FIR taps, radiation tables) for faster starts.

Building the hull's wave-filter taps and radiation tables took 0.3-1 s of every start, the
mooring statics' first guess 0.3 s (scipy.optimize's import); each is a pure function of its
inputs. :func:`cached_arrays` keeps them in ``<cache root>/derived/<kind>-<key>.npz``: ``key`` is a
SHA-256 of everything the result depends on: a format version, the kind, the source code of the
modules that compute it, the numpy version, the BLAS libraries loaded and their versions, and every
input (arrays by dtype, shape and bytes, scalars by type and repr, dataclasses field by field). A
changed input or code never finds an old file. Every build runs with one BLAS thread
(threadpoolctl's limit, lifted afterwards): a matrix product's last bits depend on the thread
count, so a build in a host with all cores, one in an orchestrator run (one thread) and one in a
process that had set another count gave three versions of the same tables, and which one a model
got depended on which process had written the file (two hull FMUs in one C host differed at
round-off; format 1 keyed the files by the thread count the process reported, which was not
always the one the build ran with). Without threadpoolctl nothing is cached (and the build runs
as the process is set). The file is plain ``.npz`` (no pickle: ``np.load(...,
allow_pickle=False)``) holding the arrays, the key and a SHA-256 of the arrays; a file that does
not load, whose key or checksum does not match, or whose arrays differ from the expected names,
is ignored (logged) and rebuilt. Files are written to a temporary name and renamed (concurrent
processes agree on one file). What is returned is bit for bit what ``build()`` returns on one BLAS
thread in the same process.

Cache root: ``$DDMS_FMU_CACHE``, else ``$XDG_CACHE_HOME/ddms-fmu``, else ``~/.cache/ddms-fmu`` (the
folder of the FMUs' staged sources, :mod:`fmus.common.fmi.bootstrap`). ``DDMS_DERIVED_CACHE=0``
turns the cache off; a cache folder that cannot be written only costs the rebuild. Files are never
pruned (0.2-3 MB each: one set per hull, heading, step size and BLAS thread count, one first guess
per mooring system and fairlead position); deleting the folder only costs the next start a rebuild.
"""

from __future__ import annotations

import dataclasses
import hashlib
import importlib.util
import logging
import os
import sys
import tempfile
import zipfile
from collections.abc import Callable
from enum import Enum
from pathlib import Path

import numpy as np

LOG = logging.getLogger(__name__)

FORMAT_VERSION = 2  # 2: builds on one BLAS thread, the thread count no longer in the key
#: Environment variable that turns the cache off ("0").
SWITCH = "DDMS_DERIVED_CACHE"
SUBDIR = "derived"
_KEY, _CHECKSUM = "__key__", "__checksum__"


def cache_dir() -> Path:
    """``<cache root>/derived``: $DDMS_FMU_CACHE, else $XDG_CACHE_HOME/ddms-fmu, else ~/.cache/ddms-fmu."""
    env = os.environ.get("DDMS_FMU_CACHE")
    if env:
        return Path(env) / SUBDIR
    xdg = os.environ.get("XDG_CACHE_HOME")
    base = Path(xdg) if xdg else Path.home() / ".cache"
    return base / "ddms-fmu" / SUBDIR


def enabled() -> bool:
    return os.environ.get(SWITCH, "1") != "0"


def content_key(kind: str, inputs: dict, sources: tuple[str, ...], skip: tuple[str, ...] = ()) -> str | None:
    """SHA-256 (hex) of a result's kind, the source files of ``sources`` (module names) and ``inputs``.

    Parameters
    ----------
    kind : str
    inputs : dict
        ``{name: value}``: arrays, scalars, strings, enums, and dataclasses, dicts, lists and tuples
        of those (walked field by field, in a fixed order).
    sources : tuple of str
        Module names; a module not imported is located without being run (``importlib.util.find_spec``).
    skip : tuple of str
        Dataclass fields left out at any depth (descriptions such as a ``source`` path).

    Returns
    -------
    str or None
        None if a source file cannot be read (the result is then not cached).

    Raises
    ------
    TypeError
        An input of another type.
    """
    blas = blas_libraries()
    if blas is None:
        return None
    digest = hashlib.sha256(f"ddms-derived {FORMAT_VERSION} {kind} numpy {np.__version__} {blas}\n".encode())
    for name in sources:
        path = _source_file(name)
        try:
            digest.update(name.encode() + b"\n" + Path(path).read_bytes())
        except (OSError, TypeError):
            return None
    for name in sorted(inputs):
        digest.update(f"\n{name}=".encode())
        _feed(digest, inputs[name], frozenset(skip), name)
    return digest.hexdigest()


def blas_libraries() -> str | None:
    """The BLAS libraries loaded and their versions, or None without threadpoolctl (which
    :func:`cached_arrays` needs to build on one thread)."""
    try:
        from threadpoolctl import threadpool_info
    except ImportError:
        LOG.debug("threadpoolctl not available: builds cannot be put on one BLAS thread, nothing is cached")
        return None
    libraries = sorted((str(i.get("internal_api")), str(i.get("version")))
                       for i in threadpool_info() if i.get("user_api") == "blas")
    return repr(libraries)


def _one_thread_build(build: Callable[[], dict[str, np.ndarray]]) -> dict[str, np.ndarray]:
    """``build()`` with every BLAS library on one thread (the limit lifted afterwards), so that its
    bits do not depend on the thread count the process runs with; as is without threadpoolctl."""
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:
        return build()
    with threadpool_limits(limits=1, user_api="blas"):
        return build()


def _source_file(name: str) -> str | None:
    module = sys.modules.get(name)
    if module is not None:
        return getattr(module, "__file__", None)
    try:
        spec = importlib.util.find_spec(name)
    except (ImportError, ValueError):
        return None
    return None if spec is None else spec.origin


def _feed(digest, value, skip: frozenset, where: str) -> None:
    """Add a canonical byte form of ``value`` to ``digest`` (types and shapes included)."""
    if isinstance(value, np.ndarray):
        if value.dtype.kind not in "biufcUS":
            raise TypeError(f"derived-cache input {where}: array of {value.dtype}")
        array = np.ascontiguousarray(value)
        digest.update(f"array {array.dtype.str} {array.shape}:".encode())
        digest.update(array.tobytes())
    elif isinstance(value, Enum):
        digest.update(f"enum {type(value).__qualname__}.{value.name};".encode())
    elif isinstance(value, bool | int | float | str | bytes | np.generic) or value is None:
        digest.update(f"{type(value).__name__} {value!r};".encode())
    elif dataclasses.is_dataclass(value) and not isinstance(value, type):
        digest.update(f"{type(value).__module__}.{type(value).__qualname__}(".encode())
        for f in dataclasses.fields(value):
            if f.name not in skip:
                digest.update(f"{f.name}=".encode())
                _feed(digest, getattr(value, f.name), skip, f"{where}.{f.name}")
        digest.update(b")")
    elif isinstance(value, dict):
        digest.update(f"dict {len(value)}{{".encode())
        for key in sorted(value, key=repr):
            _feed(digest, key, skip, where)
            _feed(digest, value[key], skip, f"{where}[{key!r}]")
        digest.update(b"}")
    elif isinstance(value, list | tuple):
        digest.update(f"{type(value).__name__} {len(value)}[".encode())
        for k, item in enumerate(value):
            _feed(digest, item, skip, f"{where}[{k}]")
        digest.update(b"]")
    else:
        raise TypeError(f"derived-cache input {where}: {type(value).__name__} (arrays, scalars, enums, "
                        "dataclasses and containers of them only)")


def _checksum(arrays: dict[str, np.ndarray]) -> str:
    digest = hashlib.sha256()
    for name in sorted(arrays):
        array = np.ascontiguousarray(arrays[name])
        digest.update(f"{name} {array.dtype.str} {array.shape}\n".encode())
        digest.update(array.tobytes())
    return digest.hexdigest()


def _text_array(text: str) -> np.ndarray:
    return np.frombuffer(text.encode("ascii"), dtype=np.uint8)


def load(path: Path, key: str, names: tuple[str, ...]) -> dict[str, np.ndarray] | None:
    """The arrays of a cache file if it validates (key, names, checksum), else None."""
    try:
        with np.load(path, allow_pickle=False) as data:
            files = set(data.files)
            if files != set(names) | {_KEY, _CHECKSUM}:
                LOG.info("derived cache %s: arrays %s, expected %s: rebuilt", path.name, sorted(files), sorted(names))
                return None
            if data[_KEY].tobytes().decode("ascii") != key:
                LOG.info("derived cache %s: key does not match: rebuilt", path.name)
                return None
            arrays = {name: data[name] for name in names}
            checksum = data[_CHECKSUM].tobytes().decode("ascii")
    except FileNotFoundError:
        return None
    except (OSError, ValueError, KeyError, EOFError, UnicodeDecodeError, zipfile.BadZipFile) as exc:
        LOG.info("derived cache %s unreadable (%s): rebuilt", path.name, exc)
        return None
    if checksum != _checksum(arrays):
        LOG.info("derived cache %s: checksum does not match: rebuilt", path.name)
        return None
    return arrays


def store(path: Path, key: str, arrays: dict[str, np.ndarray]) -> None:
    """Write a cache file atomically; a failure is logged, never raised."""
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.stem}-", suffix=".npz", dir=path.parent)
        try:
            with os.fdopen(fd, "wb") as handle:
                np.savez(handle, **arrays, **{_KEY: _text_array(key), _CHECKSUM: _text_array(_checksum(arrays))})
            os.replace(tmp, path)
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise
    except OSError as exc:
        LOG.info("derived cache not written (%s): %s", path.parent, exc)


def cached_arrays(kind: str, inputs: dict, build: Callable[[], dict[str, np.ndarray]], names: tuple[str, ...],
                  sources: tuple[str, ...], skip: tuple[str, ...] = ()) -> dict[str, np.ndarray]:
    """``build()``'s arrays, from the cache when a valid file for exactly these inputs and code exists.

    Parameters
    ----------
    kind : str
        What is built (a file-name-safe word, e.g. ``"hull-fir-taps"``).
    inputs : dict
        Everything the result depends on besides the code: ``{name: ndarray or scalar}``.
    build : callable
        Returns ``{name: ndarray}`` with the keys ``names`` (numeric arrays).
    names : tuple of str
        The names of the arrays ``build()`` returns (names starting with ``__`` are reserved).
    sources : tuple of str
        Names of the modules whose code computes the result.
    skip : tuple of str
        Dataclass fields of the inputs left out of the key (:func:`content_key`).

    Returns
    -------
    dict
        ``{name: ndarray}``, identical to what ``build()`` returns on one BLAS thread.
    """
    key = content_key(kind, inputs, sources, skip) if enabled() else None
    if key is None:
        return _one_thread_build(build)
    path = cache_dir() / f"{kind}-{key[:32]}.npz"
    arrays = load(path, key, names)
    if arrays is not None:
        LOG.debug("derived cache hit: %s", path.name)
        return arrays
    arrays = _one_thread_build(build)
    if set(arrays) != set(names):
        raise ValueError(f"derived-cache result of {kind}: arrays {sorted(arrays)}, declared {sorted(names)}")
    for name, value in arrays.items():
        if name.startswith("__") or not isinstance(value, np.ndarray) or value.dtype.kind not in "biufc":
            raise TypeError(f"derived-cache result {name!r} must be a numeric array")
    store(path, key, arrays)
    return arrays

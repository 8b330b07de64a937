"""The derived-array cache: bit-identical results, keys on inputs and code, and files that do not validate."""

from __future__ import annotations

import os

import numpy as np
import pytest

from fmus.common import derived_cache
from fmus.common.derived_cache import cache_dir, cached_arrays

SOURCES = ("fmus.common.derived_cache",)


@pytest.fixture(autouse=True)
def cache_root(tmp_path, monkeypatch):
    monkeypatch.setenv("DDMS_FMU_CACHE", str(tmp_path / "cache"))
    monkeypatch.delenv(derived_cache.SWITCH, raising=False)
    return tmp_path / "cache"


class Builder:
    """Counts builds; returns arrays that depend on the input."""

    def __init__(self) -> None:
        self.calls = 0

    def __call__(self, x: np.ndarray):
        def build():
            self.calls += 1
            return {"a": np.sin(x) * 1e3, "b": np.arange(x.size, dtype=np.int64)}

        return build


def _files():
    return sorted(cache_dir().glob("*.npz")) if cache_dir().is_dir() else []


def test_hit_is_identical_and_builds_once():
    x = np.linspace(0.0, 7.0, 1001)
    builder = Builder()
    first = cached_arrays("test", {"x": x, "scale": 2.0}, builder(x), ("a", "b"), SOURCES)
    second = cached_arrays("test", {"x": x, "scale": 2.0}, builder(x), ("a", "b"), SOURCES)
    assert builder.calls == 1 and len(_files()) == 1
    for name in ("a", "b"):
        assert second[name].dtype == first[name].dtype and np.array_equal(second[name], first[name])


@pytest.mark.parametrize("change", ["array", "scalar", "dtype"])
def test_any_changed_input_misses(change):
    x = np.linspace(0.0, 7.0, 11)
    builder = Builder()
    cached_arrays("test", {"x": x, "scale": 2.0}, builder(x), ("a", "b"), SOURCES)
    y = x.copy()
    inputs = {"x": x, "scale": 2.0}
    if change == "array":
        y[3] = np.nextafter(y[3], 10.0)
        inputs["x"] = y
    elif change == "scalar":
        inputs["scale"] = 2.0000000000000004
    else:
        inputs["x"] = x.astype(np.float32)
    cached_arrays("test", inputs, builder(y), ("a", "b"), SOURCES)
    assert builder.calls == 2 and len(_files()) == 2


def _corrupt_truncated(path):
    path.write_bytes(path.read_bytes()[:200])


def _corrupt_random(path):
    path.write_bytes(np.random.default_rng(1).bytes(5000))


def _corrupt_empty(path):
    path.write_bytes(b"")


def _corrupt_values(path):
    """A changed value with the old checksum (as a flipped bit on disk would be)."""
    with np.load(path) as data:
        arrays = {k: data[k].copy() for k in data.files}
    arrays["a"][0] += 1.0
    with open(path, "wb") as handle:
        np.savez(handle, **arrays)


def _corrupt_pickle(path):
    """An object array (a pickle that would run code if loaded with allow_pickle)."""
    class Evil:
        def __reduce__(self):
            return (os.system, ("touch /tmp/ddms-derived-cache-pwned",))

    with np.load(path) as data:
        arrays = {k: data[k].copy() for k in data.files}
    arrays["a"] = np.array([Evil()], dtype=object)
    with open(path, "wb") as handle:
        np.savez(handle, **arrays)
    assert b"system" in path.read_bytes()  # the pickle really is in the file


@pytest.mark.parametrize("corrupt", [_corrupt_truncated, _corrupt_random, _corrupt_empty, _corrupt_values,
                                     _corrupt_pickle])
def test_a_file_that_does_not_validate_is_rebuilt(corrupt):
    x = np.linspace(0.0, 7.0, 101)
    builder = Builder()
    reference = cached_arrays("test", {"x": x}, builder(x), ("a", "b"), SOURCES)
    (path,) = _files()
    corrupt(path)
    again = cached_arrays("test", {"x": x}, builder(x), ("a", "b"), SOURCES)
    assert builder.calls == 2
    assert np.array_equal(again["a"], reference["a"]) and np.array_equal(again["b"], reference["b"])
    assert not os.path.exists("/tmp/ddms-derived-cache-pwned")
    third = cached_arrays("test", {"x": x}, builder(x), ("a", "b"), SOURCES)  # the rewritten file is good
    assert builder.calls == 2 and np.array_equal(third["a"], reference["a"])


def test_unwritable_cache_and_switch_off(cache_root, monkeypatch):
    x = np.linspace(0.0, 1.0, 5)
    builder = Builder()
    cache_root.parent.mkdir(parents=True, exist_ok=True)
    cache_root.write_text("a file where the cache folder would be")
    out = cached_arrays("test", {"x": x}, builder(x), ("a", "b"), SOURCES)
    assert builder.calls == 1 and np.array_equal(out["a"], np.sin(x) * 1e3)
    cache_root.unlink()
    monkeypatch.setenv(derived_cache.SWITCH, "0")
    cached_arrays("test", {"x": x}, builder(x), ("a", "b"), SOURCES)
    cached_arrays("test", {"x": x}, builder(x), ("a", "b"), SOURCES)
    assert builder.calls == 3 and not _files()


def test_result_and_input_types_are_checked():
    x = np.zeros(3)
    with pytest.raises(ValueError, match="declared"):
        cached_arrays("test", {"x": x}, lambda: {"a": x}, ("a", "b"), SOURCES)
    with pytest.raises(TypeError, match="numeric array"):
        cached_arrays("test", {"x": x}, lambda: {"a": np.array(["s"])}, ("a",), SOURCES)
    with pytest.raises(TypeError, match="arrays, scalars"):
        cached_arrays("test", {"x": [1.0, object()]}, lambda: {"a": x}, ("a",), SOURCES)


def test_dataclass_inputs_key_every_field_but_the_skipped():
    from dataclasses import dataclass, replace

    @dataclass(frozen=True)
    class Part:
        source: str
        values: np.ndarray
        table: dict

    part = Part("a.txt", np.arange(3.0), {"k": (1, 2.0)})
    key = derived_cache.content_key("test", {"p": part}, SOURCES, skip=("source",))
    assert derived_cache.content_key("test", {"p": replace(part, source="b.txt")}, SOURCES, skip=("source",)) == key
    assert derived_cache.content_key("test", {"p": replace(part, source="b.txt")}, SOURCES) != \
        derived_cache.content_key("test", {"p": part}, SOURCES)
    changed = [replace(part, values=np.arange(3)), replace(part, values=np.arange(4.0)),
               replace(part, table={"k": (1, 2.5)}), replace(part, table={"k": [1, 2.0]})]
    for other in changed:
        assert derived_cache.content_key("test", {"p": other}, SOURCES, skip=("source",)) != key

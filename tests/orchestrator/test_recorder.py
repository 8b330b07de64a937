"""Recording that survives any stop, checkpoints, output directories (no FMUs: fast)."""

import os

import h5py
import numpy as np
import pytest
import xarray as xr

from orchestrator.atomic import tmp_name, write_atomic
from orchestrator.checkpoint import Checkpoint, CheckpointError, read_checkpoint, write_checkpoint
from orchestrator.recorder import INCOMPLETE, Recorder, is_live, recover
from orchestrator.rundir import OutputError, RunDirectory

CHANNELS = {"surge": ("m", "hull: surge"), "tension_1": ("N", "mooring: tension")}


def _rows(k):
    return 0.2 * k, np.array([np.sin(0.1 * k), 2e6 + k])


def _record(path, n, rows=1001, flush_rows=300):
    rec = Recorder.create(path, CHANNELS, {"case": "gom", "seed": 3}, rows, flush_rows=flush_rows)
    for k in range(n):
        rec.append(*_rows(k))
    return rec


def test_file_is_readable_while_written_and_holds_every_flushed_row(tmp_path):
    path = tmp_path / "results.nc"
    rec = _record(path, 700)  # two flushes of 300 rows; 100 rows still in memory
    for opened in (xr.open_dataset(path), xr.open_dataset(path, engine="h5netcdf")):
        with opened as ds:
            t = ds["time"].values
            assert ds.sizes["time"] == 1001 and ds.attrs["completed"] == 0 and ds.attrs["stopped_reason"] == INCOMPLETE
            assert np.array_equal(t[:600], 0.2 * np.arange(600)) and np.all(np.isnan(t[600:]))
            assert np.array_equal(ds["tension_1"].values[:600], 2e6 + np.arange(600))
            assert ds["surge"].attrs["units"] == "m"
    assert is_live(path)
    os.close(rec._fd)  # what a kill leaves: no close
    rows, last = recover(path)
    assert (rows, last) == (600, 0.2 * 599)
    with h5py.File(path, "r") as f:
        assert f["time"].shape == (600,) and f.attrs["completed"] == 0 and f.attrs["stopped_reason"] == INCOMPLETE
    assert not is_live(path)


def test_close_keeps_recorded_rows_and_sets_the_reason(tmp_path):
    path = tmp_path / "results.nc"
    rec = _record(path, 1001)
    rec.close(True, stopped_reason="finished")
    with xr.open_dataset(path, engine="h5netcdf") as ds:
        assert ds.sizes["time"] == 1001 and ds.attrs["completed"] == 1 and ds.attrs["stopped_reason"] == "finished"
        assert ds.attrs["seed"] == 3 and "note" not in ds.attrs
        assert np.array_equal(ds["surge"].values, np.sin(0.1 * np.arange(1001)))
    rec = _record(tmp_path / "short.nc", 450)
    rec.close(False, stopped_reason="interrupted (SIGTERM)")
    with h5py.File(tmp_path / "short.nc", "r") as f:
        assert f["time"].shape == (450,) and f.attrs["stopped_reason"] == "interrupted (SIGTERM)"
    with pytest.raises(OSError, match="all 1001 rows"):
        rec = _record(tmp_path / "over.nc", 1001)
        rec.append(*_rows(1001))


def test_resume_keeps_the_first_rows_and_records_the_rest(tmp_path):
    path = tmp_path / "results.nc"
    _record(path, 1001).close(False, stopped_reason="interrupted (SIGINT)")
    rec = Recorder.resume(path, CHANNELS, 1001, 600, flush_rows=300, resumed_at="120")
    with h5py.File(path, "r") as f:
        assert f.attrs["completed"] == 0 and np.all(np.isnan(f["time"][600:]))
    for k in range(600, 1001):
        rec.append(*_rows(k))
    rec.close(True, stopped_reason="finished")
    _record(tmp_path / "straight.nc", 1001).close(True, stopped_reason="finished")
    with h5py.File(path, "r") as a, h5py.File(tmp_path / "straight.nc", "r") as b:
        for name in ("time", *CHANNELS):
            assert np.array_equal(a[name][:], b[name][:]), name
        assert a.attrs["resumed_at"] == "120"


def _h5netcdf_image(channels, attributes, rows, data):
    """The results file as h5netcdf writes it (the reference for the layout of :func:`build_image`)."""
    import uuid

    import h5netcdf

    h5 = h5py.File(f"reference-{uuid.uuid4().hex}.nc", "w", driver="core", backing_store=False, track_order=True)
    with h5netcdf.File(h5, "w") as nc:
        nc.dimensions = {"time": rows}
        for name, (unit, description) in {"time": ("s", "simulated time"), **channels}.items():
            values = np.full(rows, np.nan)
            if name in data:
                values[: len(data[name])] = data[name]
            var = nc.create_variable(name, ("time",), "<f8", data=values)
            var.attrs["units"] = unit
            var.attrs["long_name"] = description
        for key, value in attributes.items():
            nc.attrs[key] = int(value) if isinstance(value, bool) else value
    h5.flush()
    image = h5.id.get_file_image()
    h5.close()
    return image


def _layout(image):
    """Everything a reader sees in a results file image but the library versions in _NCProperties."""
    import io

    with h5py.File(io.BytesIO(image), "r") as f:
        seen = {"/": sorted((k, repr(f.attrs[k]), str(f.attrs.get_id(k).dtype), f.attrs.get_id(k).shape)
                            for k in f.attrs if k != "_NCProperties"), "order": list(f)}
        for name, d in f.items():
            attrs = sorted((k, str(d.attrs.get_id(k).dtype), d.attrs.get_id(k).shape,
                            None if k.endswith("_LIST") else repr(d.attrs[k])) for k in d.attrs)
            dims = [f[r].name for r in d.attrs["DIMENSION_LIST"][0]] if "DIMENSION_LIST" in d.attrs else None
            refs = sorted(f[r[0]].name for r in d.attrs["REFERENCE_LIST"]) if "REFERENCE_LIST" in d.attrs else None
            seen[name] = (d.shape, d.maxshape, str(d.dtype), d.chunks, d.fillvalue,
                          d.id.get_create_plist().get_layout(), attrs, dims, refs, d[()].tobytes())
    return seen


@pytest.mark.parametrize("rows", [0, 1, 9])
def test_results_image_has_the_layout_h5netcdf_writes(rows):
    from orchestrator.recorder import build_image

    channels = {f"tension_{k}": ("N", f"mooring: tension {k}") for k in range(1, 6)} | CHANNELS
    attributes = {"case": "gom", "seed": 3, "dt": 0.2, "completed": False, "note": "rows"}
    data = {"time": 0.2 * np.arange(min(rows, 4)), "surge": np.ones(min(rows, 2))}
    image, offsets = build_image(channels, attributes, rows, data)
    assert _layout(image) == _layout(_h5netcdf_image(channels, attributes, rows, data))
    assert sorted(offsets) == (sorted(["time", *channels]) if rows else [])


def test_atomic_write_leaves_nothing_on_failure(tmp_path):
    target = tmp_path / "config.json"
    write_atomic(target, [b"old"])

    def chunks():
        yield b"new, half"
        raise OSError(28, "No space left on device")

    with pytest.raises(OSError, match="No space"):
        write_atomic(target, chunks())
    assert target.read_bytes() == b"old" and not tmp_name(target).exists()


def _checkpoint():
    return Checkpoint("abc", 300, 60.0, 301, {"waves": b"\x00\x01opaque", "hull": bytes(range(256)) * 10},
                      {"waves": "g-1", "hull": "g-2"}, {"mooring->hull": np.array([1.5, -2.0, 1e6]),
                                                        "hull->mooring": None})


def test_checkpoint_round_trip_and_every_corruption_refused(tmp_path):
    path = tmp_path / "checkpoint.bin"
    write_checkpoint(path, _checkpoint())
    back = read_checkpoint(path)
    assert (back.run_id, back.step, back.time, back.rows) == ("abc", 300, 60.0, 301)
    assert back.fmu_states == _checkpoint().fmu_states and back.fmu_guids == {"waves": "g-1", "hull": "g-2"}
    assert np.array_equal(back.history["mooring->hull"], [1.5, -2.0, 1e6]) and back.history["hull->mooring"] is None
    raw = path.read_bytes()
    for k in (0, 20, 40, len(raw) // 2, len(raw) - 1):  # magic, prefix, header, a blob, the digest
        damaged = bytearray(raw)
        damaged[k] ^= 0x5A
        path.write_bytes(bytes(damaged))
        with pytest.raises(CheckpointError):
            read_checkpoint(path)
    path.write_bytes(raw[:-100])
    with pytest.raises(CheckpointError, match="checksum|not a checkpoint"):
        read_checkpoint(path)
    with pytest.raises(CheckpointError, match="no checkpoint"):
        read_checkpoint(tmp_path / "missing.bin")


def test_checkpoint_with_a_valid_digest_but_a_bad_header_is_refused(tmp_path):
    import hashlib
    import json
    import struct

    from orchestrator.checkpoint import MAGIC

    def forged(header, blobs=b"", version=1):
        body = MAGIC + struct.pack("<IQ", version, len(header)) + header + blobs
        return body + hashlib.sha256(body).digest()

    path = tmp_path / "checkpoint.bin"
    good = {"run_id": "a", "step": 1, "time": 0.2, "rows": 2, "blobs": []}
    for header, match in ((json.dumps(good).encode(), None), (b"{not json", "unreadable header"),
                          (json.dumps({**good, "step": "1"}).encode(), "field 'step'"),
                          (json.dumps({**good, "blobs": [{"kind": "pickle"}]}).encode(), "malformed"),
                          (json.dumps({**good, "blobs": [{"kind": "fmu", "name": "x", "guid": "g", "length": 5,
                                                          "sha256": "0"}]}).encode(), "truncated or corrupted")):
        path.write_bytes(forged(header))
        if match is None:
            assert read_checkpoint(path).step == 1
        else:
            with pytest.raises(CheckpointError, match=match):
                read_checkpoint(path)
    path.write_bytes(forged(json.dumps(good).encode(), version=2))
    with pytest.raises(CheckpointError, match="format version 2"):
        read_checkpoint(path)


def test_output_directory_rules(tmp_path):
    out = tmp_path / "a" / "b"
    with RunDirectory.claim(out) as d:
        assert out.is_dir() and d.earlier is None
        with pytest.raises(OutputError, match="in use by another run"):
            RunDirectory.claim(out)
    assert not out.exists()  # nothing published: the directories it made are gone again
    out.mkdir(parents=True)
    (out / "results.nc").write_bytes(b"x")
    (out / "stats.md").write_text("old")
    (out / "mine.txt").write_text("the user's")
    with pytest.raises(OutputError, match=r"holds an earlier run \(results.nc unreadable; results.nc, stats.md\)"):
        RunDirectory.claim(out)
    with RunDirectory.claim(out, overwrite=True) as d:
        assert (out / "stats.md").exists()  # removed only when the new run publishes
        d.clear()
        assert not (out / "stats.md").exists() and not (out / "results.nc").exists()
    assert (out / "mine.txt").exists() and not (out / ".run.lock").exists()
    with pytest.raises(OutputError, match="nothing to resume"):
        RunDirectory.claim(tmp_path / "empty", resume=True)
    with pytest.raises(OutputError, match="is a file"):
        RunDirectory.claim(out / "mine.txt")
    stale = out / ".results.nc.tmp-999999"
    stale.write_bytes(b"half")
    RunDirectory.claim(out).release()
    assert not stale.exists()

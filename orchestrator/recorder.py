"""Crash-safe NetCDF recording: the results file is readable at every moment, whatever stops the run.

The file is NetCDF-4 (HDF5) with a fixed ``time`` dimension holding every row the run will record;
each variable is stored contiguously and starts as NaN. HDF5 builds the file in memory (core driver,
no backing store; written through h5py in the layout h5netcdf gives the same file, dimension scale,
attributes and all, in a third of its time) and its bytes reach the disk through plain ``os`` calls,
written under a temporary name, flushed and renamed into place (:mod:`orchestrator.atomic`). During
the run rows go straight into the variables' storage with ``os.pwrite`` at their byte offsets, every
``flush_rows`` rows: the channels, ``fdatasync``, then ``time`` (see :meth:`Recorder.flush`). The
HDF5 metadata never changes while the run goes, so a kill (SIGKILL, a power loss) cannot leave a
broken file, and a full disk cannot hit HDF5 at all (the space is allocated when the file is
created). A row is recorded when its ``time`` is a number; ``completed = 0`` and ``stopped_reason =
"incomplete"`` until the run closes the file.

Closing writes the file again (the same way, atomically) with only the recorded rows and the final
``completed`` and ``stopped_reason``; :func:`recover` does the same for the file of a killed run.
Readers: ``xarray.open_dataset(path)``, ``h5py.File(path)``, at any time, also while it is written.
"""

from __future__ import annotations

import errno
import logging
import os
import uuid
from pathlib import Path

import numpy as np

from orchestrator.atomic import write_all, write_atomic

logger = logging.getLogger(__name__)

TIME = "time"
#: ``stopped_reason`` of a file whose run has not closed it (running, or killed).
INCOMPLETE = "incomplete"
NOTE = ("rows whose time is NaN were not recorded (the run stopped or was killed before them); "
        "`python -m orchestrator recover DIR` removes them")
#: Metadata of a results file beyond its data [bytes] (an upper bound, for space budgets).
METADATA_BYTES = 256 * 1024
_VARIABLE_ATTRS = ("units", "long_name")


class RecordingError(OSError):
    """The results could not be written; the message says what is on disk."""


def results_bytes(channels: int, rows: int) -> int:
    """Size of a results file of ``channels`` channels (time excluded) and ``rows`` rows [bytes]."""
    return 8 * (channels + 1) * rows + METADATA_BYTES


def build_image(channels: dict[str, tuple[str, str]], attributes: dict, rows: int,
                data: dict[str, np.ndarray] | None = None) -> tuple[bytes, dict[str, int]]:
    """A results file, in memory.

    Parameters
    ----------
    channels : dict
        ``{name: (unit, description)}`` in recording order (``time`` is added first).
    attributes : dict
        Global attributes (str, int, float or bool values).
    rows : int
        Length of the ``time`` dimension.
    data : dict, optional
        ``{name: array}`` initial values (``time`` included), each at most ``rows`` long; the rest
        is NaN.

    Returns
    -------
    image : bytes
        The whole file.
    offsets : dict
        ``{name: byte offset of the variable's first value}`` (``time`` included); ``{}`` if
        ``rows`` is 0 (no storage).
    """
    import h5py

    data = data or {}
    h5 = h5py.File(f"ddms-results-{uuid.uuid4().hex}.nc", "w", driver="core", backing_store=False, track_order=True)
    try:
        described = {TIME: ("s", "simulated time"), **channels}
        datasets = []
        for k, (name, (unit, description)) in enumerate(described.items()):
            values = np.full(rows, np.nan)
            given = data.get(name)
            if given is not None:
                values[: len(given)] = given
            # contiguous storage (its offset is what the run writes at); no rows: an unlimited,
            # chunked dimension, as netCDF makes a dimension of length 0
            layout = {"maxshape": (None,), "chunks": (1024,)} if rows == 0 else {}
            var = h5.create_dataset(name, data=values, dtype="<f8", track_order=True, **layout)
            if k == 0:  # time: the dimension scale, netCDF dimension 0
                var.attrs["_Netcdf4Dimid"] = np.int32(0)
                var.make_scale(TIME)
            var.attrs["_Netcdf4Coordinates"] = np.zeros(1, dtype=np.int32)
            var.attrs["units"] = unit
            var.attrs["long_name"] = description
            datasets.append(var)
        scale = datasets[0]
        for var in datasets[1:]:
            var.dims[0].attach_scale(scale)
        for key, value in attributes.items():
            h5.attrs[key] = value if isinstance(value, str) else np.array([int(value) if isinstance(value, bool)
                                                                           else value])
        h5.attrs["_NCProperties"] = np.bytes_(f"version=2,h5py={h5py.version.version},hdf5={h5py.version.hdf5_version}")
        h5.flush()
        offsets = {}
        if rows > 0:
            for name, dataset in zip(described, datasets, strict=True):
                offset = dataset.id.get_offset()
                if offset is None or dataset.dtype != np.dtype("<f8"):
                    raise RuntimeError(f"results variable {name} is not stored contiguously as <f8")
                offsets[name] = int(offset)
        image = h5.id.get_file_image()
    finally:
        h5.close()
    return image, offsets


class Recorder:
    """Rows of named float channels into a results file that survives any stop.

    Use :meth:`create` (a new file) or :meth:`resume` (continue a file from a row).

    Parameters
    ----------
    path : Path
        The results file (already written, with its storage allocated).
    names : list of str
        Channel names in ``append`` order.
    offsets : dict
        Byte offsets of the variables (``time`` included).
    rows_total : int
        Length of the file's ``time`` dimension.
    rows : int
        Rows already recorded.
    flush_rows : int
        Rows buffered between writes to disk.
    sync : bool
        ``fdatasync`` at each flush (survives a power loss, not only a kill).
    """

    def __init__(self, path: Path, names: list[str], offsets: dict[str, int], rows_total: int, rows: int = 0,
                 flush_rows: int = 300, sync: bool = True) -> None:
        self.path = Path(path)
        self.names = list(names)
        self.rows_total = int(rows_total)
        self.rows = int(rows)
        self.flush_rows = max(1, int(flush_rows))
        self.sync = sync
        self._offsets = [offsets[n] for n in self.names] if rows_total else []
        self._time_offset = offsets.get(TIME, 0)
        self._buffer = np.empty((self.flush_rows, len(self.names) + 1))  # a row per step: time, channels
        self._fill = 0
        self._fd = os.open(self.path, os.O_WRONLY)

    @classmethod
    def create(cls, path: Path, channels: dict[str, tuple[str, str]], attributes: dict, rows: int,
               flush_rows: int = 300, sync: bool = True) -> Recorder:
        """A new results file of ``rows`` rows (replacing ``path`` atomically)."""
        attrs = {**attributes, "completed": 0, "stopped_reason": INCOMPLETE, "note": NOTE}
        image, offsets = build_image(channels, attrs, rows)
        write_atomic(path, [image], sync=sync)
        return cls(path, list(channels), offsets, rows, 0, flush_rows, sync)

    @classmethod
    def resume(cls, path: Path, channels: dict[str, tuple[str, str]], rows_total: int, rows_kept: int,
               flush_rows: int = 300, sync: bool = True, **attributes) -> Recorder:
        """Continue the results file ``path`` after its first ``rows_kept`` rows.

        The file is written again, ``rows_total`` long, with its attributes (``attributes``
        added) and its first ``rows_kept`` rows; the rest is NaN and is recorded again.

        Raises
        ------
        RecordingError
            ``path`` has other channels or fewer than ``rows_kept`` recorded rows.
        """
        read = read_results(path, rows_kept)
        if read["rows"] < rows_kept:
            raise RecordingError(f"{path}: holds {read['rows']} recorded rows, the checkpoint needs {rows_kept}")
        if set(read["channels"]) != set(channels):
            raise RecordingError(f"{path}: its channels differ from this run's")
        attrs = {**read["attributes"], **attributes, "completed": 0, "stopped_reason": INCOMPLETE, "note": NOTE}
        image, offsets = build_image(channels, attrs, rows_total, read["data"])
        write_atomic(path, [image], sync=sync)
        return cls(path, list(channels), offsets, rows_total, rows_kept, flush_rows, sync)

    def append(self, t: float, values) -> bool:
        """Add one row: time [s] and the channel values in ``names`` order (an array, or a tuple or
        list of arrays that follow one another); True if it was flushed."""
        if self.rows + self._fill >= self.rows_total:
            raise RecordingError(f"{self.path}: all {self.rows_total} rows are recorded")
        row = self._buffer[self._fill]
        row[0] = t
        if isinstance(values, (tuple, list)):
            start = 1
            for part in values:
                row[start:start + len(part)] = part
                start += len(part)
            if start != row.size:
                raise ValueError(f"{start - 1} values for {row.size - 1} channels")
        else:
            row[1:] = values
        self._fill += 1
        if self._fill == self.flush_rows:
            self.flush()
            return True
        return False

    def flush(self) -> None:
        """Write buffered rows to disk: the channels, ``fdatasync``, then their times.

        A row counts once its time is written, which follows its channels: readers after a kill
        see the rows of this flush; after a power loss, the disk holds the channels of this flush
        and the times of the previous one at least (this sync made them durable), so every row
        with a time has its values, and at most two flushes are missing.
        """
        if self._fill == 0:
            return
        start = 8 * self.rows
        for j, offset in enumerate(self._offsets, start=1):
            write_all(self._fd, self._buffer[: self._fill, j].astype("<f8").tobytes(), offset + start)
        if self.sync:
            os.fdatasync(self._fd)
        write_all(self._fd, self._buffer[: self._fill, 0].astype("<f8").tobytes(), self._time_offset + start)
        self.rows += self._fill
        self._fill = 0

    def close(self, completed: bool, stopped_reason: str, **attributes) -> None:
        """Flush, then write the file again with the recorded rows only and the final attributes.

        Raises
        ------
        RecordingError
            The final file could not be written (say, a full disk): the file on disk is then the
            one written during the run, readable, with every flushed row and ``completed = 0``.
        """
        try:
            self.flush()
        finally:
            os.close(self._fd)
        try:
            finalise(self.path, completed=completed, stopped_reason=stopped_reason, sync=self.sync, **attributes)
        except OSError as exc:
            reason = "disk full" if exc.errno == errno.ENOSPC else (exc.strerror or str(exc))
            raise RecordingError(
                f"could not finish {self.path} ({reason}): it stays as written during the run, "
                f"readable, with its first {self.rows} rows (completed = 0)") from exc
        logger.info("wrote %s (%d rows%s)", self.path, self.rows, "" if completed else ", incomplete")


def attribute_value(value):
    """An HDF5 attribute as a plain Python value (str, int, float)."""
    if isinstance(value, bytes):
        return value.decode("utf-8", "replace")
    if isinstance(value, np.ndarray) and value.size == 1:
        value = value.item()
    if isinstance(value, np.generic):
        return value.item()
    return value


def recorded_rows(time: np.ndarray) -> int:
    """Rows recorded in a results file: its times up to the first NaN."""
    missing = np.flatnonzero(~np.isfinite(time))
    return int(missing[0]) if missing.size else int(time.size)


def read_results(path: Path, rows: int | None = None) -> dict:
    """The channels, units and attributes of a results file and its recorded rows (at most ``rows``).

    Returns ``{"channels": {name: (unit, description)}, "attributes": {...}, "rows": int,
    "data": {name: array}, "length": int}`` (``length``: the file's ``time`` dimension).
    """
    import h5py

    with h5py.File(path, "r") as f:
        time = f[TIME][:]
        recorded = recorded_rows(time)
        keep = recorded if rows is None else min(rows, recorded)
        names = [n for n, obj in f.items() if isinstance(obj, h5py.Dataset) and n != TIME and obj.shape == time.shape]
        channels = {n: tuple(str(attribute_value(f[n].attrs.get(a, ""))) for a in _VARIABLE_ATTRS) for n in names}
        data = {n: f[n][:keep] for n in [TIME, *names]}
        attributes = {k: attribute_value(v) for k, v in f.attrs.items() if not k.startswith("_")}
    return {"channels": channels, "attributes": attributes, "rows": keep, "data": data, "length": int(time.size)}


def finalise(path: Path, completed: bool, stopped_reason: str, sync: bool = True, **attributes) -> int:
    """Write ``path`` again (atomically) with its recorded rows only and the final attributes.

    Returns the number of rows.
    """
    read = read_results(path)
    attrs = {k: v for k, v in read["attributes"].items() if k != "note"}
    attrs.update(attributes, completed=int(completed), stopped_reason=stopped_reason)
    image, _ = build_image(read["channels"], attrs, read["rows"], read["data"])
    write_atomic(path, [image], sync=sync)
    return read["rows"]


def is_live(path: Path) -> bool:
    """True for a file its run has not closed (still running, or killed): it has NaN rows or still
    the ``note`` a closed file drops."""
    import h5py

    with h5py.File(path, "r") as f:
        time = f[TIME][:]
        return recorded_rows(time) < time.size or "note" in f.attrs


def recover(path: Path) -> tuple[int, float]:
    """Turn the file of a killed run into a closed one (``completed = 0``, ``stopped_reason =
    "incomplete"``: why it stopped cannot be known). Returns (rows, last recorded time [s])."""
    rows = finalise(path, completed=False, stopped_reason=INCOMPLETE)
    import h5py

    with h5py.File(path, "r") as f:
        last = float(f[TIME][rows - 1]) if rows else float("nan")
    return rows, last

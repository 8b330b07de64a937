"""Shared fixtures: FMUs built once per test session into a temporary directory."""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))


@pytest.fixture(scope="session", autouse=True)
def _library_temp_files_below_basetemp(tmp_path_factory):
    """Libraries' temporary files (fmpy's FMU extractions, left behind when a simulation fails)
    go below pytest's base temporary directory, which pytest prunes, not into /tmp."""
    previous = tempfile.tempdir
    tempfile.tempdir = str(tmp_path_factory.mktemp("tmp"))
    yield
    tempfile.tempdir = previous


@pytest.fixture(scope="session")
def fmu_dir(tmp_path_factory) -> Path:
    """Directory holding the FMUs built for this session."""
    return tmp_path_factory.mktemp("fmus")


@pytest.fixture(scope="session")
def build_fmu(fmu_dir):
    """``build_fmu(name)`` builds (once per session) and returns the path of ``<name>.fmu``."""
    import build_fmus

    built: dict[str, Path] = {}

    def _build(name: str) -> Path:
        if name not in built:
            module, _ = build_fmus.FMUS[name]
            if not build_fmus._exists(module):
                pytest.skip(f"the {name} FMU adapter does not exist yet")
            built[name] = build_fmus.build(name, fmu_dir / f"{name}.fmu")
        return built[name]

    return _build


class LogCapture:
    """An fmpy logger callback that keeps (status, message) pairs."""

    def __init__(self) -> None:
        self.messages: list[tuple[int, str]] = []

    def __call__(self, component, instance_name, status, category, message) -> None:
        self.messages.append((int(status), message.decode("utf-8", "replace")))

    def text(self, min_status: int = 0) -> str:
        return "\n".join(m for s, m in self.messages if s >= min_status)


@pytest.fixture
def fmi_log() -> LogCapture:
    return LogCapture()

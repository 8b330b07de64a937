"""Connections between FMU variables, held as data, derived from the FMUs' model descriptions.

A :class:`Connection` says which output of which FMU instance feeds which input of which other.
:func:`connections_of` derives them from the built FMUs by the one name rule the OSP/SSP writer
uses (:func:`fmus.common.fmi.system_files.system_connections`: each input is fed by the output of
the same name), so any system of the registry (``fmus/registry.py``) connects itself; the master
groups them per (source, target) pair, reads each source's outputs with one fmi2GetReal after its
step and sets each target's inputs with one fmi2SetReal before its step (``orchestrator.master``).
"""

from __future__ import annotations

from collections import defaultdict
from dataclasses import dataclass
from pathlib import Path

from fmus import registry
from fmus.common.fmi.system_files import Interface, system_connections

#: Instance names by role (fmus/registry.py): the FMU that makes the sea, the floating body, the mooring.
WAVES = registry.with_role("waves")
HULL = registry.with_role("body")
MOORING = registry.with_role("mooring")


@dataclass(frozen=True)
class Connection:
    """``source.output`` feeds ``target.input`` (both Real)."""

    source: str
    output: str
    target: str
    input: str

    def __str__(self) -> str:
        return f"{self.source}.{self.output} -> {self.target}.{self.input}"


def connections_of(fmus: dict[str, Path]) -> list[Connection]:
    """The connections of the FMUs ``{instance: .fmu path}``, from their model descriptions.

    Raises ValueError if an input could be fed by two instances.
    """
    interfaces = {name: Interface.read(Path(path)) for name, path in fmus.items()}
    return [Connection(*link) for link in system_connections(interfaces)]


def grouped(connections: list[Connection]) -> dict[tuple[str, str], tuple[list[str], list[str]]]:
    """``{(source, target): ([outputs], [inputs])}`` in connection order."""
    groups: dict[tuple[str, str], tuple[list[str], list[str]]] = defaultdict(lambda: ([], []))
    for c in connections:
        outs, ins = groups[c.source, c.target]
        outs.append(c.output)
        ins.append(c.input)
    return dict(groups)


def check(connections: list[Connection]) -> None:
    """Raise ValueError if an input is fed twice."""
    seen: dict[tuple[str, str], Connection] = {}
    for c in connections:
        key = (c.target, c.input)
        if key in seen:
            raise ValueError(f"{c.target}.{c.input} is fed twice: {seen[key]} and {c}")
        seen[key] = c

"""Typed description of a co-simulation system: FMU components, their parameters and connections.

The description is what the SSP writer serialises and what the engine adapters
read back (through the SSP file), so it is the one place a system is defined.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

#: A parameter value as FMI types it: Real (float), Integer (int) or Boolean (bool).
ParameterValue = float | int | bool


@dataclass(frozen=True)
class Component:
    """One FMU instance in a system.

    Attributes
    ----------
    name : str
        Instance name, unique in the system (also the prefix of its variables).
    fmu : pathlib.Path
        The FMU file.
    parameters : dict
        Start values to apply before initialisation, by variable name.
    """

    name: str
    fmu: Path
    parameters: dict[str, ParameterValue] = field(default_factory=dict)


@dataclass(frozen=True)
class Connection:
    """A signal from one component's output to another component's input.

    Attributes
    ----------
    source, source_variable : str
        Component and variable the value is read from.
    target, target_variable : str
        Component and variable the value is written to.
    """

    source: str
    source_variable: str
    target: str
    target_variable: str


@dataclass(frozen=True)
class System:
    """Components and connections of one co-simulation.

    Attributes
    ----------
    name : str
        System name (also the SSP package's name).
    components : tuple of Component
        The FMU instances.
    connections : tuple of Connection
        Output-to-input connections.
    """

    name: str
    components: tuple[Component, ...]
    connections: tuple[Connection, ...] = ()

    def __post_init__(self) -> None:
        names = [c.name for c in self.components]
        if len(set(names)) != len(names):
            raise ValueError(f"component names must be unique, got {names}")
        for c in self.connections:
            for end in (c.source, c.target):
                if end not in names:
                    raise ValueError(f"connection {c} names component {end!r}, which is not one of {names}")

    def component(self, name: str) -> Component:
        """The component called ``name``."""
        for c in self.components:
            if c.name == name:
                return c
        raise KeyError(f"no component {name!r} in system {self.name!r}")

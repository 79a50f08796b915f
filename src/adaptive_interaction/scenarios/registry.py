"""The scenario registry: ``register`` a factory under a name, ``get`` it back."""

from __future__ import annotations

from collections.abc import Callable

from ..errors import ScenarioNotFound
from ..simulation import Scenario

#: What the registry holds per name: a function that builds the :class:`Scenario`.
ScenarioFactory = Callable[[], Scenario]

_REGISTRY: dict[str, tuple[ScenarioFactory, str]] = {}


def register(name: str, description: str) -> Callable[[ScenarioFactory], ScenarioFactory]:
    """Decorator registering a scenario factory under ``name``."""

    def decorator(factory: ScenarioFactory) -> ScenarioFactory:
        _REGISTRY[name] = (factory, description)
        return factory

    return decorator


def names() -> tuple[str, ...]:
    """Registered scenario names, in registration order."""
    return tuple(_REGISTRY)


def describe() -> dict[str, str]:
    """Registered scenario names with their one-line descriptions."""
    return {name: description for name, (_, description) in _REGISTRY.items()}


def description(name: str) -> str:
    """The one-line description ``name`` was registered with."""
    return _REGISTRY[name][1]


def get(name: str) -> Scenario:
    """Build the scenario registered as ``name``.

    Raises:
        ScenarioNotFound: ``name`` is not registered (the message lists the names).
    """
    if not isinstance(name, str) or name not in _REGISTRY:
        raise ScenarioNotFound(str(name), names())
    return _REGISTRY[name][0]()

"""The table of controller kinds: each kind declares itself once, beside its code, as a :class:`Kind`.

A kind registers its :class:`Kind` under the entry-point group :data:`GROUP` (name: the kind's
name; value: the object), the shipped ones in this package's setup.py and a plugin in its own
(docs/controllers.md). Every list of kinds in the stack is read from :func:`installed`: the
factory and the scenario check (:mod:`auv_rnf_controller.factory`,
:mod:`auv_rnf_controller.settings`), the parts a controller reads and its default preview (the
graph reads them through the same group, :func:`auv_graph.scenario.kind_needs`), the suite, the
studies, the vehicle check, the report and its figures.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from functools import cache
from typing import Any

from auv_graph.schema import Section
from auv_rnf_controller.base import Controller
from auv_vehicles.params import VehicleParams

GROUP = "auv_rnf_controller.kinds"
"""The entry-point group every controller kind registers under."""
ROLES = ("open-loop", "paper", "baseline", "subject", "bound")
"""What a kind is in the paper's comparison: the fins held still (``open-loop``), the paper's own
baseline (``paper``), a designed baseline, the controller under study (``subject``: the ratio
tables divide by the others) and the best achievable (``bound``: the distance table divides by it)."""

Builder = Callable[[dict, str, VehicleParams, VehicleParams, float, float], Controller]
"""``build(spec, channel, params, design_params, dt, plant_dt)``: the controller of a checked
``controller`` section; ``params`` the true plant, ``design_params`` the model a design assumes."""


@dataclass(frozen=True)
class Design:
    """A design a kind reads from a vehicle's folder (``designs/``) and the command that makes it.

    ``command`` is a template with ``{vehicle}`` and ``{channels}`` (``{variants}`` for a design
    that ``joins`` others of the same ``step`` in one ``auv tune --variants a,b`` command);
    ``step`` orders the commands (a design tuned inside another's loop comes after it).
    ``present(params, loop)`` says whether the vehicle has it for a loop; without it, the design
    is missing on the channels where its kind does not build.
    """

    name: str
    loops: tuple[str, ...]
    command: str
    step: int
    present: Callable[[VehicleParams, str], bool] | None = None
    joins: bool = False


@dataclass(frozen=True)
class Kind:
    """One controller kind: everything the stack knows of it.

    ``schema``: the ``controller`` section's keys besides ``kind`` (the one config mechanism,
    :mod:`auv_graph.schema`). ``parts``: the measurement parts it reads beyond its channel's
    (:data:`auv_graph.contract.PART_TOPICS`). ``preview``: the reference preview it needs from a
    section, in control steps (None: the graph's default). ``order``: its place in tables and
    figures; ``title`` its label there. ``suite``: in the default ``auv run-suite``;
    ``per_vehicle``: designed for each vehicle (flown by the vehicle check and studies);
    ``cost``: CPU per run over a plain one (the suite starts the costliest first); ``panel``: a
    panel of the paper's comparison picture; ``claim``: what the paper says of it (the report's
    verdicts); ``live_note``: why it has no live settings; ``status_log``: the plant records its
    ``controller/status`` series in the run.
    """

    name: str
    title: str
    build: Builder
    schema: Section = Section()
    parts: tuple[str, ...] = ()
    preview: Callable[[Mapping], int] | None = None
    designs: tuple[Design, ...] = ()
    order: float = 100.0
    role: str = "baseline"
    suite: bool = False
    per_vehicle: bool = False
    cost: float = 1.0
    panel: bool = False
    claim: str = ""
    live_note: str = ""
    status_log: bool = False

    def __post_init__(self) -> None:
        if self.role not in ROLES:
            raise ValueError(f"kind '{self.name}': role '{self.role}' is not one of {', '.join(ROLES)}")


@cache
def installed() -> dict[str, Kind]:
    """Every registered kind by name, in ``order`` (then name)."""
    from importlib.metadata import entry_points

    found = {}
    for ep in entry_points(group=GROUP):
        kind = ep.load()
        if not isinstance(kind, Kind) or kind.name != ep.name:
            raise TypeError(f"entry point {GROUP}:{ep.name} ({ep.value}) is not the Kind named '{ep.name}'")
        found[kind.name] = kind
    return dict(sorted(found.items(), key=lambda nk: (nk[1].order, nk[0])))


def names() -> tuple[str, ...]:
    """The installed kinds' names in table order."""
    return tuple(installed())


def kind(name: str) -> Kind:
    """The installed kind ``name``; a ValueError naming the installed ones if there is none."""
    found = installed().get(name)
    if found is None:
        raise ValueError(f"controller.kind: '{name}' is not one of {', '.join(names())}")
    return found


def select(**where: Any) -> tuple[str, ...]:
    """The names of the kinds whose fields equal ``where`` (e.g. ``select(suite=True)``), in ``order``
    (the order suites run them in)."""
    return tuple(n for n, k in installed().items() if all(getattr(k, f) == v for f, v in where.items()))


def with_role(role: str) -> str:
    """The name of the one kind of a role that is not ``baseline`` (``open-loop``, ``paper``, ``subject``, ``bound``)."""
    found = select(role=role)
    if len(found) != 1:
        raise LookupError(f"{len(found)} installed kinds have role '{role}' ({', '.join(found)}); one must")
    return found[0]


def table_order() -> tuple[str, ...]:
    """The kinds in tables and figures: in ``order``, the ``bound`` last (the best achievable closes a row)."""
    return tuple(sorted(installed(), key=lambda n: (installed()[n].role == "bound", installed()[n].order, n)))


def title(name: str) -> str:
    """A kind's label in figures (its name where it is not installed)."""
    k = installed().get(name)
    return k.title if k is not None else name

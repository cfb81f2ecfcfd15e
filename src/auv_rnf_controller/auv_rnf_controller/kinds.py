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

from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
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


TUNE = "auv tune --vehicle {vehicle} --variants {variants} --channels {channels}"
"""The command that makes the designs ``auv tune`` makes (``{variants}``: their names, joined)."""


@dataclass(frozen=True)
class Tuning:
    """How ``auv tune`` makes a design (:mod:`auv_experiments.tuning` runs it), into the vehicle's
    ``designs/tuned_gains.yaml`` under ``gains.<store>.<key>`` (``store``: its kind's).

    ``method`` names the procedure (:data:`auv_experiments.tuning.METHODS`): ``pid-search``
    (Nelder–Mead on the one tuning objective over the PID gains ``params``, from the model's
    loop-shaping PID, the linear loop's peak sensitivity bounded), ``search`` (the same over the
    parameters of a hand ``start``, no model), ``loop-shaped-pd`` (the model's PD by loop shaping,
    no simulation) or ``feedforward-rate`` (the depth cascade's feedforward rate limit from the
    vehicle's capacity). ``keys``: per channel of ``--channels``, the keys it makes, in order; a
    key made after another of the same channel is tuned with that one fixed (the depth
    cascade's outer PID around its inner pitch PID), and a key that is a channel is scored on
    that channel's runs. ``spec(gains, channel)``: the controller section that flies a candidate
    ``gains`` (``{key: settings}``) on ``channel``. ``fixed``: settings every candidate carries
    besides the tuned ones. ``soften``: the weights of a hand start divided by √10 per try
    while a tuning run of it diverges (a search that starts among diverged runs sees a flat
    objective). ``doc``: what it is, for ``auv tune --help``.
    """

    method: str
    keys: Mapping[str, tuple[str, ...]] = field(hash=False)
    spec: Callable[[dict, str], dict] | None = None
    params: tuple[str, ...] = ()
    start: Mapping[str, Mapping[str, float]] = field(default_factory=dict, hash=False)
    fixed: Mapping[str, Any] = field(default_factory=dict, hash=False)
    soften: tuple[str, ...] = ()
    doc: str = ""

    def channel_of(self, key: str) -> str | None:
        """The first channel whose tuning makes ``key``."""
        return next((ch for ch, keys in self.keys.items() if key in keys), None)


def per_channel(channels: Iterable[str], **keys: tuple[str, ...]) -> dict[str, tuple[str, ...]]:
    """A :attr:`Tuning.keys`: each channel's own key, or the keys given for it by name."""
    return {ch: (ch,) for ch in channels} | keys


@dataclass(frozen=True)
class Design:
    """A design a kind reads from a vehicle's folder (``designs/``) and the command that makes it.

    ``command`` is a template with ``{vehicle}``, ``{channels}`` and ``{variants}`` (the names of
    the designs it makes: a design that ``joins`` others of the same ``step`` is made with them in
    one ``auv tune --variants a,b`` command); ``step`` orders the commands (a design tuned inside
    another's loop comes after it). ``present(params, loop)`` says whether the vehicle has it for
    a loop; without it, the design is missing on the channels where its kind does not build.
    ``tune``: how ``auv tune`` makes it; then ``name`` is its ``auv tune --variants`` name, and
    designs of several kinds may share one (each made into its own kind's ``store``).
    """

    name: str
    loops: tuple[str, ...]
    command: str
    step: int
    present: Callable[[VehicleParams, str], bool] | None = None
    joins: bool = False
    tune: Tuning | None = None


@dataclass(frozen=True)
class Kind:
    """One controller kind: everything the stack knows of it.

    ``schema``: the ``controller`` section's keys besides ``kind`` (the one config mechanism,
    :mod:`auv_graph.schema`). ``parts``: the measurement parts it reads beyond its channel's
    (:data:`auv_graph.contract.PART_TOPICS`), or a function of its section that says them (the
    LQI reads the true state only when told to). ``preview``: the reference preview it needs from a
    section, in control steps (None: the graph's default). ``order``: its place in tables and
    figures; ``title`` its label there. ``suite``: in the default ``auv run-suite``;
    ``per_vehicle``: designed for each vehicle (flown by the vehicle check and studies);
    ``cost``: CPU per run over a plain one (the suite starts the costliest first); ``panel``: a
    panel of the paper's comparison picture; ``claim``: what the paper says of it (the report's
    verdicts); ``live_note``: why it has no live settings; ``status_log``: the plant records its
    ``controller/status`` series in the run; ``store``: where its designs are in a vehicle's
    ``designs/tuned_gains.yaml`` (``gains.<store>.<key>``).
    """

    name: str
    title: str
    build: Builder
    schema: Section = Section()
    parts: tuple[str, ...] | Callable[[Mapping], tuple[str, ...]] = ()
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
    store: str = ""

    def __post_init__(self) -> None:
        if self.role not in ROLES:
            raise ValueError(f"kind '{self.name}': role '{self.role}' is not one of {', '.join(ROLES)}")
        if any(d.tune is not None for d in self.designs) and not self.store:
            raise ValueError(f"kind '{self.name}': designs made by `auv tune` need the kind's store")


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


def tuned_designs() -> tuple[tuple[Kind, Design], ...]:
    """Every design ``auv tune`` makes, with its kind: by ``step`` (the order to make them in), then
    in table order."""
    found = [(k, d) for k in installed().values() for d in k.designs if d.tune is not None]
    return tuple(sorted(found, key=lambda kd: kd[1].step))


def tune_variants(joined: bool = False) -> tuple[str, ...]:
    """The ``auv tune --variants`` names, in the order to make them; ``joined``: only the designs
    made together in one command (``auv tune``'s default)."""
    return tuple(dict.fromkeys(d.name for _, d in tuned_designs() if d.joins or not joined))


def maker(store: str, key: str) -> tuple[Design, str] | None:
    """The design that makes ``gains.<store>.<key>`` and the channel to make it on; None if no
    installed kind's does."""
    for k, d in tuned_designs():
        channel = d.tune.channel_of(key) if k.store == store else None
        if channel is not None:
            return d, channel
    return None

"""One identification: the servo, then each plane's excitation check, fit, held-out fit and cross-check."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field, replace

from auv_vehicles.identification.blackbox import CrossCheck, cross_check
from auv_vehicles.identification.data import IdentificationError, Record, split_held_out
from auv_vehicles.identification.excitation import check_excitation
from auv_vehicles.identification.fit import PlaneFit, Problem, fit_plane, plane_data
from auv_vehicles.identification.servo import ServoFit, fit_time_constant, record_fins
from auv_vehicles.identification.structure import PLANES
from auv_vehicles.identification.validation import HeldOut, held_out
from auv_vehicles.params import VehicleParams

SUBSTEPS = 5
"""Substeps per control period on which the fin angle is simulated (0.01 s at 20 Hz)."""


@dataclass
class Identification:
    """What ``auv identify`` found: the servo fit (None without measured fins), per plane the fit,
    its held-out fit and its N4SID cross-check, and the records used for each."""

    prior: VehicleParams
    fitted_on: list[str]
    held_out_on: str
    servo: ServoFit | None = None
    planes: dict[str, PlaneFit] = field(default_factory=dict)
    held_out: dict[str, HeldOut] = field(default_factory=dict)
    cross_checks: dict[str, CrossCheck] = field(default_factory=dict)


def identify(records: list[Record], prior: VehicleParams, planes: tuple[str, ...] = ("steering", "dive"),
             progress: Callable[[str], None] = lambda _msg: None) -> Identification:
    """Identify ``planes`` of ``prior`` from ``records`` (IdentificationError, one line, on bad data)."""
    if not records:
        raise IdentificationError("no records to identify")
    dts = {round(r.dt, 9) for r in records}
    if len(dts) > 1:
        raise IdentificationError(f"the records have different control periods ({sorted(dts)} s)")
    fit_on, test = split_held_out(records)
    out = Identification(prior, [r.name for r in fit_on], test.name)
    limits = prior.fins
    if all(r.fins is not None for r in records):
        progress("fitting the fin servo's time constant")
        out.servo = fit_time_constant(fit_on, limits, SUBSTEPS)
        limits = replace(limits, time_constant=out.servo.tau)
    fins = {r.name: record_fins(r, limits, limits.time_constant, SUBSTEPS) for r in [*fit_on, test]}
    for name in planes:
        plane = PLANES[name]
        data = [plane_data(plane, r, fins[r.name]) for r in fit_on]
        progress(f"{name}: checking the excitation")
        theta0 = check_excitation(Problem(plane, plane.prior(prior), data, SUBSTEPS))
        progress(f"{name}: fitting {', '.join(plane.free)}")
        fit = fit_plane(plane, plane.prior(prior), data, SUBSTEPS, theta0)
        out.planes[name] = fit
        out.held_out[name] = held_out(fit, plane_data(plane, test, fins[test.name]))
        progress(f"{name}: N4SID cross-check")
        out.cross_checks[name] = cross_check(fit, data)
    return out

"""One identification: the servo, then each plane's excitation check, fit, held-out fit and cross-check."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field, replace

from auv_vehicles.identification.blackbox import CrossCheck, cross_check
from auv_vehicles.identification.data import IdentificationError, Record, split_held_out
from auv_vehicles.identification.excitation import check_excitation
from auv_vehicles.identification.fit import PlaneFit, Problem, fit_noise, fit_plane, plane_data
from auv_vehicles.identification.servo import ServoFit, fit_time_constant, record_fins
from auv_vehicles.identification.structure import PLANES
from auv_vehicles.identification.validation import HeldOut, held_out
from auv_vehicles.params import VehicleParams

SUBSTEPS = 5
"""Substeps per control period on which the fin angle is simulated (0.01 s at 20 Hz)."""


@dataclass
class Identification:
    """What ``auv identify`` found: the servo fit (None without measured fins), per plane the fit,
    its held-out fit and its N4SID cross-check, and the records used for each (``disturbance_from``:
    the records the noise model was refitted on, empty if none)."""

    prior: VehicleParams
    fitted_on: list[str]
    held_out_on: str
    servo: ServoFit | None = None
    planes: dict[str, PlaneFit] = field(default_factory=dict)
    held_out: dict[str, HeldOut] = field(default_factory=dict)
    cross_checks: dict[str, CrossCheck] = field(default_factory=dict)
    disturbance_from: list[str] = field(default_factory=list)


def identify(records: list[Record], prior: VehicleParams, planes: tuple[str, ...] = ("steering", "dive"),
             progress: Callable[[str], None] = lambda _msg: None,
             disturbance_records: list[Record] | None = None) -> Identification:
    """Identify ``planes`` of ``prior`` from ``records`` (IdentificationError, one line, on bad data).

    With ``disturbance_records`` each plane's noise model (the predictor's disturbance and noise
    parameters) is refitted on them, its coefficients held (:func:`fit.fit_noise`): coefficients
    from straight runs, the disturbance from the manoeuvres the predictor is to follow."""
    if not records:
        raise IdentificationError("no records to identify")
    extra = list(disturbance_records or [])
    dts = {round(r.dt, 9) for r in [*records, *extra]}
    if len(dts) > 1:
        raise IdentificationError(f"the records have different control periods ({sorted(dts)} s)")
    fit_on, test = split_held_out(records)
    out = Identification(prior, [r.name for r in fit_on], test.name, disturbance_from=[r.name for r in extra])
    limits = prior.fins
    if all(r.fins is not None for r in records):
        progress("fitting the fin servo's time constant")
        out.servo = fit_time_constant(fit_on, limits, SUBSTEPS)
        limits = replace(limits, time_constant=out.servo.tau)
    fins = {id(r): record_fins(r, limits, limits.time_constant, SUBSTEPS) for r in [*fit_on, test, *extra]}
    for name in planes:
        plane = PLANES[name]
        data = [plane_data(plane, r, fins[id(r)]) for r in fit_on]
        progress(f"{name}: checking the excitation")
        theta0 = check_excitation(Problem(plane, plane.prior(prior), data, SUBSTEPS))
        progress(f"{name}: fitting {', '.join(plane.free)}")
        fit = fit_plane(plane, plane.prior(prior), data, SUBSTEPS, theta0)
        if extra:
            progress(f"{name}: refitting the noise model on {', '.join(out.disturbance_from)}")
            fit = fit_noise(fit, [plane_data(plane, r, fins[id(r)]) for r in extra])
        out.planes[name] = fit
        out.held_out[name] = held_out(fit, plane_data(plane, test, fins[id(test)]))
        progress(f"{name}: N4SID cross-check")
        out.cross_checks[name] = cross_check(fit, data)
    return out

"""auv identify's steering plane on the nonlinear 6-DOF plant (remus100-6dof) predicts held-out
heading zigzags: fitted on a ±20° closed-loop random heading and a 20°/20° zigzag of seed 3
(identification_flights.turning_flights), it predicts the heading 1 s ahead of a 20°/20° and a
10°/10° zigzag of seed 1 (not used in the fit) to at least 80 %, with at most half the
normalised error (100 − fit) of persistence's (docs/identification.md, "The 6-DOF plant").

It can fail: fitted on seed 3's calm ±10° random heading alone (the run of test_identify_sixdof),
the same held-out zigzags give 80.1 % against persistence's 81.9 % (20°/20°) and 98.0 % against
97.5 % (10°/10°); on seed 1's, 78.8 % against 81.9 % (the 20°/20° of seed 1 is then not held out).

What it does not check: the coefficients. The zigzag's turns are flown at a fraction of u0, and
the fit is the turn's effective linear model (N_δ ≈ −4 N·m/rad, against the u0 table's −13.8;
a yaw-stable hull, N_v ≈ +7 N·s against −36), not the linearisation at u0."""

from __future__ import annotations

from dataclasses import replace

import pytest

from auv_experiments.identification_flights import heading_excitation, heading_zigzag, turning_flights
from auv_vehicles.identification.fit import plane_data
from auv_vehicles.identification.run import SUBSTEPS, identify
from auv_vehicles.identification.servo import record_fins
from auv_vehicles.identification.structure import STEERING
from auv_vehicles.identification.validation import held_out
from auv_vehicles.params import load_params

pytestmark = [pytest.mark.timeout(900), pytest.mark.slow]

FIT_SEED, HELD_SEED = 3, 1
N_DELTA_U0 = -6.15 * 1.5**2
"""remus100-6dof's N_uudr u0² [N·m/rad] (docs/physics.md)."""
ERROR_RATIO = 0.5
"""Largest ratio of the model's normalised prediction error (100 − fit) to persistence's: "clearly
above persistence" (a fit near 100 % leaves no room for a margin in points)."""


@pytest.fixture(scope="module")
def steering(sixdof_vehicle):
    """Fitted on seed 3's runs; identify holds out the last record, seed 1's 20°/20° zigzag."""
    held = heading_zigzag(sixdof_vehicle, 20.0, 20.0, seed=HELD_SEED)
    return identify([*turning_flights(sixdof_vehicle, FIT_SEED), held], load_params("remus100"), ("steering",))


@pytest.fixture(scope="module")
def straight(sixdof_vehicle):
    """The coefficients from seed 3's calm ±10° random heading, the noise model refitted on seed 3's
    turning runs (identify's ``disturbance_records``); held out as above."""
    held = heading_zigzag(sixdof_vehicle, 20.0, 20.0, seed=HELD_SEED)
    return identify([heading_excitation(sixdof_vehicle, seed=FIT_SEED), held], load_params("remus100"), ("steering",),
                    disturbance_records=turning_flights(sixdof_vehicle, FIT_SEED))


def _ok(fit: float, persistence: float) -> bool:
    return fit >= 80.0 and 100.0 - fit <= ERROR_RATIO * (100.0 - persistence)


def test_the_held_out_20_20_zigzag_is_predicted_above_persistence(steering):
    held = steering.held_out["steering"]
    assert held.record == "zigzag20-20-s1"
    assert steering.fitted_on == ["heading-random-s3", "zigzag20-20-s3"]
    assert _ok(held.fit["yaw"], held.persistence["yaw"]), held


def _held_out_10_10(ident, sixdof_vehicle):
    rec = heading_zigzag(sixdof_vehicle, 10.0, 10.0, seed=HELD_SEED)
    limits = ident.prior.fins
    if ident.servo is not None:   # the fins as identify simulates them: the fitted servo lag
        limits = replace(limits, time_constant=ident.servo.tau)
    return held_out(ident.planes["steering"],
                    plane_data(STEERING, rec, record_fins(rec, limits, limits.time_constant, SUBSTEPS)))


def test_the_held_out_10_10_zigzag_is_predicted_above_persistence(steering, sixdof_vehicle):
    held = _held_out_10_10(steering, sixdof_vehicle)
    assert _ok(held.fit["yaw"], held.persistence["yaw"]), held


def test_straight_coefficients_with_the_turns_noise_model_predict_both_zigzags(straight, sixdof_vehicle):
    assert straight.disturbance_from == ["heading-random-s3", "zigzag20-20-s3"]
    for held in (straight.held_out["steering"], _held_out_10_10(straight, sixdof_vehicle)):
        assert _ok(held.fit["yaw"], held.persistence["yaw"]), held


def test_straight_coefficients_hold_the_u0_fin_moment(straight):
    """N_δ as test_identify_sixdof requires: the 6-DOF table's N_uudr u0² inside its interval."""
    fit = straight.planes["steering"]
    assert abs(fit.values["N_delta"] - N_DELTA_U0) <= fit.ci95("N_delta"), (fit.values, fit.std)

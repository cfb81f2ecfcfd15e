"""auv identify on the nonlinear 6-DOF plant (remus100-6dof), the prior remus100's linear set:
each plane from a closed-loop random reference on it (the other plane held), held out on
another seed of the same run; the dive plane with heave (``dive-heave``). The runs are flown in
the suite's currents and sensor noise without its moments (identification_flights.CALM).
Not here: a held-out heading zigzag. The hull cannot check a 10°/10° zigzag, and a 20°/20° one
turns 526° at a fraction of u0, where the model fitted on these runs predicts the heading 1 s
ahead to 78.8 % against persistence's 81.9 %; fitted with a zigzag among its runs it predicts
held-out zigzags (tests/test_identify_zigzag.py; docs/identification.md, "The 6-DOF plant").

Checked against what the fit does not compute: each held-out output's 1 s-ahead fit (against the
run's own measurements) at least 80 % and above persistence, and the identified coefficients
against the 6-DOF table's products at u0 (Prestero's M_uw u0 = 36 N·s, M_uq u0 = −3 N·m·s,
M_uuds u0² = −13.8375 N·m/rad, z_G = 0.0196 m; N_uudr u0² = −13.8375 N·m/rad), each inside its
reported 95 % interval; and the three-state dive plane's M_q, which takes the Munk moment's
destabilising share, positive (the reason for the heave state)."""

from __future__ import annotations

import pytest

from auv_experiments.identification_flights import heading_excitation, pitch_excitation
from auv_vehicles.identification.run import identify
from auv_vehicles.params import load_params

pytestmark = [pytest.mark.timeout(600), pytest.mark.slow]

U0 = 1.5
TABLE = {"M_w": 24.0 * U0, "M_q": -2.0 * U0, "M_delta": -6.15 * U0**2, "z_G": 0.0196, "N_delta": -6.15 * U0**2}
"""remus100-6dof's nonlinear table (docs/physics.md) at u0: the linearisation the fit should find."""


@pytest.fixture(scope="module")
def steering(sixdof_vehicle):
    return identify([heading_excitation(sixdof_vehicle, seed=1), heading_excitation(sixdof_vehicle, seed=2)],
                    load_params("remus100"), ("steering",))


@pytest.fixture(scope="module")
def dive_runs(sixdof_vehicle):
    return [pitch_excitation(sixdof_vehicle, seed=1), pitch_excitation(sixdof_vehicle, seed=2)]


@pytest.fixture(scope="module")
def dive(dive_runs):
    return identify(dive_runs, load_params("remus100"), ("dive-heave",))


def test_the_held_out_heading_run_is_predicted_to_80_percent(steering):
    held = steering.held_out["steering"]
    assert held.record == "heading-random-s2"
    assert held.fit["yaw"] >= 80.0 and held.fit["yaw"] > held.persistence["yaw"], held


def test_the_held_out_pitch_run_is_predicted_to_80_percent_with_heave(dive):
    held = dive.held_out["dive-heave"]
    for out in ("pitch", "depth"):
        assert held.fit[out] >= 80.0 and held.fit[out] > held.persistence[out], (out, held)


def test_the_6dof_tables_linearisation_lies_within_the_intervals(steering, dive):
    fits = {**dive.planes["dive-heave"].values, "N_delta": steering.planes["steering"].values["N_delta"]}
    cis = {k: dive.planes["dive-heave"].ci95(k) for k in ("M_w", "M_q", "M_delta", "z_G")}
    cis["N_delta"] = steering.planes["steering"].ci95("N_delta")
    outside = {k: (fits[k], cis[k], v) for k, v in TABLE.items() if not abs(fits[k] - v) <= cis[k]}
    assert not outside, f"identified, ±95 %, table: {outside}"


def test_without_heave_the_dive_plane_fits_negative_pitch_damping(dive_runs):
    """The three-state plane on the same runs: M_q > 0 (the table's is −3 N·m·s)."""
    fit = identify(dive_runs, load_params("remus100"), ("dive",)).planes["dive"]
    assert fit.values["M_q"] - fit.ci95("M_q") > 0.0, (fit.values["M_q"], fit.ci95("M_q"))

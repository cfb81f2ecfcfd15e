"""The identification's fit of a whole plane, and a plane's view of a record, on data whose truth is
known (the simulation of ``test_identify_synthetic.py``: python-control's discretisation of the plane
with a Gauss–Markov disturbance, white measurement noise added). The references are the coefficients
and the noise the data was made with and python-control's Kalman filter (``dlqe``) of them. Its own
file so that ``tools/mutation.py --recheck`` runs ``fit_plane``'s mutants against these tests alone."""

from __future__ import annotations

import math

import control
import numpy as np
import pytest
from scipy import stats
from test_identify_synthetic import DT, N, scaled, simulate

from auv_vehicles.identification.data import Record
from auv_vehicles.identification.fit import BURN_IN, PlaneData, fit_noise, fit_plane, plane_data
from auv_vehicles.identification.structure import DIVE, STEERING
from auv_vehicles.models import dive_model
from auv_vehicles.params import load_params

TRUE_DIVE = {"M_q": 1.2, "M_delta": 0.85}
"""The dive plane simulated for the fit: the paper set with these scaled (the prior is the paper set)."""


def test_the_fit_finds_the_simulated_dive_plane_within_its_intervals_and_the_filters_innovations():
    """20 s of the dive plane in open loop (stern steps of ±5°, a pitch moment of 0.5 N m std, 1e-4 rad
    and 1e-3 m of measurement noise): the true coefficients inside the fit's 95 % intervals, the prior
    of the two scaled ones outside them, z_G (not scaled) on its value; the innovations' std per
    output that of python-control's Kalman filter (dlqe) of the true model and noise, within 10 %."""
    p = load_params("paper")
    truth = dive_model(scaled(p, TRUE_DIVE))
    fins, y, _, (Ad, _, C, w_std) = simulate(truth, 0, 10.0, 0.5, np.zeros(3), [1, 2], [1e-4, 1e-3], 20.0, 2,
                                             dither=math.radians(5.0))
    data = PlaneData("dive", fins[:, None], y, DT)   # the fin held over each period: one substep is exact
    fit = fit_plane(DIVE, p, [data], 1)
    for k in DIVE.free:
        true = p[k] * TRUE_DIVE.get(k, 1.0)
        assert abs(fit.values[k] - true) <= fit.ci95(k), (k, fit.values[k], fit.ci95(k), true)
        assert fit.ci95(k) < 0.1 * abs(true), k
        assert fit.ci95(k) == pytest.approx(stats.norm.ppf(0.975) * fit.std[k], rel=1e-12)
        assert fit.prior[k] == p[k] and fit.params[k] == pytest.approx(fit.values[k], rel=1e-15)
    for k in TRUE_DIVE:
        assert abs(fit.values[k] - p[k]) > fit.ci95(k), k
    assert fit.params["I_y"] == p["I_y"]
    assert fit.samples == 2 * (data.y.shape[0] - round(BURN_IN / DT))
    G = np.zeros((Ad.shape[0], 1))
    G[-1, 0] = 1.0
    R = np.diag([1e-8, 1e-6])
    _, P, _ = control.dlqe(Ad, G, C, np.array([[w_std ** 2]]), R)
    np.testing.assert_allclose(fit.residual_std, np.sqrt(np.diag(C @ P @ C.T + R)), rtol=0.1)
    corr = fit.correlation
    assert corr.shape == (3, 3)
    np.testing.assert_allclose(np.diag(corr), 1.0, rtol=1e-12)
    np.testing.assert_allclose(corr, corr.T, rtol=1e-12)
    assert np.all(np.abs(corr) <= 1.0 + 1e-12)
    assert fit.cov.shape == (8, 8) and fit.theta.size == 8


def test_a_planes_view_of_a_record_is_its_outputs_its_fin_and_its_channels_reference():
    """Steering reads the yaw, the rudder (fin 0) and the heading reference; the dive plane the pitch
    and the depth, the stern planes (fin 1) and the depth reference; no reference recorded, none."""
    n = 100
    rng = np.random.default_rng(13)
    yaw, pitch, depth = rng.normal(0, 1, (3, n))
    ref, fins = rng.normal(0, 1, (n, 2)), rng.normal(0, 1, (2, n, N))
    rec = Record("r", DT, np.zeros((n, 2)), yaw, pitch, depth, None, ref)
    s = plane_data(STEERING, rec, fins)
    assert s.name == "r" and s.dt == DT
    np.testing.assert_array_equal(s.y, yaw[:, None])
    np.testing.assert_array_equal(s.fins, fins[0])
    np.testing.assert_array_equal(s.ref, ref[:, 0])
    d = plane_data(DIVE, rec, fins)
    np.testing.assert_array_equal(d.y, np.column_stack([pitch, depth]))
    np.testing.assert_array_equal(d.fins, fins[1])
    np.testing.assert_array_equal(d.ref, ref[:, 1])
    assert plane_data(DIVE, Record("r", DT, np.zeros((n, 2)), yaw, pitch, depth), fins).ref is None


def test_refitting_the_noise_model_holds_the_coefficients_and_finds_the_other_runs_disturbance():
    """``fit_noise``: the dive plane fitted on a run whose pitch moment has a 1 s time constant, its
    noise model refitted on one with 20 s (the same plane, the moment's std 0.5 N m): coefficients,
    their errors and covariance unchanged; the moment's time constant grows (at least 3×: 60 s
    of data do not fix 20 s well), and the innovations' std is that of python-control's Kalman
    filter of the true model and the second run's noise (within 10 %)."""
    p = load_params("paper")
    truth = dive_model(scaled(p, TRUE_DIVE))
    runs = []
    for tau, seed in ((1.0, 3), (20.0, 4)):
        fins, y, _, disc = simulate(truth, 0, tau, 0.5, np.zeros(3), [1, 2], [1e-4, 1e-3], 60.0, seed,
                                    dither=math.radians(5.0))
        runs.append((PlaneData(f"tau{tau:g}", fins[:, None], y, DT), disc))
    fit = fit_plane(DIVE, p, [runs[0][0]], 1)
    refit = fit_noise(fit, [runs[1][0]])
    nf = len(DIVE.free)
    assert refit.values == fit.values and refit.std == fit.std
    np.testing.assert_array_equal(refit.cov, fit.cov)
    np.testing.assert_array_equal(refit.theta[:nf], fit.theta[:nf])
    tau_before, tau_after = math.exp(fit.theta[nf]), math.exp(refit.theta[nf])
    assert tau_after > 3.0 * tau_before, (tau_before, tau_after)
    Ad, _, C, w_std = runs[1][1]
    G = np.zeros((Ad.shape[0], 1))
    G[-1, 0] = 1.0
    R = np.diag([1e-8, 1e-6])
    _, P, _ = control.dlqe(Ad, G, C, np.array([[w_std ** 2]]), R)
    np.testing.assert_allclose(refit.residual_std, np.sqrt(np.diag(C @ P @ C.T + R)), rtol=0.1)

"""Reference signals: bounded, seeded, previewable, smooth where promised, and strictly validated."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from auv_reference.signals import FilteredSquare, load_csv, make_signal, signal_kinds

DURATION = 120.0
# Derandomized: the same examples on every run, like every other seeded test here.
FAST = settings(
    max_examples=40, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow]
)

finite = st.floats(-10.0, 10.0, allow_nan=False)
positive = st.floats(0.05, 50.0, allow_nan=False)
amplitude = st.floats(0.0, 2.0, allow_nan=False)
common = st.fixed_dictionaries({"offset": finite, "start": st.floats(0.0, 30.0)})


def _with(kind: str, **params: st.SearchStrategy) -> st.SearchStrategy[dict]:
    own = st.fixed_dictionaries({"kind": st.just(kind), **params})
    return st.builds(lambda a, b: {**a, **b}, own, common)


@st.composite
def _random_spec(draw: st.DrawFn) -> dict:
    hold_min = draw(st.floats(0.5, 10.0))
    return draw(
        _with(
            "random", amplitude=amplitude, hold_min=st.just(hold_min),
            hold_max=st.floats(hold_min, 20.0), omega_n=st.floats(0.1, 20.0), zeta=st.floats(1.0, 5.0),
        )
    )


SPECS = {
    "sine": _with("sine", amplitude=amplitude, period=positive, phase=finite),
    "random": _random_spec(),
    "step": _with("step", amplitude=finite, at=st.floats(0.0, 60.0)),
    "square": _with("square", amplitude=amplitude, period=positive),
    "smooth_square": _with(
        "square", amplitude=amplitude, period=positive, omega_n=st.floats(0.1, 20.0), zeta=st.floats(1.0, 5.0)
    ),
    "chirp": _with(
        "chirp", amplitude=amplitude, f0=st.floats(0.0, 2.0), f1=st.floats(0.0, 2.0),
        duration=st.floats(1.0, 100.0),
    ),
}
times = st.lists(st.floats(-50.0, 300.0), min_size=1, max_size=50).map(np.array)


def _write(path: Path, text: str) -> Path:
    path.write_text(text)
    return path


@pytest.fixture
def csv_file(tmp_path: Path) -> Path:
    return _write(tmp_path / "ref.csv", "time,value\n0,0\n10,1\n20,-1\n")


# --- bounded ---------------------------------------------------------------------------------


@pytest.mark.parametrize("name", sorted(SPECS))
def test_every_kind_stays_within_its_bound(name: str) -> None:
    @FAST
    @given(spec=SPECS[name], t=times, seed=st.integers(0, 2**32))
    def check(spec: dict, t: np.ndarray, seed: int) -> None:
        signal = make_signal(spec, DURATION, seed)
        r = signal.value(t)
        assert np.all(np.abs(r - spec["offset"]) <= signal.bound * (1 + 1e-12) + 1e-12)
        assert np.all(r[t < spec["start"]] == spec["offset"])
        if "amplitude" in spec:
            assert signal.bound == pytest.approx(abs(spec["amplitude"]))

    check()


@FAST
@given(
    values=st.lists(st.floats(-5.0, 5.0), min_size=1, max_size=20),
    steps=st.lists(st.floats(0.01, 10.0), min_size=20, max_size=20),
    t=times,
)
def test_csv_stays_within_its_data(tmp_path_factory: pytest.TempPathFactory, values, steps, t) -> None:
    stamps = np.cumsum(steps[: len(values)])
    rows = "".join(f"{float(a)!r},{b!r}\n" for a, b in zip(stamps, values, strict=False))
    path = _write(tmp_path_factory.mktemp("csv") / "r.csv", "time,value\n" + rows)
    signal = make_signal({"kind": "csv", "path": str(path)}, DURATION, 0)
    r = signal.value(t)
    assert signal.bound == max(abs(v) for v in values)
    assert np.all(np.abs(r) <= signal.bound)
    assert np.all(r[t < 0] == 0.0)
    after = r[t >= 0]
    assert np.all((min(values) - 1e-12 <= after) & (after <= max(values) + 1e-12))


# --- seeded ----------------------------------------------------------------------------------

RANDOM = {"kind": "random", "amplitude": 0.3, "hold_min": 2.0, "hold_max": 8.0, "omega_n": 1.5}
GRID = np.linspace(0.0, DURATION, 2001)


def test_random_same_seed_same_values_other_seed_other_values() -> None:
    a, b, c = (make_signal(RANDOM, DURATION, seed).value(GRID) for seed in (7, 7, 8))
    np.testing.assert_array_equal(a, b)
    assert np.max(np.abs(a - c)) > 0.05


def test_spec_seed_overrides_run_seed() -> None:
    own = make_signal({**RANDOM, "seed": 3}, DURATION, 99).value(GRID)
    np.testing.assert_array_equal(own, make_signal(RANDOM, DURATION, 3).value(GRID))


def test_longer_run_extends_the_same_random_signal() -> None:
    short = make_signal(RANDOM, 60.0, 5).value(GRID[GRID <= 60.0])
    np.testing.assert_array_equal(short, make_signal(RANDOM, DURATION, 5).value(GRID[GRID <= 60.0]))


@pytest.mark.parametrize(
    "spec",
    [
        {"kind": "sine", "amplitude": 0.1, "period": 30.0},
        {"kind": "step", "amplitude": 2.0, "at": 10.0},
        {"kind": "square", "amplitude": 0.1, "period": 30.0, "omega_n": 0.5},
        {"kind": "chirp", "amplitude": 0.1, "f0": 0.01, "f1": 0.5},
    ],
)
def test_deterministic_kinds_ignore_the_seed(spec: dict) -> None:
    one, two = (make_signal(spec, DURATION, seed).value(GRID) for seed in (1, 2))
    np.testing.assert_array_equal(one, two)


# --- previewable -----------------------------------------------------------------------------


@pytest.mark.parametrize("name", sorted(SPECS))
def test_values_ahead_of_time_do_not_depend_on_when_or_how_they_are_asked(name: str) -> None:
    @settings(max_examples=15, deadline=None, derandomize=True)
    @given(spec=SPECS[name], t=times, d=st.floats(0.0, 5.0))
    def check(spec: dict, t: np.ndarray, d: float) -> None:
        signal = make_signal(spec, DURATION, 11)
        ahead = signal.value(t + d)
        signal.value(t[::-1] + 3 * d)  # asking out of order must not change later answers
        scalars = np.array([signal.value(float(x)) for x in t + d])
        np.testing.assert_array_equal(ahead, scalars)
        np.testing.assert_array_equal(signal.value(np.reshape(t + d, (1, -1))), ahead[None, :])
        assert isinstance(signal.value(float(t[0])), float)

    check()


def test_times_must_be_finite() -> None:
    with pytest.raises(ValueError, match="finite"):
        make_signal({"kind": "step", "amplitude": 1.0}, 0, 0).value([0.0, math.nan])


def test_beyond_the_run_the_filtered_signals_hold_their_last_value() -> None:
    signal = make_signal(RANDOM, DURATION, 4)
    assert signal.value(DURATION + 50.0) == signal.value(DURATION) == signal.value(1e6)


# --- shapes and rates ------------------------------------------------------------------------


def _max_rate(signal, t: np.ndarray) -> float:
    return float(np.max(np.abs(np.diff(signal.value(t)) / np.diff(t))))


@settings(max_examples=20, deadline=None, derandomize=True)
@given(spec=_random_spec(), seed=st.integers(0, 1000))
def test_random_signal_is_smooth(spec: dict, seed: int) -> None:
    signal = make_signal(spec, DURATION, seed)
    fine = np.linspace(spec["start"], DURATION, 24001)
    assert _max_rate(signal, fine) <= signal.rate_bound * (1 + 1e-9) + 1e-12
    assert signal.rate_bound <= 2 * spec["amplitude"] * spec["omega_n"] / math.e + 1e-12


def test_random_signal_starts_continuously_from_offset() -> None:
    signal = make_signal({**RANDOM, "offset": 0.5, "start": 10.0}, DURATION, 0)
    assert signal.value([9.0, 10.0]) == pytest.approx([0.5, 0.5])
    assert abs(signal.value(10.01) - 0.5) < 1e-3


@pytest.mark.parametrize("zeta", [1.0, 2.0])
def test_prefilter_rate_bound_is_tight_for_a_settled_full_swing(zeta: float) -> None:
    signal = FilteredSquare(amplitude=1.0, period=200.0, omega_n=2.0, zeta=zeta, span=200.0)
    assert 0.99 * signal.rate_bound <= _max_rate(signal, np.arange(0.0, 200.0, 0.01)) <= signal.rate_bound


def test_prefilter_is_the_exact_critically_damped_step_response() -> None:
    w, t = 0.8, np.arange(0.0, 30.0, 0.01)
    signal = FilteredSquare(amplitude=2.0, period=100.0, omega_n=w, span=100.0)
    np.testing.assert_allclose(signal.value(t), 2.0 * (1 - (1 + w * t) * np.exp(-w * t)), atol=1e-9)


def test_sine_period_and_frequency_agree_and_rate_bound_holds() -> None:
    by_period = make_signal({"kind": "sine", "amplitude": 0.2, "period": 8.0, "phase": 0.3}, 0, 0)
    by_freq = make_signal({"kind": "sine", "amplitude": 0.2, "frequency_hz": 0.125, "phase": 0.3}, 0, 0)
    np.testing.assert_allclose(by_period.value(GRID), by_freq.value(GRID), atol=1e-15)
    assert by_period.value(2.0) == pytest.approx(0.2 * math.sin(math.pi / 2 + 0.3))
    assert _max_rate(by_period, np.linspace(0, 16, 16001)) <= by_period.rate_bound


def test_step_and_square_levels() -> None:
    step = make_signal({"kind": "step", "amplitude": -0.1, "at": 5.0, "start": 2.0, "offset": 1.0}, 0, 0)
    assert list(step.value([6.9, 7.0, 100.0])) == [1.0, 0.9, 0.9]
    assert step.rate_bound == math.inf
    square = make_signal({"kind": "square", "amplitude": 0.5, "period": 4.0}, 0, 0)
    assert list(square.value([0.0, 1.9, 2.0, 3.9, 4.0])) == [0.5, 0.5, -0.5, -0.5, 0.5]


def test_chirp_sweeps_from_f0_and_continues_at_f1() -> None:
    chirp = make_signal({"kind": "chirp", "amplitude": 1.0, "f0": 0.1, "f1": 1.0, "duration": 50.0}, 100.0, 0)
    assert chirp.value(0.0) == 0.0
    late = np.linspace(60.0, 70.0, 10001)
    phase = 2 * math.pi * (0.1 * 50 + 0.9 * 50 / 2 + 1.0 * (late - 50))
    np.testing.assert_allclose(chirp.value(late), np.sin(phase), atol=1e-9)
    assert _max_rate(chirp, np.linspace(0, 100, 100001)) <= chirp.rate_bound


def test_chirp_sweep_defaults_to_the_run_after_start() -> None:
    chirp = make_signal({"kind": "chirp", "amplitude": 1.0, "f0": 0.0, "f1": 1.0, "start": 20.0}, 100.0, 0)
    assert chirp.sweep == 80.0


# --- csv -------------------------------------------------------------------------------------


def test_csv_interpolates_linearly_and_holds_the_ends(csv_file: Path) -> None:
    signal = make_signal({"kind": "csv", "path": str(csv_file), "offset": 2.0}, 0, 0)
    assert list(signal.value([-5.0, 0.0, 5.0, 15.0, 20.0, 99.0])) == [2.0, 2.0, 2.5, 2.0, 1.0, 1.0]
    assert (signal.bound, signal.rate_bound) == (1.0, 0.2)


def test_csv_without_header_with_blanks_and_comments(tmp_path: Path) -> None:
    times, values = load_csv(_write(tmp_path / "r.csv", "# made by hand\n0, 1.5\n\n 2 ,2.5\n"))
    assert list(times) == [0.0, 2.0] and list(values) == [1.5, 2.5]


def test_csv_relative_path_is_taken_from_base_dir(csv_file: Path) -> None:
    signal = make_signal({"kind": "csv", "path": csv_file.name}, 0, 0, base_dir=csv_file.parent)
    assert signal.value(10.0) == 1.0


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("time,value\n0,0\n5,1\n4,2\n", r"r\.csv:4: time 4\.0 does not rise"),
        ("0,0\n5,1\n5,2\n", r"r\.csv:3: time 5\.0 does not rise"),
        ("time,value\n0,nan\n", r"r\.csv:2: NaN or infinite"),
        ("0,inf\n", "NaN or infinite"),
        ("time,value\n0,1\nx,2\n", r"r\.csv:3: non-numeric row"),
        ("time,value\nt,v\n", "non-numeric row"),
        ("0,1,2\n", "expected 2 columns"),
        ("time,value\n", "no data rows"),
        ("", "no data rows"),
    ],
)
def test_csv_errors_say_where_and_what(tmp_path: Path, text: str, message: str) -> None:
    path = _write(tmp_path / "r.csv", text)
    with pytest.raises(ValueError, match=message):
        make_signal({"kind": "csv", "path": str(path)}, 0, 0)


def test_csv_missing_or_binary_file(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match=r"csv 'path': no such file: .*nope\.csv"):
        make_signal({"kind": "csv", "path": str(tmp_path / "nope.csv")}, 0, 0)
    (tmp_path / "bin.csv").write_bytes(b"\xff\xfe\x00\x81")
    with pytest.raises(ValueError, match="not a text file"):
        load_csv(tmp_path / "bin.csv")


# --- factory and schema ----------------------------------------------------------------------


@pytest.mark.parametrize(
    ("spec", "words"),
    [
        ({"kind": "sin"}, ["reference.kind", "'sin'", "sine, random, step, square, chirp, csv"]),
        ({"amplitude": 1.0}, ["reference.kind", "required"]),
        ({"kind": "sine", "amplitude": 1, "period": 2, "amp": 1}, ["reference.amp:", "unknown key", "amplitude"]),
        ({"kind": "sine", "period": 2}, ["reference.amplitude:", "required"]),
        ({"kind": "sine", "amplitude": 1, "period": -2}, ["reference.period:", "> 0", "-2"]),
        ({"kind": "sine", "amplitude": 1}, ["'period'", "'frequency_hz'"]),
        ({"kind": "sine", "amplitude": 1, "period": 2, "frequency_hz": 0.5}, ["'period'", "'frequency_hz'"]),
        ({"kind": "sine", "amplitude": math.inf, "period": 2}, ["reference.amplitude:", "finite"]),
        ({"kind": "sine", "amplitude": "big", "period": 2}, ["reference.amplitude:", "number"]),
        ({"kind": "sine", "amplitude": True, "period": 2}, ["reference.amplitude:", "number"]),
        ({"kind": "sine", "amplitude": -1, "period": 2}, ["reference.amplitude:", ">= 0"]),
        ({"kind": "step", "amplitude": 1, "start": math.nan}, ["reference.start:", "finite"]),
        ({**RANDOM, "hold_min": 9.0}, ["'hold_min'", "'hold_max'", "<="]),
        ({**RANDOM, "zeta": 0.7}, ["reference.zeta:", ">= 1"]),
        ({**RANDOM, "dt": 5.0}, ["'dt'", "'hold_min'"]),
        ({**RANDOM, "seed": -1}, ["reference.seed:", "integer >= 0"]),
        ({**RANDOM, "seed": 1.5}, ["reference.seed:", "integer >= 0"]),
        ({"kind": "square", "amplitude": 1, "period": 0.01, "omega_n": 1}, ["'dt'", "'period'"]),
        ({"kind": "chirp", "amplitude": 1, "f0": 0, "f1": 1, "start": 500.0}, ["'duration'", "> 0"]),
        ({"kind": "csv"}, ["reference.path:", "required"]),
        ({"kind": "csv", "path": 3}, ["reference.path:", "file path"]),
    ],
)
def test_factory_errors_name_the_key_and_what_is_allowed(spec: dict, words: list[str]) -> None:
    with pytest.raises(ValueError) as err:
        make_signal(spec, DURATION, 0)
    for word in words:
        assert word in str(err.value)


@pytest.mark.parametrize(("duration", "seed", "word"), [(-1.0, 0, "'duration'"), (math.nan, 0, "'duration'"),
                                                         (10.0, -3, "'seed'"), (10.0, 1.5, "'seed'")])
def test_factory_checks_the_run(duration: float, seed: int, word: str) -> None:
    with pytest.raises(ValueError, match=word):
        make_signal({"kind": "step", "amplitude": 1.0}, duration, seed)


def test_too_fine_a_grid_is_refused() -> None:
    with pytest.raises(ValueError, match="'dt'"):
        make_signal({**RANDOM, "dt": 1e-6, "hold_min": 1.0}, 1e5, 0)


def test_schema_lists_every_kind_with_common_parameters_and_defaults() -> None:
    kinds = signal_kinds()
    assert list(kinds) == ["sine", "random", "step", "square", "chirp", "csv", "mission"]
    for params in kinds.values():
        assert params["offset"].default == 0.0 and params["start"].default == 0.0
    assert kinds["random"]["zeta"].default == 1.0 and kinds["random"]["dt"].default == 0.01
    assert kinds["sine"]["amplitude"].required and not kinds["sine"]["phase"].required


def test_every_listed_parameter_is_accepted(csv_file: Path) -> None:
    values = {"path": str(csv_file), "period": 4.0, "frequency_hz": None, "seed": 1, "duration": 10.0}
    mission = csv_file.with_suffix(".yaml")
    mission.write_text("legs:\n- {duration: 5.0, heading: 0.5, depth: 2.0}\n")
    for kind, params in signal_kinds().items():
        spec = {"kind": kind}
        for name, param in params.items():
            spec[name] = values.get(name, param.default if not param.required else 1.0)
        if kind == "mission":
            spec["path"] = str(mission)
        make_signal(spec, DURATION, 0)


def test_a_mission_holds_each_leg_for_its_duration_then_the_last(tmp_path: Path) -> None:
    sig = make_signal({"kind": "mission", "legs": [[10.0, 0.0], [20.0, 1.5708], [5.0, -1.0]]}, 60.0, 0)
    t = np.array([0.0, 9.99, 10.0, 29.99, 30.0, 34.99, 35.0, 59.0])
    np.testing.assert_array_equal(sig.value(t), [0.0, 0.0, 1.5708, 1.5708, -1.0, -1.0, -1.0, -1.0])
    assert sig.bound == 1.5708 and math.isinf(sig.rate_bound)
    f = tmp_path / "m.yaml"
    f.write_text("legs:\n- {duration: 4, heading: 0.2, depth: 5}\n- {duration: 4, heading: 0.4, depth: 15}\n")
    depth = make_signal({"kind": "mission", "path": str(f), "field": "depth"}, 10.0, 0)
    heading = make_signal({"kind": "mission", "path": str(f)}, 10.0, 0)
    assert depth.value(5.0) == 15.0 and heading.value(1.0) == 0.2


@pytest.mark.parametrize("spec, match", [
    ({"kind": "mission"}, "exactly one of 'legs'"),
    ({"kind": "mission", "legs": []}, "non-empty list"),
    ({"kind": "mission", "legs": [[0.0, 1.0]]}, r"legs\[0\]\[0\]: must be a finite number > 0"),
    ({"kind": "mission", "legs": [[1.0, float("nan")]]}, r"legs\[0\]\[1\]"),
    ({"kind": "mission", "legs": [[1.0]]}, r"legs\[0\]: must be \[duration"),
    ({"kind": "mission", "path": "/nonexistent/m.yaml"}, "mission file not found"),
])
def test_bad_missions_are_named(spec, match) -> None:
    with pytest.raises(ValueError, match=match):
        make_signal(spec, 10.0, 0)

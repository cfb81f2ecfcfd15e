"""The one config checker (auv_graph.schema): types, ranges, paths, defaults, nesting."""

from __future__ import annotations

import math

import numpy as np
import pytest

from auv_graph.schema import REQUIRED, ConfigError, Field, Section, choice, flag, integer, nested, number, table, text

S = Section({
    "gain": number(1.0, "a gain", "rad/rad", lo=0.0),
    "tau": number(2.0, "a time", "s", lo=0.0, lo_open=True, hi=10.0, hi_open=True),
    "n": integer(3, "a count", lo=1, hi=5),
    "mode": choice("a", ("a", "b")),
    "on": flag(True),
    "label": text("x"),
    "must": number(REQUIRED, "needed"),
    "maybe": number(None, nullable=True),
    "inner": nested(Section({"k": number(0.5, lo=0.0)})),
    "loops": table(nested(Section({"kp": number(None, lo=0.0)})), ("yaw", "pitch")),
})


def test_given_values_are_normalised_and_defaults_filled_only_when_asked():
    got = S.check({"must": 2, "n": np.int64(4), "inner": {"k": 1}}, "c")
    assert got == {"must": 2.0, "n": 4, "inner": {"k": 1.0}}
    assert type(got["must"]) is float and type(got["n"]) is int
    full = S.check({"must": 1.0}, "c", fill=True)
    assert full["gain"] == 1.0 and full["mode"] == "a" and full["maybe"] is None and full["inner"] is None


@pytest.mark.parametrize("doc, message", [
    ({"must": 1, "gian": 1}, "c.gian: unknown key; known: gain, tau, n, mode, on, label, must, maybe, inner, loops"),
    ({}, "c.must: required (needed)"),
    ({"must": 1, "gain": -0.1}, "c.gain: must be a finite number >= 0 [rad/rad], got -0.1"),
    ({"must": 1, "gain": math.nan}, "c.gain: must be a finite number >= 0 [rad/rad], got nan"),
    ({"must": 1, "gain": True}, "c.gain: must be a finite number >= 0 [rad/rad], got True"),
    ({"must": 1, "gain": "1"}, "c.gain: must be a finite number >= 0 [rad/rad], got '1'"),
    ({"must": 1, "tau": 0.0}, "c.tau: must be a finite number in (0, 10) [s], got 0.0"),
    ({"must": 1, "tau": 10.0}, "c.tau: must be a finite number in (0, 10) [s], got 10.0"),
    ({"must": 1, "n": 2.0}, "c.n: must be an integer in [1, 5], got 2.0"),
    ({"must": 1, "n": 6}, "c.n: must be an integer in [1, 5], got 6"),
    ({"must": 1, "mode": "c"}, "c.mode: must be one of a, b, got 'c'"),
    ({"must": 1, "on": 1}, "c.on: must be true or false, got 1"),
    ({"must": 1, "label": 3}, "c.label: must be a string, got 3"),
    ({"must": None}, "c.must: must be a finite number, got None"),
    ({"must": 1, "inner": {"j": 1}}, "c.inner.j: unknown key; known: k"),
    ({"must": 1, "inner": [1]}, "c.inner: must be a mapping of k, got [1]"),
    ({"must": 1, "loops": {"yaww": {}}}, "c.loops.yaww: unknown key; known: yaw, pitch"),
    ({"must": 1, "loops": {"yaw": {"kp": -1}}}, "c.loops.yaw.kp: must be a finite number >= 0, got -1"),
    ({"must": 1, "loops": 3}, "c.loops: must be a mapping, got 3"),
])
def test_every_problem_is_one_error_naming_the_full_path(doc, message):
    with pytest.raises(ConfigError) as err:
        S.check(doc, "c")
    assert str(err.value) == message


def test_bounds_are_inclusive_unless_open():
    assert S.check({"must": 1, "gain": 0.0, "n": 1}, "c")["gain"] == 0.0
    assert S.check({"must": 1, "n": 5, "tau": 9.999}, "c")["n"] == 5
    assert S.check({"must": 1, "maybe": None}, "c")["maybe"] is None


def test_a_top_level_section_has_bare_paths_and_none_is_empty():
    assert Section({"a": number(1.0)}).check(None, "") == {}
    with pytest.raises(ConfigError, match=r"^b: unknown key; known: a$"):
        Section({"a": number(1.0)}).check({"b": 1}, "")


def test_an_unknown_field_type_is_refused():
    with pytest.raises(ValueError, match="Field type"):
        Field("complex")

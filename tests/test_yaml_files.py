"""The cached YAML reader: a changed file is read again, and callers cannot change each other's copy."""

from __future__ import annotations

import os

import pytest
import yaml

from auv_vehicles.yaml_files import read_yaml


def test_an_edited_file_is_parsed_again(tmp_path):
    path = tmp_path / "gains.yaml"
    path.write_text("kp: 1.0\n")
    assert read_yaml(path) == {"kp": 1.0}
    path.write_text("kp: 2.5\nki: 0.1\n")
    st = path.stat()
    os.utime(path, ns=(st.st_atime_ns, st.st_mtime_ns + 1_000_000))
    assert read_yaml(path) == {"kp": 2.5, "ki": 0.1}


def test_callers_get_their_own_copy(tmp_path):
    path = tmp_path / "set.yaml"
    path.write_text("parameters: {m: {value: 30.0, unit: kg}}\n")
    first = read_yaml(path)
    first["parameters"]["m"]["value"] = -1.0
    assert read_yaml(path)["parameters"]["m"]["value"] == 30.0


def test_bad_yaml_raises_a_yaml_error(tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text("a: [1, 2\n")
    with pytest.raises(yaml.YAMLError):
        read_yaml(path)

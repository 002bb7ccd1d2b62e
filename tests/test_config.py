# SPDX-License-Identifier: MIT
import pytest
import yaml

from cnnslam.config import Config, dump_config, load_config
from cnnslam.errors import ConfigError


def test_defaults_round_trip_through_yaml(tmp_path):
    path = tmp_path / "c.yaml"
    path.write_text(dump_config(Config()))
    assert load_config(path) == Config()


def test_file_overrides_a_subset(tmp_path):
    path = tmp_path / "c.yaml"
    path.write_text(yaml.safe_dump({"mapping": {"voxel_size_m": 0.5}}))
    cfg = load_config(path, {"input": {"max_scans": 7}})
    assert cfg.mapping.voxel_size_m == 0.5
    assert cfg.input.max_scans == 7
    assert cfg.graph == Config().graph


@pytest.mark.parametrize(
    "text, fragment",
    [
        ("mapping: {voxel_size_m: abc}", "mapping.voxel_size_m"),
        ("mapping: {no_such_knob: 1}", "mapping.no_such_knob"),
        ("graph: {mode: sideways}", "graph.mode"),
        ("[1, 2]", "expected a mapping"),
        ("a: [", "not valid YAML"),
    ],
)
def test_bad_config_names_the_field(tmp_path, text, fragment):
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(ConfigError, match=fragment.replace(".", r"\.")):
        load_config(path)


def test_missing_file(tmp_path):
    with pytest.raises(ConfigError, match="not found"):
        load_config(tmp_path / "none.yaml")

# SPDX-License-Identifier: MIT
"""PLY round trips through our reader, Open3D (legacy and tensor) and plyfile."""

import numpy as np
import pytest

from cnnslam.io.ply import PlyError, colorize, read_ply, write_ply


@pytest.fixture
def cloud():
    rng = np.random.default_rng(0)
    xyz = rng.normal(0, 10, (500, 3)).astype(np.float32)
    intensity = rng.uniform(0, 1, 500).astype(np.float32)
    return xyz, intensity, colorize(xyz[:, 2], "height")


def test_round_trip_own_reader(tmp_path, cloud):
    xyz, intensity, rgb = cloud
    write_ply(tmp_path / "m.ply", xyz, intensity, rgb)
    d = read_ply(tmp_path / "m.ply")
    np.testing.assert_array_equal(np.stack([d["x"], d["y"], d["z"]], 1), xyz)
    np.testing.assert_array_equal(d["intensity"], intensity)
    np.testing.assert_array_equal(np.stack([d["red"], d["green"], d["blue"]], 1), rgb)
    assert not list(tmp_path.glob(".*tmp"))  # the atomic writer left no temporary


def test_open3d_reads_points_colours_and_intensity(tmp_path, cloud):
    o3d = pytest.importorskip("open3d")
    xyz, intensity, rgb = cloud
    write_ply(tmp_path / "m.ply", xyz, intensity, rgb)
    pc = o3d.io.read_point_cloud(str(tmp_path / "m.ply"))
    np.testing.assert_allclose(np.asarray(pc.points), xyz, atol=1e-6)
    np.testing.assert_allclose(np.asarray(pc.colors), rgb / 255.0, atol=1e-6)
    t = o3d.t.io.read_point_cloud(str(tmp_path / "m.ply"))
    np.testing.assert_allclose(t.point["intensity"].numpy().reshape(-1), intensity)


def test_plyfile_reads_it(tmp_path, cloud):
    plyfile = pytest.importorskip("plyfile")
    xyz, intensity, _ = cloud
    write_ply(tmp_path / "m.ply", xyz, intensity)
    v = plyfile.PlyData.read(str(tmp_path / "m.ply"))["vertex"]
    np.testing.assert_array_equal(v["x"], xyz[:, 0])
    np.testing.assert_array_equal(v["intensity"], intensity)


def test_reader_rejects_ascii_and_colorize_is_robust(tmp_path):
    (tmp_path / "a.ply").write_text("ply\nformat ascii 1.0\nelement vertex 0\nend_header\n")
    with pytest.raises(PlyError):
        read_ply(tmp_path / "a.ply")
    rgb = colorize(np.array([0.0, 1.0, 2.0, 1e9]), "intensity")
    assert rgb.dtype == np.uint8 and rgb.shape == (4, 3)
    assert colorize(np.full(3, 5.0)).shape == (3, 3)

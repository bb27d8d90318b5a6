"""vantage.Reconstruction: the sample's model as NumPy arrays, consistent
with itself and with the files; written and read back unchanged."""
import numpy as np
import pytest

import vantage


@pytest.fixture(scope="module")
def model(sample_run):
    return vantage.Reconstruction.read(sample_run["out"])


def test_images_are_poses_in_colmap_convention(model):
    images = model.images
    n = model.num_images
    assert images["R"].shape == (n, 3, 3) and images["t"].shape == (n, 3)
    assert len(images["name"]) == n and images["id"].dtype == np.uint32
    assert sorted(images["name"]) == [f"{i:04d}.jpg" for i in range(11)]
    for r, q, t, c in zip(images["R"], images["q"], images["t"],
                          images["center"]):
        np.testing.assert_allclose(r @ r.T, np.eye(3), atol=1e-12)
        assert np.linalg.det(r) > 0
        # The centre is where x_cam = 0: c = -R^T t.
        np.testing.assert_allclose(c, -r.T @ t, atol=1e-9)
        w, x, y, z = q
        assert w >= 0 and abs(np.dot(q, q) - 1) < 1e-12
        from_q = np.array([
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])
        np.testing.assert_allclose(from_q, r, atol=1e-12)
    assert images["registered"].all()
    assert (images["num_points3D"] > 100).all()


def test_points_and_tracks(model):
    points = model.points
    m = model.num_points
    assert points["xyz"].shape == (m, 3) and points["xyz"].dtype == np.float64
    assert points["rgb"].shape == (m, 3) and points["rgb"].dtype == np.uint8
    assert (points["error"] >= 0).all()
    assert (points["track_length"] >= 2).all()
    assert [len(t) for t in points["track"]] == list(points["track_length"])
    ids = set(model.images["id"])
    assert all(set(t[:, 0]) <= ids for t in points["track"])
    assert points["track_length"].sum() == model.num_observations
    # The report's mean error is the mean of the per-point errors' weights
    # by track; the model's own RMS is in the same range.
    assert 0 < model.rms_reprojection_error() < 2


def test_cameras(model):
    cameras = model.cameras
    assert len(cameras) == model.num_cameras >= 1
    camera = next(iter(cameras.values()))
    assert camera["model"] == "PINHOLE"
    assert (camera["width"], camera["height"]) == (1024, 683)
    assert camera["params"].shape == (4,)
    assert camera["param_names"].split(",")[0].strip() == "fx"


@pytest.mark.parametrize("binary", [False, True])
def test_write_then_read_gives_the_same_model(model, tmp_path, binary):
    out = tmp_path / "model"
    model.write(out, binary=binary)
    suffix = ".bin" if binary else ".txt"
    assert sorted(p.name for p in out.iterdir()) == [
        f"cameras{suffix}", f"images{suffix}", f"points3D{suffix}"]
    again = vantage.Reconstruction.read(out)
    # Poses pass through a quaternion and back (angle-axis in memory): equal
    # to the last bit or two; coordinates and colours exactly.
    np.testing.assert_allclose(again.images["R"], model.images["R"], atol=1e-15)
    np.testing.assert_allclose(again.images["t"], model.images["t"], rtol=1e-14)
    assert again.images["name"] == model.images["name"]
    np.testing.assert_array_equal(again.points["xyz"], model.points["xyz"])
    np.testing.assert_array_equal(again.points["rgb"], model.points["rgb"])
    # An existing folder is replaced only when asked.
    with pytest.raises(vantage.InputError, match=str(out)):
        model.write(out)
    model.write(out, overwrite=True)

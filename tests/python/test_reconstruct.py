"""vantage.reconstruct on the embedded sample, checked against its ground
truth in NumPy: a similarity (Umeyama) brings the estimated camera centres
onto the true ones, then each image's rotation and centre error follow."""
import numpy as np
import pytest

import vantage
from conftest import SAMPLE, sample_ground_truth, sample_intrinsics


def umeyama(source, target):
    """Scale s, rotation R and translation t minimising
    sum |target_i - (s R source_i + t)|^2 (Umeyama 1991)."""
    mu_s, mu_t = source.mean(axis=0), target.mean(axis=0)
    a, b = source - mu_s, target - mu_t
    u, d, vt = np.linalg.svd(b.T @ a / len(source))
    sign = np.eye(3)
    if np.linalg.det(u) * np.linalg.det(vt) < 0:
        sign[2, 2] = -1  # a reflection would fit better: keep a rotation
    rotation = u @ sign @ vt
    scale = np.trace(np.diag(d) @ sign) / a.var(axis=0).sum()
    return scale, rotation, mu_t - scale * rotation @ mu_s


def rotation_angle_deg(r):
    return np.degrees(np.arccos(np.clip((np.trace(r) - 1) / 2, -1, 1)))


def pose_errors(model, truth):
    """Rotation errors (degrees), centre errors and the true centres'
    extent (metres), in the order of truth's names."""
    images = model.images
    index = {name: i for i, name in enumerate(images["name"])}
    names = sorted(truth)
    estimated = np.array([images["center"][index[n]] for n in names])
    true = np.array([truth[n][1] for n in names])
    s, r, t = umeyama(estimated, true)
    aligned = estimated @ (s * r).T + t
    position = np.linalg.norm(aligned - true, axis=1)
    # x_cam = R_est x_est = R_est r^T (x_true - t) / s: the aligned
    # world-to-camera rotation is R_est r^T.
    rotation = np.array([rotation_angle_deg(
        images["R"][index[n]] @ r.T @ truth[n][0].T) for n in names])
    extent = max(np.linalg.norm(a - b) for a in true for b in true)
    return rotation, position, extent


def test_sample_poses_match_ground_truth(sample_run):
    summary = sample_run["summary"]
    assert summary["registered"] == 11 and summary["total_images"] == 11
    assert (sample_run["out"] / "report.json").is_file()
    model = vantage.Reconstruction.read(sample_run["out"])
    assert model.num_registered_images == 11
    assert model.num_points == summary["points"] > 3000
    rotation, position, extent = pose_errors(model, sample_ground_truth())
    print(f"sample from Python: rotation error median {np.median(rotation):.3f} "
          f"max {rotation.max():.3f} deg; centre error median "
          f"{100 * np.median(position) / extent:.3f} % max "
          f"{100 * position.max() / extent:.3f} % of the {extent:.2f} m extent")
    # The bounds of the CLI's test of the same run (reconstruct_cli_test.cc).
    assert np.median(rotation) < 0.2
    assert np.median(position) < 0.01 * extent
    # And every image, not only the median: measured 0.07 deg and 0.04 % of
    # the extent; bounds about three times that.
    assert rotation.max() < 0.25
    assert position.max() < 0.002 * extent


def test_progress_reports_every_stage_with_counts(sample_run):
    events = sample_run["events"]
    counted = [e for e in events if e["done"] is not None]
    stages = {e["stage"] for e in counted}
    assert {"features", "match", "mapper"} <= stages
    features = [e for e in counted if e["stage"] == "features"]
    assert features[-1]["done"] == features[-1]["total"] == 11
    assert features[-1]["unit"] == "images"
    dones = [e["done"] for e in features]
    assert dones == sorted(dones)  # one call at a time, in order
    mapper = [e for e in counted if e["stage"] == "mapper"]
    assert mapper[-1]["done"] == 11
    assert all(e["line"] for e in events)


def test_exception_in_progress_callback_is_raised(sample_run, tmp_path):
    calls = []

    def progress(event):
        calls.append(event)
        raise KeyError("stop")

    # The sample's workspace again: features and matches are reused, only
    # the mapper runs.
    with pytest.raises(KeyError):
        vantage.reconstruct(SAMPLE / "images", tmp_path / "again", progress,
                            workspace=sample_run["workspace"],
                            intrinsics=sample_intrinsics(), threads=2,
                            preview=False)
    assert len(calls) == 1  # no call after the one that raised

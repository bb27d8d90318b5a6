"""What the `vantage` module's tests share: where the sources, the CLI and
the shared datasets are (set by tests/python/CMakeLists.txt), the sample's
ground truth, and the sample reconstructed once from Python."""
import os
import pathlib

import numpy as np
import pytest

import vantage

SOURCE_DIR = pathlib.Path(
    os.environ.get("VANTAGE_SOURCE_DIR", pathlib.Path(__file__).parents[2]))
SAMPLE = SOURCE_DIR / "datasets" / "sample" / "fountain-P11"
SHARED_DATASETS = pathlib.Path(
    os.environ.get("VANTAGE_SHARED_DATASETS", SOURCE_DIR.parent / "shared" / "datasets"))


def vantage_binary():
    """The CLI of the same build, to compare against."""
    binary = os.environ.get("VANTAGE_BINARY")
    if not binary or not os.access(binary, os.X_OK):
        pytest.skip("VANTAGE_BINARY (the vantage CLI of this build) is not set")
    return binary


def sample_intrinsics():
    """fx, fy, cx, cy of the sample's K.txt (row-major 3x3)."""
    k = np.loadtxt(SAMPLE / "K.txt").reshape(3, 3)
    return [k[0, 0], k[1, 1], k[0, 2], k[1, 2]]


def read_strecha_camera(path):
    """A Strecha NAME.camera file: K (3 rows), d, R (camera to world, 3
    rows), C, "w h"; returns the world-to-camera rotation and the centre."""
    rows = np.loadtxt(path, max_rows=8)
    camera_to_world = rows[4:7]
    centre = rows[7]
    return camera_to_world.T, centre


def sample_ground_truth():
    """{image name: (world-to-camera R, centre)} from gt/NAME.camera."""
    return {p.name[: -len(".camera")]: read_strecha_camera(p)
            for p in sorted((SAMPLE / "gt").glob("*.camera"))}


@pytest.fixture(scope="session")
def sample_run(tmp_path_factory):
    """The sample reconstructed once from Python with its known intrinsics
    (what tests/tools/cli/reconstruct_cli_test.cc runs through the CLI), with
    every progress call recorded."""
    out = tmp_path_factory.mktemp("sample") / "out"
    events = []
    summary = vantage.reconstruct(SAMPLE / "images", out, events.append,
                                  intrinsics=sample_intrinsics(), threads=2)
    return {"out": out, "summary": summary, "events": events,
            "workspace": pathlib.Path(str(out) + ".workspace")}

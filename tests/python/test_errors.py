"""Our errors as Python exceptions: vantage.Error and its kinds, the
one-line message naming the file, the CLI's exit code, nothing written."""
import pytest

import vantage
from conftest import SAMPLE


def test_error_classes():
    assert issubclass(vantage.InputError, vantage.Error)
    assert issubclass(vantage.ReconstructionFailure, vantage.Error)
    assert issubclass(vantage.IoError, vantage.Error)
    assert (vantage.InputError.exit_code, vantage.ReconstructionFailure.exit_code,
            vantage.IoError.exit_code) == (2, 3, 4)


def test_reconstruct_of_a_missing_folder(tmp_path):
    missing = tmp_path / "no-such-folder"
    out = tmp_path / "out"
    with pytest.raises(vantage.InputError) as raised:
        vantage.reconstruct(missing, out, quiet=True)
    message = str(raised.value)
    assert str(missing) in message and "\n" not in message
    assert not out.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == []


def test_reconstruct_of_a_folder_with_one_image(tmp_path):
    images = tmp_path / "one"
    images.mkdir()
    (images / "0000.jpg").write_bytes((SAMPLE / "images" / "0000.jpg").read_bytes())
    with pytest.raises(vantage.InputError, match="only one image"):
        vantage.reconstruct(images, tmp_path / "out", quiet=True)
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("options, message", [
    ({"matcher": "nearest"}, "matcher: expected auto, exhaustive"),
    ({"mapper": "magic"}, "mapper: expected auto, incremental"),
    ({"camera_model": "FISHEYE"}, "camera_model: unknown model 'FISHEYE'"),
    ({"intrinsics": [1, 2, 3]}, "intrinsics"),
    ({"loss_scale": -1.0}, "loss_scale: must be positive"),
])
def test_reconstruct_bad_option(tmp_path, options, message):
    with pytest.raises(vantage.InputError, match=message):
        vantage.reconstruct(SAMPLE / "images", tmp_path / "out", quiet=True,
                            **options)
    assert not (tmp_path / "out").exists()


def test_unknown_keyword_is_a_type_error(tmp_path):
    with pytest.raises(TypeError):
        vantage.reconstruct(SAMPLE / "images", tmp_path / "out", matchr="auto")


def test_read_errors_name_the_file(tmp_path):
    with pytest.raises(vantage.InputError, match=str(tmp_path / "nothing")):
        vantage.Reconstruction.read(tmp_path / "nothing")
    with pytest.raises(vantage.InputError,
                       match=f"{tmp_path}: no COLMAP model"):
        vantage.Reconstruction.read(tmp_path)
    bal = tmp_path / "broken.txt"
    bal.write_text("2 1 1\n0 0 1.0 nan\n")
    with pytest.raises(vantage.InputError, match=f"{bal}:"):
        vantage.Reconstruction.read(bal)
    with pytest.raises(vantage.InputError, match=f"{bal}:"):
        vantage.bundle_adjust(bal)


def test_bundle_adjust_bad_option(tmp_path):
    with pytest.raises(vantage.InputError, match="nope"):
        vantage.bundle_adjust(tmp_path / "x.txt", solver="nope")
    with pytest.raises(vantage.InputError, match="gauge"):
        vantage.bundle_adjust(tmp_path / "x.txt", gauge="free")


def test_inspect_of_a_missing_path(tmp_path):
    with pytest.raises(vantage.InputError, match=str(tmp_path / "none.ply")):
        vantage.inspect(tmp_path / "none.ply")

"""vantage.bundle_adjust: the CLI's numbers on a BAL problem, and a
Reconstruction refined in place."""
import json
import subprocess

import numpy as np
import pytest

import vantage
from conftest import SHARED_DATASETS, vantage_binary

LADYBUG = SHARED_DATASETS / "bal" / "problem-49-7776-pre.txt.bz2"


def test_ladybug_gives_the_cli_cost():
    if not LADYBUG.is_file():
        pytest.skip(f"{LADYBUG} not found (the shared BAL problems, "
                    "../shared/datasets/bal)")
    # Ten iterations keep the two runs to a few seconds; the same options
    # on both sides, which give the same bits (our solver is deterministic
    # on any thread count).
    options = {"threads": 2, "max_iterations": 10, "loss": "huber",
               "solver": "auto"}
    cli = subprocess.run(
        [vantage_binary(), "ba", str(LADYBUG), "--json", "--threads", "2",
         "--max-iterations", "10", "--loss", "huber", "--solver", "auto"],
        check=True, capture_output=True, text=True)
    expected = json.loads(cli.stdout)
    result = vantage.bundle_adjust(LADYBUG, **options)
    print(f"Ladybug: CLI final cost {expected['final_cost']!r}, Python "
          f"{result['final_cost']!r}, {result['iterations']} iterations")
    assert result["final_cost"] == pytest.approx(expected["final_cost"],
                                                 rel=1e-9)
    assert result["initial_cost"] == pytest.approx(expected["initial_cost"],
                                                   rel=1e-12)
    assert result["iterations"] == expected["iterations"]
    assert result["termination"] == expected["termination"]
    assert result["final_cost"] < result["initial_cost"]
    assert result["num_cameras"] == 49 and result["num_points"] == 7776
    assert result["num_observations"] == 31843
    # The per-term diagnosis the CLI prints, the same rows.
    assert [d["symptom"] for d in result["diagnosis"]] == [
        d["symptom"] for d in expected["diagnosis"]]
    assert [d["present"] for d in result["diagnosis"]] == [
        d["present"] for d in expected["diagnosis"]]


def test_reconstruction_is_refined_in_place(sample_run):
    model = vantage.Reconstruction.read(sample_run["out"])
    before = model.images
    first = before["id"][0]
    result = vantage.bundle_adjust(model, gauge="first-image-and-scale",
                                   refine_intrinsics="none", max_iterations=20)
    after = model.images
    assert result["problem"] is None and result["usable"]
    assert result["final_cost"] <= result["initial_cost"]
    assert result["num_cameras"] == 11
    # The gauge holds the first image; the others may move a little (the
    # model was already adjusted by the mapper).
    assert after["id"][0] == first
    np.testing.assert_allclose(after["R"][0], before["R"][0], atol=1e-12)
    np.testing.assert_allclose(after["t"][0], before["t"][0], atol=1e-12)
    assert {d["symptom"] for d in result["diagnosis"]}

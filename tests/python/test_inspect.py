"""vantage.inspect: `vantage inspect --json`'s statistics as a dict."""
import json
import subprocess

import vantage
from conftest import vantage_binary


def test_inspect_of_the_sample(sample_run):
    stats = vantage.inspect(sample_run["out"])
    model = vantage.Reconstruction.read(sample_run["out"])
    cli = json.loads(subprocess.run(
        [vantage_binary(), "inspect", str(sample_run["out"]), "--json"],
        check=True, capture_output=True, text=True).stdout)
    assert set(stats) == set(cli)
    assert stats["reconstruction"]["registered_images"] == 11
    assert stats["reconstruction"]["points"] == model.num_points
    assert stats["cloud"]["points"] == model.num_points
    # Everything but the timings is the CLI's.
    for key in ("reconstruction", "cloud"):
        assert stats[key] == cli[key]

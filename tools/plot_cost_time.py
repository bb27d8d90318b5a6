#!/usr/bin/python3
"""Cost against time for `vantage bench-ba`: one panel per problem, one colour
per solver, ours solid and Ceres' bundle_adjuster dashed, log-scale cost (and
time, so the first iterations are not squeezed against the axis).

Usage: plot_cost_time.py TRACES.csv OUT.png
TRACES.csv columns: problem,solver,side,seconds,cost (side: ours or ceres).
"""
import csv
import sys
from collections import OrderedDict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (after choosing the backend)

STYLES = {"ours": "-", "ceres": "--"}
LABELS = {"ours": "ours", "ceres": "Ceres bundle_adjuster"}


def read_traces(path):
    """{problem: {(solver, side): ([seconds], [cost])}} in file order."""
    traces = OrderedDict()
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            seconds, cost = float(row["seconds"]), float(row["cost"])
            if cost <= 0 or seconds <= 0:
                continue  # cannot be shown on log scales
            key = (row["solver"], row["side"])
            series = traces.setdefault(row["problem"], OrderedDict())
            times, costs = series.setdefault(key, ([], []))
            times.append(seconds)
            costs.append(cost)
    return traces


def main(argv):
    if len(argv) != 3:
        sys.exit("usage: plot_cost_time.py TRACES.csv OUT.png")
    traces = read_traces(argv[1])
    if not traces:
        sys.exit(f"{argv[1]}: no cost traces to plot")

    solvers = []
    for series in traces.values():
        for solver, _ in series:
            if solver not in solvers:
                solvers.append(solver)
    colours = {s: f"C{i}" for i, s in enumerate(solvers)}

    fig, axes = plt.subplots(1, len(traces), figsize=(6.5 * len(traces), 4.8),
                             squeeze=False)
    for ax, (problem, series) in zip(axes[0], traces.items()):
        for (solver, side), (seconds, costs) in series.items():
            ax.plot(seconds, costs, STYLES.get(side, ":"),
                    color=colours[solver], linewidth=1.4,
                    label=f"{solver} ({LABELS.get(side, side)})")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_title(problem)
        ax.set_xlabel("time since the solve began (s)")
        ax.set_ylabel("cost")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize="small")
    fig.tight_layout()
    fig.savefig(argv[2], dpi=120)


if __name__ == "__main__":
    main(sys.argv)

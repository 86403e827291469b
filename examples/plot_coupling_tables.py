"""
Coupling tables (paper Tables 1-3)
==================================

The paper's section 4 measures how much a sensor's reading moves while the
joint it measures should stay still, as total variation (``tv``, max - min of
the pooled readings) and standard deviation (``sd``), both in percent of the
sensor's workspace:

* Table 1: the proximal (MPJ) flex sensors while the straight fingers spread
  and close (``abduct_sweep``);
* Table 2: each MPJ flex sensor while its finger is held at zero flex and the
  others move freely (``hold_still``);
* Table 3: each abduction sensor along the zero-abduction trajectories of its
  finger pair (``zero_left``, ``zero_both``, ``zero_right``).

The workspace of a flex sensor is ``|median(fist) - median(flat)|`` and that of
an abduction sensor ``|median(spread) - median(flat)|``: the span a two-point
calibration maps onto the joint's static constraints
(:func:`~glove_estimators.evaluation.sensor_workspace`).

Here the tables are computed on five simulated users (seeds 0-4, 22-sensor
CyberGlove, five repetitions each) and set beside the paper's.
"""

import os
from pathlib import Path

import pandas as pd

from glove_estimators.evaluation import PAPER_TABLES, coupling_table
from glove_estimators.plotting import plot_coupling_tables, save_figure
from glove_estimators.simulation import GloveSimulator

FIGURES = Path(os.environ.get("GLOVE_FIGURES_DIR", "figures"))
SEEDS = range(5)
# Only the motions the three experiments and their workspaces read; the
# contact poses of the full protocol would take most of the run time.
MOTIONS = ("flat", "fist", "spread", "zero_left", "zero_both", "zero_right", "abduct_sweep", "hold_still")

tables = {}
for seed in SEEDS:
    X, y = GloveSimulator("cyberglove_22", seed=seed).record_session(n_repetitions=5, include=MOTIONS)
    for experiment in PAPER_TABLES:
        tables[seed, experiment] = coupling_table(X, y, experiment)

# %%
# Across the five users
# ---------------------
# Mean, min and max over the seeds of the simulator's ``ws`` (counts), ``tv_%``
# and ``sd_%``, beside the paper's single user.

rows = []
for experiment, paper in PAPER_TABLES.items():
    per_seed = pd.concat({seed: tables[seed, experiment] for seed in SEEDS}, names=["seed", "sensor"])
    for sensor in paper.index:
        ours = per_seed.xs(sensor, level="sensor")
        row = {"experiment": experiment, "sensor": sensor, "ws": ours["ws"].mean()}
        for stat in ("tv_%", "sd_%"):
            row[f"{stat} mean"] = ours[stat].mean()
            row[f"{stat} min"] = ours[stat].min()
            row[f"{stat} max"] = ours[stat].max()
            row[f"paper {stat}"] = paper.loc[sensor, stat]
        row["paper ws"] = paper.loc[sensor, "ws"]
        rows.append(row)
summary = pd.DataFrame(rows).set_index(["experiment", "sensor"])
with pd.option_context("display.width", 200, "display.max_columns", 20):
    print(summary.round(1).to_string())

# %%
# One user, drawn
# ---------------
# The last seed's three tables, its bars solid and the paper's hatched.

fig = plot_coupling_tables(X, y)
print("wrote", save_figure(fig, FIGURES / "coupling_tables.png"))

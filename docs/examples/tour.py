# %% [markdown]
# # A tour of the Python API
#
# Run a scenario, plot its errors, run a small sweep and compare two runs, from Python. This
# file is a script in percent-cell form: VS Code, Spyder and Jupytext open each `# %%` as a
# notebook cell; `python docs/examples/tour.py` runs it all. Everything goes to `runs/tour/`.
# `TOUR_QUICK=1` shortens every run (the tests run it so).

# %%
import os
from pathlib import Path

import matplotlib

if not os.environ.get("DISPLAY") and not os.environ.get("MPLBACKEND"):
    matplotlib.use("Agg")  # no display: write the figures to files only
import matplotlib.pyplot as plt
import numpy as np
import yaml

import testbed
from testbed.studies.run import run_sweep

QUICK = os.environ.get("TOUR_QUICK") == "1"
OUT = Path(os.environ.get("TOUR_OUT", "runs/tour"))
OUT.mkdir(parents=True, exist_ok=True)

# %% [markdown]
# ## 1. Run a scenario
#
# Theorem est on the paper's tetrahedron: the estimators learn the mismatches mu, the shape
# converges and the agents stop. `overrides` takes what `--set` takes; without `out` nothing is
# written and the samples stay in memory.

# %%
result = testbed.run("paper/tetra-estimator", overrides={"sim.duration": 10.0 if QUICK else 60.0})
final = result.summary["final"]
print(f"{result.status}: max |distance error| {final['max_abs_distance_error']:.3g} m, "
      f"max |mu_hat - mu| {final['mu_hat_error']:.3g} m², time to 1 % error {final['time_to_1pct']} s")

# %% [markdown]
# ## 2. Plot its errors
#
# `result.samples` holds the recorded samples as arrays: time (K,) s, distance_errors (K, E) m,
# mu_hat (K, E) m², one column per edge in `edge_names`.

# %%
s = result.samples
assert s is not None
fig, (top, bottom) = plt.subplots(2, 1, sharex=True, figsize=(6, 5))
for k, edge in enumerate(s.edge_names):
    top.semilogy(s.time, np.abs(s.distance_errors[:, k]), label=edge)
    bottom.plot(s.time, s.mu_hat[:, k] if s.mu_hat is not None else np.zeros_like(s.time))
top.set_ylabel("| ||z_k|| - d_k | (m)")
top.legend(ncols=3, fontsize=7)
bottom.set_ylabel("mu_hat_k (m²)")
bottom.set_xlabel("t (s)")
fig.savefig(OUT / "tetra-estimator-errors.png", dpi=120)
plt.close(fig)

# %% [markdown]
# ## 3. A small sweep
#
# How does the damping gain c1 change the time to converge? A sweep file names a base scenario,
# what to vary and what to tabulate (docs/sweeps.md); `run_sweep` is what `testbed sweep` runs.

# %%
sweep_file = OUT / "c1.yaml"
sweep_file.write_text(yaml.safe_dump({
    "name": "tour-c1",
    "base": "paper/tetra-estimator",
    "vary": {"guidance.c1": [0.5, 1.0, 2.0], "initial.seed": [0, 1]},
    "set": {"sim.duration": 10.0 if QUICK else 60.0, "expect": []},
    "metrics": ["final.time_to_1pct", "final.mu_hat_error"],
}))
sweep = run_sweep(sweep_file, out=str(OUT / "sweep"), force=True, workers=1, figure=False)
for row in sweep.table:  # one dict per run: its parameters, status and metrics
    t1 = row["final.time_to_1pct"]
    print(f"c1 = {row['guidance.c1']}, seed {row['initial.seed']}: time to 1 % error "
          + (f"{t1:.2f} s" if t1 is not None else "not reached"))

# %% [markdown]
# ## 4. Compare two runs
#
# The README's pair: a 6 m/s gust on point-mass quadrotors, tracked by INDI (which measures the
# acceleration and cancels the unknown drag) and by plain model inversion. `testbed.compare`
# reads the run directories' summary.json (what `testbed compare DIR...` prints) and writes
# overlaid figures.

# %%
short = {"sim.duration": 5.0} if QUICK else {}
dirs = [testbed.run(f"vehicles/{name}", overrides=short, out=OUT / name, force=True).out_dir
        for name in ("gust-indi", "gust-inversion")]
comparison = testbed.compare(dirs, out=OUT / "compare")
for row in comparison.rows:
    if row.metric.path.startswith("tracking."):
        print(f"{row.metric.label:45s}", "  ".join(f"{v:.3g}" for v in row.values))
print("figures:", ", ".join(str(p) for p in comparison.figures))

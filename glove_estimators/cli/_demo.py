"""``glove-calibrate demo``: the whole story on the built-in simulated glove, in under a minute."""

from __future__ import annotations

import time
from pathlib import Path

import pandas as pd

from .._persistence import save
from ..calibrators import comparison_pipelines
from ..evaluation import RepetitionSplit, compare, paper_coupling_comparison
from ..recordings import write_recording
from ..simulation import simulate_session
from ._commands import fit_calibration, log


def summary_table(table: pd.DataFrame) -> pd.DataFrame:
    """RMSE and maximum error per method, pair and trajectory kind (zero / 25-degree wedge), pooled over motions."""
    table = table.assign(kind=table["motion"].str.split("_").str[0],
                         squared=table["rmse"] ** 2 * table["n"])
    grouped = table.groupby(["kind", "pair", "method"])
    summary = pd.DataFrame({"rmse": (grouped["squared"].sum() / grouped["n"].sum()) ** 0.5,
                            "max_error": grouped["max_error"].max()})
    return summary.unstack("method").round(2)


def run_demo(output_dir, seed=0, layout="cyberglove_22", n_repetitions=5, record=None):
    """Record (or simulate), compare, fit, save and plot; returns the paths written.

    ``record`` is a callable ``(layout, seed, n_repetitions) -> (X, y)``; by
    default the session is simulated directly.
    """
    started = time.monotonic()
    output_dir = Path(output_dir)
    output_dir.mkdir(parents=True, exist_ok=True)
    record = record or (lambda lay, s, n: simulate_session(lay, seed=s, n_repetitions=n))
    X, y = record(layout, seed, n_repetitions)
    recording = write_recording(output_dir / "session.csv", X, y)
    log(f"recorded {len(X)} frames ({len(X) / X.attrs.get('sample_rate_hz', 100.0):.0f} s of glove time), "
        f"saved to {recording}")

    print("\nCross-coupling (paper section 4; % of each sensor's workspace):")
    print(paper_coupling_comparison(X, y).round(1).to_string())

    log("cross-validating the three calibrations over repetitions ...")
    table = compare(comparison_pipelines(), X, y, cv=RepetitionSplit(n_splits=min(5, n_repetitions)))
    print("\nAbduction error on held-out repetitions, degrees (zero = learned trajectories, "
          "wedge = unlearned 25-degree wedge):")
    print(summary_table(table).to_string())
    table.to_csv(output_dir / "comparison.csv", index=False)

    pipeline, info = fit_calibration(X, y, "isosurface", cross_validate=False)
    # The comparison already cross-validated this pipeline: keep its pooled zero-abduction RMSE as the score.
    zero = table[(table["method"] == "isosurface") & table["motion"].str.startswith("zero")]
    pooled = float(((zero["rmse"] ** 2 * zero["n"]).sum() / zero["n"].sum()) ** 0.5)
    info.update(cv_score=-pooled, cv_scorer="neg_zero_abduction_rmse (pooled over the folds)",
                glove_model=X.attrs.get("glove_model"), handedness=X.attrs.get("handedness"), source="demo")
    calibration = save(pipeline, output_dir / "calibration.skops", metadata=info)
    figures = _write_figures(pipeline, X, y, output_dir / "figures")

    print(f"\nDone in {time.monotonic() - started:.1f} s. Written to {output_dir}:")
    print(f"  calibration file   {calibration}   (glove-calibrate inspect {calibration})")
    print(f"  recording          {recording}")
    print(f"  comparison table   {output_dir / 'comparison.csv'}")
    for figure in figures:
        print(f"  figure             {figure}")
    return {"calibration": calibration, "recording": recording, "figures": figures}


def _write_figures(pipeline, X, y, folder):
    try:
        from ..plotting import demo_figures
    except ImportError as error:
        log(f"figures skipped: {error}")
        return []
    folder.mkdir(parents=True, exist_ok=True)
    return demo_figures(pipeline, X, y, folder)

"""
Real data: the vendor's abduction moves with the neighbouring flexion
=====================================================================

The paper's section 4 predicts that a two-point calibration, which reads each
abduction sensor on its own, reports the abduction moving whenever the two
neighbouring fingers flex, because flexing them stretches the sensor. The two
vendor logs in ``../shared/data/cyberglove-dcu/`` hold the joint angles of a
CyberGlove calibrated by the vendor's two-point method during grasps; here the
vendor's per-finger abduction angles are set against the mean MPJ flexion of
the fingers beside them.

The example reads the logs in place (they are not copied) and prints why it
draws nothing where the shared folder is absent, e.g. on a fresh clone.
"""

import os
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

import glove_estimators
from glove_estimators.plotting import save_figure
from glove_estimators.recordings import read_vendor_log

FIGURES = Path(os.environ.get("GLOVE_FIGURES_DIR", "figures"))
# The workplace's shared folder sits beside the checkout; the gallery runs examples without __file__,
# so the checkout is found from the package it holds.
CHECKOUT = Path(glove_estimators.__file__).resolve().parents[1]
SHARED = Path(os.environ.get("GLOVE_SHARED_DIR", CHECKOUT.parent / "shared"))
DATA = SHARED / "data" / "cyberglove-dcu"
#: Each vendor abduction angle and the fingers whose MPJ flexion stretches its sensor.
ABDUCTIONS = {"index_abduction": ("index", "middle"), "middle_abduction": ("middle", "ring"),
              "ring_abduction": ("ring", "pinky")}

logs = sorted(DATA.glob("*.txt")) if DATA.is_dir() else []
if not logs:
    print(f"skipped: the vendor logs are not here ({DATA} is missing; they live beside the checkout in "
          f"shared/data/cyberglove-dcu, or set GLOVE_SHARED_DIR)")
else:
    fig = Figure(figsize=(10.0, 3.4 * len(logs)), layout="constrained")
    axes = fig.subplots(len(logs), 2, squeeze=False)
    for row, path in zip(axes, logs, strict=True):
        angles = read_vendor_log(path)
        seconds = (angles.index - angles.index[0]).total_seconds()
        for abduction, fingers in ABDUCTIONS.items():
            flexion = angles[[f"{f}_mpj" for f in fingers]].abs().mean(axis=1).to_numpy()
            spread = angles[abduction].to_numpy()
            r = np.corrcoef(flexion, spread)[0, 1]
            print(f"{path.name}: {abduction} against the mean |MPJ| of {' and '.join(fingers)}: r = {r:+.2f}, "
                  f"abduction range {np.ptp(spread):.1f} deg over {np.ptp(flexion):.1f} deg of flexion")
            row[0].plot(seconds, spread, linewidth=1, label=abduction)
            row[1].scatter(flexion, spread, s=3, alpha=0.5, label=f"{abduction} (r = {r:+.2f})")
        row[0].plot(seconds, angles[[f"{f}_mpj" for f in ("index", "middle", "ring", "pinky")]].abs().mean(axis=1),
                    color="0.4", linestyle="--", linewidth=1, label="mean |MPJ| flexion")
        row[0].set(title=path.name, xlabel="time (s)", ylabel="degrees")
        row[1].set(title="vendor abduction against neighbouring flexion", xlabel="mean |MPJ| of the neighbours (deg)",
                   ylabel="vendor abduction (deg)")
        for ax in row:
            ax.legend(fontsize=7)
    print("wrote", save_figure(fig, FIGURES / "vendor_abduction_coupling.png"))

# %%
# During a grasp the fingers close together, so their true abduction stays
# near zero; a calibration that saw only the abduction sensor reports it
# moving with the flexion instead, which is the error the isosurface removes.

#!/usr/bin/python3
"""What a study's start-ups cost and where they end, a row per rate (markdown).

    startup_study_table.py STUDY_FOLDER

Reads every finished start-up file (startup_g*.h5 with status finished) of the study's samples:
their wall seconds, contact events, CVODE steps and linear-solver setups (and the share of the
wall time spent in setups), and sigma/(G0 gamma) at the last strain, as the mean over packings
with its standard error. Times are those each run stored: a run that shared its core counts what
it took. Needs Debian's h5py.
"""
import glob
import os
import sys

import h5py
import numpy as np


def main(argv):
    if len(argv) != 1 or not os.path.isdir(argv[0]):
        sys.exit(__doc__)
    rows = {}
    for path in sorted(glob.glob(os.path.join(argv[0], "*", "s*", "startup_g*.h5"))):
        try:
            f = h5py.File(path, "r")
        except OSError:  # a run in progress holds its file open for writing
            continue
        with f:
            g = f["startup"]
            if g.attrs["status"] != "finished":
                continue
            s = f["solver"].attrs
            r = rows.setdefault(float(g.attrs["gamma_dot"]), [])
            r.append(dict(
                gamma_max=float(g.attrs["gamma_max"]), wall=float(g.attrs["wall_seconds"]),
                events=len(f["events"]["t"]), steps=int(s["steps"]), setups=int(s["linear_setups"]),
                setup_share=float(s["setup_seconds"]) / float(g.attrs["wall_seconds"]),
                end=float(g["sigma_over_G0_gamma"][-1])))
    print("| γ̇ | to γ | runs | wall (s): median, max | events (median) | steps (median) | "
          "setups (median) | share of wall in setups | σ/(G0γ) at the end |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for rate in sorted(rows, reverse=True):
        r = rows[rate]

        def med(k):
            return np.median([x[k] for x in r])
        ends = np.array([x["end"] for x in r])
        se = ends.std(ddof=1) / np.sqrt(len(ends)) if len(ends) > 1 else np.nan
        print(f"| {rate:.0e} | {r[0]['gamma_max']:g} | {len(r)} | {med('wall'):.0f}, "
              f"{max(x['wall'] for x in r):.0f} | {med('events'):.0f} | {med('steps'):.0f} | "
              f"{med('setups'):.0f} | {med('setup_share'):.2f} | {ends.mean():.3f} ± {se:.3f} |")


if __name__ == "__main__":
    main(sys.argv[1:])

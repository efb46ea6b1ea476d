#!/usr/bin/python3
"""How much of a run's contact-event work involves the packing's rattlers.

For each run file (relaxation, start-up, ... with contact events) and the packing it started from:
the crossings in its event log, those with a disk that is a rattler of the packing (fewer than
three contacts, removed recursively, as `jamrheo info` counts them), those inside grazing
episodes, and the run's steps, setups and restarts. Prints a Markdown table.

Usage: PYTHONPATH=build/python /usr/bin/python3 benchmarks/rattler_events.py PACKING RUN [PACKING RUN ...]
"""
import sys

import h5py
import numpy as np

import jamrheo


def row(packing, run):
    rattler = np.asarray(jamrheo.read(packing).rattlers, bool)
    with h5py.File(run, "r") as f:
        i, j = f["events/i"][()], f["events/j"][()]
        graze = f["events/graze"][()].astype(bool)
        solver = dict(f["solver"].attrs)
    with_rattler = rattler[i] | rattler[j]
    n = max(len(i), 1)
    return (f"| `{run}` | {len(rattler)} | {rattler.sum()} | {len(i)} | {with_rattler.sum()} ({100 * with_rattler.sum() / n:.0f} %) "
            f"| {graze.sum()} | {(graze & with_rattler).sum()} | {solver['steps']} | {solver['linear_setups']} "
            f"| {solver['restarts']} |")


def main(args):
    if len(args) < 2 or len(args) % 2:
        sys.exit(__doc__)
    print("| run | N | rattlers | crossings | with a rattler | in grazing episodes | grazing, with a rattler "
          "| steps | setups | restarts |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for k in range(0, len(args), 2):
        print(row(args[k], args[k + 1]))


if __name__ == "__main__":
    main(sys.argv[1:])

#!/usr/bin/python3
"""How close a study's cost estimate came: the hours per sample that `ensemble --dry-run` predicted
before the study ran (its cost_estimate.md table) against the seconds the finished samples'
markers record, per condition and in total.

Usage: cost_accuracy.py COST_ESTIMATE.md STUDY_FOLDER
Prints a Markdown table: condition, samples done, predicted and measured seconds per sample (mean
over the done samples), their ratio, and the measured protocol seconds summed over the samples
(so that a start-up condition shows where its time went). The markers' seconds are wall times of
one worker; with several workers on a machine they include the slow-down of sharing it.
"""
import glob
import os
import re
import sys
import tomllib


def predicted(md):
    """condition -> predicted seconds per sample, from the dry run's condition table."""
    out = {}
    for line in open(md):
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) == 7 and re.match(r"N\d+_p", cells[0]):
            try:
                out[cells[0]] = float(cells[5]) * 3600.0
            except ValueError:
                pass
    return out


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    pred = predicted(sys.argv[1])
    if not pred:
        sys.exit(f"{sys.argv[1]}: no condition table of a dry run")
    rows, tot_p, tot_m = [], 0.0, 0.0
    for cond in sorted(pred, key=lambda c: (-pred[c], c)):
        secs, protos = [], {}
        for done in sorted(glob.glob(os.path.join(sys.argv[2], cond, "s*", "done"))):
            m = tomllib.load(open(done, "rb"))
            if m.get("status") != "done":
                continue
            ps = m.get("protocol_seconds", {})
            secs.append(sum(ps.values()) if ps else m["seconds"])
            for k, v in ps.items():
                protos[k] = protos.get(k, 0.0) + v
        if not secs:
            continue
        mean = sum(secs) / len(secs)
        tot_p += pred[cond] * len(secs)
        tot_m += sum(secs)
        detail = ", ".join(f"{k} {v:.0f}" for k, v in sorted(protos.items(), key=lambda kv: -kv[1])[:4])
        rows.append(f"| {cond} | {len(secs)} | {pred[cond]:.1f} | {mean:.1f} | {mean / pred[cond]:.2f} | {detail} |")
    print("| condition | samples done | predicted s / sample | measured s / sample | measured / predicted | "
          "measured s by protocol (largest 4) |")
    print("| --- | --- | --- | --- | --- | --- |")
    print("\n".join(rows))
    if tot_p > 0:
        print(f"\nover the done samples: predicted {tot_p / 3600:.2f} core-h, measured {tot_m / 3600:.2f} core-h "
              f"(measured / predicted {tot_m / tot_p:.2f})")


if __name__ == "__main__":
    main()

#!/usr/bin/python3
"""Bad values for every key of every subcommand, generated from the key tables (`jamrheo keys`).

bad_input_catalogue.py JAMRHEO

For each key: its range's ends are accepted (the run is then stopped by a missing input, exit 3,
so nothing is computed); just past each end, NaN, +inf, -inf, a huge value and a value of the
wrong type are refused. A refusal is exit 2, one line on stderr naming the key, no crash, and
nothing written. A key added to a table is covered without being listed here. The flags that
are not protocol keys (modulus --dgamma, ensemble --workers, analyze --deltas) are listed at the end.
"""
import json
import math
import os
import subprocess
import sys
import tempfile

J = os.path.abspath(sys.argv[1])
T = tempfile.mkdtemp()
fails = []
checked = 0


def run(args):
    return subprocess.run([J] + args, cwd=T, capture_output=True, text=True, timeout=120)


def listing():
    out = set()
    for root, dirs, files in os.walk(T):
        for f in files + dirs:
            out.add(os.path.relpath(os.path.join(root, f), T))
    return out


def prepare_inputs():
    r = run(["prepare", "--N", "16", "--pressure", "1e-2", "-o", "pk.h5"])
    assert r.returncode == 0, r.stderr
    r = run(["relax", "pk.h5", "--gamma0", "1e-4", "--t-end", "10", "-o", "run.h5"])
    assert r.returncode == 0, r.stderr


def command_line(command, flag, value, inputs_exist):
    """The command with one key set; `inputs_exist` False points it at missing inputs."""
    pk = "pk.h5" if inputs_exist else "missing.h5"
    if command == "prepare":
        return ["prepare", flag, value, "-o", "out.h5" if inputs_exist else "no/such/folder/out.h5"]
    if command == "events":
        return ["events", "run.h5" if inputs_exist else "missing.h5", flag, value]
    if command == "draw":
        return ["draw", pk, flag, value, "-o", "out.png"]
    if command == "analyze":
        return ["analyze", "no-such-study", flag, value, "-o", "an"]
    return [command, pk, flag, value, "-o", "out.h5"]


def nudge(x, up):
    """A number just past x (up or down), representable and distinct from it."""
    if x == 0:
        return 1e-9 if up else -1e-9
    f = 1 + 1e-6 if (x > 0) == up else 1 - 1e-6
    return x * f


def fmt_value(x, integer):
    if integer:
        return str(int(math.floor(x)) if x < 0 else int(math.ceil(x)))
    return repr(float(x))


def refused(command, key, flag, value, why):
    global checked
    checked += 1
    before = listing()
    r = run(command_line(command, flag, value, True))
    after = listing()
    err = [l for l in r.stderr.splitlines() if l.strip()]
    what = f"{command} {flag} {value!r} ({why})"
    if r.returncode != 2:
        fails.append(f"{what}: exit {r.returncode}, want 2; stderr: {r.stderr.strip()[:300]}")
    elif len(err) != 1:
        fails.append(f"{what}: {len(err)} lines on stderr, want 1: {r.stderr.strip()[:300]}")
    elif key not in err[0] and flag not in err[0]:
        fails.append(f"{what}: the message does not name the key: {err[0]}")
    if after != before:
        fails.append(f"{what}: wrote {sorted(after - before)}")


def accepted(command, key, flag, value, why):
    global checked
    checked += 1
    r = run(command_line(command, flag, value, False))
    what = f"{command} {flag} {value!r} ({why})"
    named = f"{key} = '{value}'" in r.stderr
    if r.returncode not in (0, 3) and not (r.returncode == 2 and not named):
        fails.append(f"{what}: exit {r.returncode}; stderr: {r.stderr.strip()[:300]}")
    elif r.returncode == 2 and named:
        fails.append(f"{what}: refused: {r.stderr.strip()[:300]}")


prepare_inputs()
tables = [json.loads(l) for l in run(["keys"]).stdout.splitlines()]
assert len(tables) > 100, "jamrheo keys listed too few keys"
for s in tables:
    c, k, flag, t = s["command"], s["key"], s["flag"], s["type"]
    if t in ("INT", "FLOAT"):
        integer = t == "INT"
        lo, hi = s["min"], s["max"]
        if lo is not None:
            if s["min_exclusive"]:
                refused(c, k, flag, fmt_value(lo, integer), "the excluded lower end")
                accepted(c, k, flag, fmt_value(nudge(lo, True), integer) if not integer else str(int(lo) + 1),
                         "just inside the excluded lower end")
            else:
                accepted(c, k, flag, fmt_value(lo, integer), "the lower end")
                refused(c, k, flag, str(int(lo) - 1) if integer else fmt_value(nudge(lo, False), False),
                        "just below the range")
        if hi is not None:
            accepted(c, k, flag, fmt_value(hi, integer), "the upper end")
            refused(c, k, flag, str(int(hi) + 1) if integer else fmt_value(nudge(hi, True), False),
                    "just above the range")
            if integer or hi < 1e299:
                refused(c, k, flag, "1e300" if not integer else "9" * 30, "a huge value")
        for v in ("nan", "inf", "-inf", "1e400", "ten"):
            refused(c, k, flag, v, "not a finite number")
        if integer:
            refused(c, k, flag, "1.5", "not an integer")
    elif t == "BOOL":
        refused(c, k, flag, "maybe", "not a boolean")
    elif t == "TEXT" and not (c == "draw" and k == "events"):
        refused(c, k, flag, "no-such-choice", "not one of its values")

# Flags that are not protocol keys.
for args, why in [
    (["modulus", "pk.h5", "--dgamma", "0"], "dgamma below its range"),
    (["modulus", "pk.h5", "--dgamma", "nan"], "dgamma NaN"),
    (["modulus", "pk.h5", "--dgamma", "1"], "dgamma above its range"),
    (["ensemble", "study.toml", "-o", "st", "--workers", "-1"], "workers below its range"),
    (["ensemble", "study.toml", "-o", "st", "--workers", "many"], "workers not an integer"),
    (["analyze", "no-such-study", "--deltas", "0"], "a delta below its range"),
    (["analyze", "no-such-study", "--deltas", "nan"], "a delta NaN"),
]:
    checked += 1
    before = listing()
    r = run(args)
    err = [l for l in r.stderr.splitlines() if l.strip()]
    if r.returncode != 2 or listing() != before:
        fails.append(f"{' '.join(args)} ({why}): exit {r.returncode}, stderr {r.stderr.strip()[:200]}")

for f in fails:
    print("FAIL:", f)
print(f"{checked - len(fails)} of {checked} bad-input cases as documented ({len(tables)} keys)")
sys.exit(1 if fails else 0)

#!/usr/bin/python3
"""Work-precision benchmark of `jamrheo relax`: CVODE at several rtol and velocity Verlet at
several dt on one packing, each compared with a tight CVODE reference, in one run.

Prints a Markdown table (wall time, steps, RHS evaluations, linear-solver setups, max relative
error of G_r over the outputs) and the speed ratios against Verlet at equal or better accuracy,
and draws the work-precision diagram.

    /usr/bin/python3 benchmarks/work_precision.py --jamrheo build/jamrheo --out out/bench
"""
import argparse
import os
import subprocess
import sys

import h5py
import numpy as np


def run(jamrheo, packing, out, args):
    cmd = [jamrheo, "relax", packing, "-o", out, "--overwrite"] + args
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    with h5py.File(out) as f:
        s = dict(f["/solver"].attrs)
        r = {
            "t": f["/relax/t"][:],
            "G": f["/relax/G_r"][:],
            "wall": float(f["/relax"].attrs["wall_seconds"]),
            "events": len(f["/events/t"]),
            "steps": int(s["verlet_steps"]) or int(s["steps"]),
            "rhs": int(s["rhs_evals"]),
            "setups": int(s["linear_setups"]),
            "restarts": int(s["restarts"]),
        }
    return r


def max_rel_err(r, ref):
    assert np.array_equal(r["t"], ref["t"]), "output times differ"
    k = slice(1, None)  # t = 0 is the affine response, identical by construction
    return float(np.max(np.abs(r["G"][k] - ref["G"][k]) / np.abs(ref["G"][k])))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--jamrheo", default="build/jamrheo")
    ap.add_argument("--out", default="out/bench")
    ap.add_argument("--N", type=int, default=1024)
    ap.add_argument("--pressure", default="1e-3")
    ap.add_argument("--seed", default="1")
    ap.add_argument("--gamma0", default="1e-6")
    ap.add_argument("--t-end", default="1e5")
    ap.add_argument("--rtols", default="1e-4,1e-5,1e-6,1e-7,1e-8,1e-9")
    ap.add_argument("--ref-rtol", default="1e-10")
    ap.add_argument("--check-rtol", default="1e-11", help="a second reference, to state the reference's own error")
    ap.add_argument("--dts", default="0.03,0.01", help="Verlet time steps")
    ap.add_argument("--extra", default="", help="more relax flags for every run, space separated")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    packing = os.path.join(a.out, f"packing_N{a.N}_p{a.pressure}.h5")
    if not os.path.exists(packing):
        subprocess.run([a.jamrheo, "prepare", "--N", str(a.N), "--pressure", a.pressure, "--seed", a.seed, "-o",
                        packing], check=True, stdout=subprocess.DEVNULL)
    common = ["--gamma0", a.gamma0, "--t-end", a.t_end] + (a.extra.split() if a.extra else [])
    tag = f"g{a.gamma0}_t{a.t_end}"
    ref = run(a.jamrheo, packing, os.path.join(a.out, f"ref_{tag}.h5"), common + ["--rtol", a.ref_rtol])
    rows = []
    if a.check_rtol:
        chk = run(a.jamrheo, packing, os.path.join(a.out, f"check_{tag}.h5"), common + ["--rtol", a.check_rtol])
        rows.append(("cvode", f"rtol {a.check_rtol} (check of the reference)", chk, max_rel_err(chk, ref)))
    for rt in a.rtols.split(","):
        r = run(a.jamrheo, packing, os.path.join(a.out, f"cvode_{rt}_{tag}.h5"), common + ["--rtol", rt])
        rows.append(("cvode", f"rtol {rt}", r, max_rel_err(r, ref)))
    for dt in a.dts.split(","):
        if not dt:
            continue
        r = run(a.jamrheo, packing, os.path.join(a.out, f"verlet_{dt}_{tag}.h5"),
                common + ["--integrator", "verlet", "--dt", dt])
        rows.append(("verlet", f"dt {dt}", r, max_rel_err(r, ref)))

    lines = [f"Work-precision, N = {a.N}, p = {a.pressure}, gamma0 = {a.gamma0}, t_end = {a.t_end}, "
             f"reference CVODE rtol {a.ref_rtol} ({ref['wall']:.2f} s, {ref['events']} contact events)", "",
             "| integrator | setting | wall (s) | steps | RHS evals | setups | restarts | events | max rel. error of G_r |",
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for kind, setting, r, err in rows:
        lines.append(f"| {kind} | {setting} | {r['wall']:.2f} | {r['steps']} | {r['rhs']} | "
                     f"{r['setups'] if kind == 'cvode' else '-'} | {r['restarts'] if kind == 'cvode' else '-'} | "
                     f"{r['events'] if kind == 'cvode' else '-'} | {err:.2e} |")
    lines.append("")
    cv = [(r, e) for k, s, r, e in rows if k == "cvode" and "check" not in s]
    for k, s, r, e in rows:
        if k != "verlet":
            continue
        ok = [(rc, ec) for rc, ec in cv if ec <= e]
        if ok:
            best = min(ok, key=lambda x: x[0]["wall"])
            lines.append(f"Verlet {s}: error {e:.2e} in {r['wall']:.1f} s; the fastest CVODE run at equal or better "
                         f"accuracy ({best[1]:.2e}) took {best[0]['wall']:.2f} s: {r['wall'] / best[0]['wall']:.0f}x faster")
    text = "\n".join(lines)
    print(text)
    with open(os.path.join(a.out, f"work_precision_{tag}.md"), "w") as f:
        f.write(text + "\n")
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(figsize=(5.5, 4))
        for kind, marker in (("cvode", "o-"), ("verlet", "s--")):
            pts = [(e, r["wall"], s) for k, s, r, e in rows if k == kind and "check" not in s]
            if pts:
                ax.loglog([p[0] for p in pts], [p[1] for p in pts], marker, label=kind.upper() if kind == "cvode"
                          else "velocity Verlet")
                for e, w, s in pts:
                    ax.annotate(s.split()[-1], (e, w), textcoords="offset points", xytext=(4, 4), fontsize=7)
        ax.set_xlabel(r"max relative error of $G_r(t)$")
        ax.set_ylabel("wall time (s), one core")
        ax.set_title(f"N = {a.N}, p = {a.pressure}, $\\gamma_0$ = {a.gamma0}, $t_{{end}}$ = {a.t_end}", fontsize=9)
        ax.legend()
        ax.grid(True, which="both", alpha=0.3)
        fig.tight_layout()
        png = os.path.join(a.out, f"work_precision_{tag}.png")
        fig.savefig(png, dpi=150)
        print(f"\nwrote {png}")
    except ImportError:
        print("matplotlib not found: no plot (use /usr/bin/python3)", file=sys.stderr)


if __name__ == "__main__":
    main()

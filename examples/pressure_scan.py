#!/usr/bin/python3
"""A pressure scan from Python: G0 and tau* of N = 256 harmonic packings against pressure.

    PYTHONPATH=build/python /usr/bin/python3 examples/pressure_scan.py [-o examples/pressure_scan.png]

For each pressure a few packings are prepared and relaxed after a step strain gamma0 = 1e-6,
in parallel threads (a run releases the GIL). tau*_1 here is a per-packing relaxation time: the
time at which the packing's own G_r falls to (1 + delta_tau) times its final value, delta_tau the
analysis default (1/e; `jamrheo analyze --delta-tau`). It is not the paper's tau*, which is read
off the ensemble mean <G_r> (`jamrheo ensemble` and `analyze`); its mean over packings is a
different observable. The lines are guides (G0 ~ p^1/2, tau ~ 1/p), not fits.
"""
import argparse
import time
from concurrent.futures import ThreadPoolExecutor

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import jamrheo  # noqa: E402

ap = argparse.ArgumentParser(description=__doc__.splitlines()[1])
ap.add_argument("-o", "--output", default="examples/pressure_scan.png")
ap.add_argument("--packings", type=int, default=8, help="packings per pressure")
ap.add_argument("--workers", type=int, default=2, help="threads")
args = ap.parse_args()

delta_tau = float(next(k["default"] for k in jamrheo.keys("analyze") if k["key"] == "delta_tau"))
pressures = [1e-4, 3e-4, 1e-3, 3e-3, 1e-2]


def tau_star(run):
    """The first time G_r(t) falls to (1 + delta_tau) G_r(end), interpolated in log t (NaN: not reached)."""
    t, R = run.t, run.G_r / run.G_r[-1] - 1.0
    ok = np.flatnonzero((t > 0) & (R <= delta_tau))
    if len(ok) == 0 or ok[0] == 0:
        return np.nan
    k = ok[0]
    lt = np.interp(np.log(delta_tau), np.log([R[k], R[k - 1]]), np.log([t[k], t[k - 1]]))
    return float(np.exp(lt))


def one(job):
    p, seed = job
    packing = jamrheo.prepare(N=256, pressure=p, seed=seed)
    run = jamrheo.relax(packing, gamma0=1e-6, t_end=min(1e6, 100 / p), stop_when_relaxed=True)
    return p, packing.G0, tau_star(run), run


start = time.monotonic()
jobs = [(p, seed) for p in pressures for seed in range(1, args.packings + 1)]
with ThreadPoolExecutor(args.workers) as pool:
    results = list(pool.map(one, jobs))
wall = time.monotonic() - start

fig, (a, b, c) = plt.subplots(1, 3, figsize=(12, 3.6))
G0 = {p: [r[1] for r in results if r[0] == p] for p in pressures}
tau = {p: [r[2] for r in results if r[0] == p] for p in pressures}
P = np.array(pressures)
mG0 = np.array([np.mean(G0[p]) for p in pressures])
mtau = np.array([np.nanmean(tau[p]) for p in pressures])
for p in pressures:
    a.loglog([p] * len(G0[p]), G0[p], "o", color="0.7", ms=4)
    b.loglog([p] * len(tau[p]), tau[p], "o", color="0.7", ms=4)
a.loglog(P, mG0, "s-", color="C0", label="mean of the packings")
a.loglog(P, mG0[2] * np.sqrt(P / P[2]), "k--", lw=0.8, label=r"$\propto p^{1/2}$ (guide)")
a.set(xlabel="p [k0]", ylabel=r"$G_0$ (Hessian) [k0]", title="N = 256, harmonic")
a.legend(fontsize=8)
b.loglog(P, mtau, "s-", color="C1", label="mean of the packings")
b.loglog(P, mtau[2] * (P[2] / P), "k--", lw=0.8, label=r"$\propto p^{-1}$ (guide)")
b.set(xlabel="p [k0]", ylabel=r"$\tau^*_1$ [$\tau_0$] (per packing)",
      title=rf"$G_r(\tau^*_1) = (1 + {delta_tau:.3f})\, G_r(\mathrm{{end}})$")
b.legend(fontsize=8)
for k, p in enumerate(pressures):
    r = next(x[3] for x in results if x[0] == p)
    m = r.t > 0
    c.loglog(r.t[m], r.G_r[m] / r.G_r[-1] - 1, color=plt.cm.viridis(k / (len(pressures) - 1)), label=f"p = {p:g}")
c.axhline(delta_tau, color="k", ls=":", lw=0.8)
c.set(xlabel=r"t [$\tau_0$]", ylabel=r"$G_r / G_r(\mathrm{end}) - 1$", title="one packing per pressure", ylim=(1e-3, None))
c.legend(fontsize=7)
fig.suptitle(f"jamrheo from Python: {len(jobs)} packings prepared and relaxed in {wall:.0f} s "
             f"({args.workers} threads)", fontsize=9)
fig.tight_layout()
fig.savefig(args.output, dpi=120)
print(f"{len(jobs)} packings at N = 256, {len(pressures)} pressures, {args.workers} threads: {wall:.1f} s")
for p in pressures:
    print(f"  p = {p:8.1e}  G0 = {np.mean(G0[p]):.4e}  mean tau*_1 = {np.nanmean(tau[p]):.4e}  ({len(G0[p])} packings)")
print(f"wrote {args.output}")

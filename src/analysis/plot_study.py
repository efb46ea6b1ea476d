#!/usr/bin/python3
"""The paper's figures (Boschan et al. 2016, Figs. 2-8) from a `jamrheo analyze` file.

Usage: plot_study.py analysis.h5 -o OUTDIR
Writes fig2_relaxation, fig3_collapses, fig4_quasistatic, fig5_softening, fig6_hertz,
fig7_contact_changes and fig8_startup, each as PNG and PDF; a figure whose data the study does
not have is skipped with a note. Needs Debian's python3-h5py, python3-numpy, python3-matplotlib.
"""
import argparse
import os
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def load(path):
    f = h5py.File(path, "r")
    if f.attrs.get("schema") != "jamrheo/analysis":
        sys.exit(f"{path}: not a jamrheo analysis file (schema {f.attrs.get('schema')!r})")
    c = f["/conditions"]
    conds = []
    for k in range(len(c["N"])):
        name = f"N{int(c['N'][k])}_p{c['pressure'][k]:.3e}_a{c['alpha'][k]:g}"
        conds.append(dict(
            k=k, name=name, N=int(c["N"][k]), p=float(c["pressure"][k]), alpha=float(c["alpha"][k]),
            G0=float(c["G0"][k]), tau=float(c["tau_star"][k]), tau_se=float(c["tau_star_se"][k]),
            G0_se=float(c["G0_se"][k]), gd=c["gamma_dagger"][k, :], gd_se=c["gamma_dagger_se"][k, :],
            g=f["/condition/" + name] if ("/condition/" + name) in f else None))
    ex = {}
    e = f["/exponents"]
    for k in range(len(e["value"])):
        ex[e.attrs[f"e{k}_name"]] = (float(e["value"][k]), float(e["se"][k]))
    return f, conds, list(c["deltas"][:]), ex


def exponent(ex, name, fallback):
    v = ex.get(name, (np.nan, np.nan))[0]
    return v if np.isfinite(v) else fallback


def save(fig, out, name):
    for ext in ("png", "pdf"):
        fig.savefig(os.path.join(out, f"{name}.{ext}"), dpi=150, bbox_inches="tight")
    plt.close(fig)
    print(f"wrote {os.path.join(out, name)}.png/.pdf")


def colours(n):
    return plt.cm.viridis(np.linspace(0.0, 0.9, max(n, 1)))


def band(ax, x, y, se, **kw):
    line, = ax.plot(x, y, **kw)
    se = np.nan_to_num(se)
    lo, hi = y - se, y + se
    ok = (lo > 0) & (hi > 0)
    ax.fill_between(x[ok], lo[ok], hi[ok], color=line.get_color(), alpha=0.25, lw=0)
    return line


def harmonic_largest_N(conds, alpha=2.0):
    cs = [c for c in conds if c["alpha"] == alpha]
    if not cs:
        return []
    n = max(c["N"] for c in cs)
    return sorted([c for c in cs if c["N"] == n], key=lambda c: -c["p"])


def with_data(conds, group, alpha=2.0):
    """The conditions at the largest N of this alpha that have averages of `group`."""
    return [c for c in harmonic_largest_N(conds, alpha) if c["g"] is not None and group in c["g"]]


def fig2(conds, out):
    cs = with_data(conds, "relax")
    if not cs:
        return print("fig2: no relaxation data; skipped")
    fig, ax = plt.subplots(figsize=(5, 4))
    for c, col in zip(cs, colours(len(cs))):
        r = c["g"]["relax"]
        band(ax, r["t"][:], r["G_r"][:] / c["G0"], r["G_r_se"][:] / c["G0"], color=col, label=f"p = {c['p']:.2g}")
    ax.axhline(1.0, color="k", lw=0.8, ls="--")
    ax.set(xscale="log", yscale="log", xlabel=r"$t/\tau_0$", ylabel=r"$G_r(t)/G_0$",
           title=f"Stress relaxation, N = {cs[0]['N']} (cf. Fig. 2)")
    ax.legend(fontsize=8)
    save(fig, out, "fig2_relaxation")


def fig3(conds, ex, out):
    cs = [c for c in conds if c["alpha"] == 2.0]
    if not cs:
        return print("fig3: no harmonic conditions; skipped")
    mu = exponent(ex, "G0 finite-size collapse", 0.5)
    lam = exponent(ex, "tau* finite-size collapse", 1.13)
    theta = exponent(ex, "theta: R = G_r / G0 against s = t / tau* (the paper's)", mu / lam)
    Ns = sorted({c["N"] for c in cs})
    col = dict(zip(Ns, colours(len(Ns))))
    fig, axs = plt.subplots(1, 3, figsize=(14, 4))
    for N in Ns:
        sub = sorted([c for c in cs if c["N"] == N], key=lambda c: c["p"])
        x = np.array([c["p"] * N * N for c in sub])
        axs[0].errorbar(x, [c["G0"] * N ** (2 * mu) for c in sub], yerr=[c["G0_se"] * N ** (2 * mu) for c in sub],
                        fmt="o-", color=col[N], label=f"N = {N}", ms=4)
        # tau* is known only where relaxation ran; matplotlib's errorbar refuses all-NaN errors.
        tau = np.array([c["tau"] / N ** (2 * lam) for c in sub])
        if np.any(np.isfinite(tau)):
            tau_se = np.nan_to_num([c["tau_se"] / N ** (2 * lam) for c in sub])
            axs[1].errorbar(x, tau, yerr=tau_se, fmt="s-", color=col[N], label=f"N = {N}", ms=4)
    axs[0].set(xscale="log", yscale="log", xlabel=r"$pN^2$", ylabel=fr"$G_0 N^{{2\mu}}$, $\mu$ = {mu:.3f}",
               title="(a) G0 collapse (cf. Fig. 3a)")
    axs[1].set(xscale="log", yscale="log", xlabel=r"$pN^2$", ylabel=fr"$\tau^*/N^{{2\lambda}}$, $\lambda$ = {lam:.3f}",
               title=r"(b) $\tau^*$ collapse (cf. Fig. 3b)")
    allc = colours(len(cs))
    smin, smax = np.inf, 0
    for c, cc in zip(sorted(cs, key=lambda c: (c["N"], -c["p"])), allc):
        if c["g"] is None or "relax" not in c["g"] or not np.isfinite(c["tau"]):
            continue
        t, G = c["g"]["relax"]["t"][:], c["g"]["relax"]["G_r"][:]
        keep = t >= 10.0
        s = t[keep] / c["tau"]
        axs[2].plot(s, G[keep] / c["G0"], color=cc, lw=1, label=f"N={c['N']}, p={c['p']:.1g}")
        if len(s):
            smin, smax = min(smin, s.min()), max(smax, s.max())
    if np.isfinite(smin):
        ss = np.logspace(np.log10(smin), np.log10(min(smax, 0.3)), 20)
        axs[2].plot(ss, 0.5 * ss ** (-theta), "k--", lw=1, label=fr"slope $-\theta$ = {-theta:.2f}")
    axs[2].set(xscale="log", yscale="log", xlabel=r"$t/\tau^*$", ylabel=r"$G_r/G_0$",
               title=r"(c) master curve, $t \geq 10\tau_0$ (cf. Fig. 3c)")
    for a in axs:
        a.legend(fontsize=6)
    save(fig, out, "fig3_collapses")


def quasistatic_panel(ax, cs, xscale_power, label):
    for c, col in zip(cs, colours(len(cs))):
        q = c["g"]["quasistatic"]
        g = q["gamma"][:]
        band(ax, g / c["p"] ** xscale_power, q["sigma_over_gamma"][:] / c["G0"], q["sigma_over_gamma_se"][:] / c["G0"],
             color=col, label=f"p = {c['p']:.2g}")
    ax.set(xscale="log", yscale="log", xlabel=label, ylabel=r"$\sigma/(G_0\gamma)$")
    ax.legend(fontsize=7, loc="lower left")


def softening_inset(ax, cs, deltas, power):
    ins = ax.inset_axes([0.62, 0.58, 0.35, 0.38])
    p = np.array([c["p"] for c in cs])
    for d, (dl, col) in enumerate(zip(deltas, plt.cm.plasma(np.linspace(0, 0.8, len(deltas))))):
        y = np.array([c["gd"][d] for c in cs])
        e = np.array([c["gd_se"][d] for c in cs])
        ins.errorbar(p, y, yerr=np.nan_to_num(e), fmt="o", ms=3, color=col, label=fr"$\Delta$={dl:g}")
        ok = np.isfinite(y) & (y > 0)
        if ok.sum() >= 2:
            b, a = np.polyfit(np.log(p[ok]), np.log(y[ok]), 1)
            ins.plot(p[ok], np.exp(a) * p[ok] ** b, "--", color=col, lw=0.8)
    ins.set(xscale="log", yscale="log")
    ins.set_xlabel("p", fontsize=7)
    ins.set_ylabel(r"$\gamma^\dagger$", fontsize=7)
    ins.tick_params(labelsize=6)
    ins.legend(fontsize=5)


def fig4_5(conds, deltas, out):
    cs = with_data(conds, "quasistatic")
    if not cs:
        return print("fig4/5: no quasistatic data; skipped")
    fig, ax = plt.subplots(figsize=(5, 4))
    for c, col in zip(cs, colours(len(cs))):
        q = c["g"]["quasistatic"]
        g = q["gamma"][:]
        ax.plot(g, q["sigma_over_gamma"][:] * g, color=col, label=f"p = {c['p']:.2g}")
        ax.plot(g, c["G0"] * g, color=col, ls=":", lw=0.8)
    ax.set(xscale="log", yscale="log", xlabel=r"$\gamma$", ylabel=r"$\sigma - \sigma(0)$",
           title=f"Quasistatic shear, N = {cs[0]['N']} (cf. Fig. 4; dotted: Hooke)")
    ax.legend(fontsize=7)
    save(fig, out, "fig4_quasistatic")
    fig, ax = plt.subplots(figsize=(6, 4.5))
    quasistatic_panel(ax, cs, 1.0, r"$\gamma/p$")
    ax.set_title(f"Softening, harmonic, N = {cs[0]['N']} (cf. Fig. 5)")
    softening_inset(ax, cs, deltas, 1.0)
    save(fig, out, "fig5_softening")


def fig6(conds, deltas, out):
    cs = with_data(conds, "quasistatic", 2.5)
    if not cs:
        return print("fig6: no Hertzian quasistatic data; skipped")
    fig, ax = plt.subplots(figsize=(6, 4.5))
    quasistatic_panel(ax, cs, 2.0 / 3.0, r"$\gamma/p^{2/3}$")
    ax.set_title(f"Softening, Hertzian, N = {cs[0]['N']} (cf. Fig. 6)")
    softening_inset(ax, cs, deltas, 2.0 / 3.0)
    save(fig, out, "fig6_hertz")


def fig7(conds, ex, out):
    cs = [c for c in conds if c["alpha"] == 2.0 and c["g"] is not None and "quasistatic" in c["g"]]
    if not cs:
        return print("fig7: no quasistatic data; skipped")
    tau = exponent(ex, "contact-change density collapse", 0.5)
    fig, axs = plt.subplots(1, 3, figsize=(14, 4))
    ps = sorted({c["p"] for c in cs})
    pmid = ps[len(ps) // 2]
    byN = sorted([c for c in cs if c["p"] == pmid], key=lambda c: c["N"])
    for c, col in zip(byN, colours(len(byN))):
        q = c["g"]["quasistatic"]
        band(axs[0], q["n_cc_gamma"][:], q["n_cc"][:], q["n_cc_se"][:], color=col, label=f"N = {c['N']}")
    axs[0].set(xscale="log", yscale="log", xlabel=r"$\gamma$", ylabel=r"$n_{cc}$", title=f"(a) p = {pmid:.2g} (cf. Fig. 7a)")
    big = harmonic_largest_N(cs)
    for c, col in zip(big, colours(len(big))):
        q = c["g"]["quasistatic"]
        g = q["n_cc_gamma"][:]
        band(axs[1], g, q["n_cc"][:], q["n_cc_se"][:], color=col, label=f"p = {c['p']:.2g}")
        axs[1].plot(g, q["n_make"][:], color=col, ls=":", lw=0.8)
        axs[1].plot(g, q["n_break"][:], color=col, ls="--", lw=0.8)
    axs[1].set(xscale="log", yscale="log", xlabel=r"$\gamma$", ylabel=r"$n_{cc}$ (dotted: makes, dashed: breaks)",
               title=f"(b) N = {big[0]['N']} (cf. Fig. 7b)")
    ymin, ymax = np.inf, 0
    for c, col in zip(sorted(cs, key=lambda c: (c["N"], -c["p"])), colours(len(cs))):
        q = c["g"]["quasistatic"]
        y = q["n_cc_gamma"][:] / c["p"]
        axs[2].plot(y, q["n_cc"][:] / c["p"] ** tau, color=col, lw=1, label=f"N={c['N']}, p={c['p']:.1g}")
        ymin, ymax = min(ymin, y.min()), max(ymax, y.max())
    if np.isfinite(ymin):
        y1 = np.logspace(np.log10(ymin), 0, 10)
        y2 = np.logspace(0, np.log10(ymax), 10)
        axs[2].plot(y1, 0.3 * y1, "k--", lw=0.8, label="slope 1")
        axs[2].plot(y2, 0.3 * y2 ** 0.5, "k-.", lw=0.8, label="slope 1/2")
    axs[2].set(xscale="log", yscale="log", xlabel=r"$\gamma/p$", ylabel=fr"$n_{{cc}}/p^\tau$, $\tau$ = {tau:.3f}",
               title="(c) collapse (cf. Fig. 7c)")
    # Below one change in the whole ensemble the mean is a single packing's step.
    floor = 0.5 / max(c["N"] * max(1, int(c["g"]["quasistatic"]["n"][:].max())) for c in cs)
    axs[0].set_ylim(bottom=floor)
    axs[1].set_ylim(bottom=floor)
    axs[2].set_ylim(bottom=floor / min(c["p"] for c in cs) ** tau)
    for a in axs:
        a.legend(fontsize=6)
    save(fig, out, "fig7_contact_changes")


def fig8(conds, out):
    cs = with_data(conds, "startup")
    if not cs:
        return print("fig8: no start-up data; skipped")
    c = min(cs, key=lambda c: c["p"])
    su = c["g"]["startup"]
    rates = sorted(su.keys(), key=lambda k: su[k].attrs["gamma_dot"])
    fig, ax = plt.subplots(figsize=(6, 4.5))
    ins = ax.inset_axes([0.6, 0.58, 0.37, 0.38])
    for k, col in zip(rates, plt.cm.inferno(np.linspace(0.1, 0.85, len(rates)))):
        s = su[k]
        rate = s.attrs["gamma_dot"]
        band(ax, s["gamma"][:], s["sigma_over_gamma"][:] / c["G0"], s["sigma_over_gamma_se"][:] / c["G0"], color=col,
             label=fr"$\dot\gamma_0$ = {rate:.0e}")
        ins.plot(s["t"][:], s["sigma_over_gamma"][:], color=col, lw=0.8)
    if "quasistatic" in c["g"]:
        q = c["g"]["quasistatic"]
        ax.plot(q["gamma"][:], q["sigma_over_gamma"][:] / c["G0"], "k-", lw=1.5, label="quasistatic")
    ax.axhline(1.0, color="k", ls=":", lw=0.8)
    ax.set(xscale="log", yscale="log", xlabel=r"$\gamma$", ylabel=r"$\sigma/(G_0\gamma)$",
           title=f"Flow start-up, N = {c['N']}, p = {c['p']:.2g} (cf. Fig. 8)")
    ax.legend(fontsize=6, loc="lower left")
    ins.set(xscale="log", yscale="log")
    ins.set_xlabel(r"$t/\tau_0$", fontsize=7)
    ins.set_ylabel(r"$\sigma/\gamma$", fontsize=7)
    ins.tick_params(labelsize=6)
    save(fig, out, "fig8_startup")


def fig_oscillation(conds, out):
    """Ensemble-mean G'/G0 and G''/G0 against omega tau0 at the smallest amplitude, every
    condition at the largest N, with the crossover frequencies marked; and against omega / omega_c."""
    cs = with_data(conds, "oscillate")
    if not cs:
        return print("fig_oscillation: no oscillation data; skipped")
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.2))
    for c, col in zip(cs, colours(len(cs))):
        o = c["g"]["oscillate"]
        w, g0 = o["omega"][:], o["gamma0"][:]
        sel = g0 == g0.min()
        w = w[sel]
        cg, wc = o["crossover_gamma0"][:], o["omega_c"][:]
        k = np.argmin(cg)
        for ax, x in ((a, w), (b, w / wc[k])):
            if ax is b and not np.isfinite(wc[k]):
                continue
            ax.errorbar(x, o["G_storage"][:][sel] / c["G0"], yerr=o["G_storage_se"][:][sel] / c["G0"], fmt="o-",
                        ms=3, color=col, label=f"G', p = {c['p']:.2g}")
            ax.errorbar(x, o["G_loss"][:][sel] / c["G0"], yerr=o["G_loss_se"][:][sel] / c["G0"], fmt="s--", ms=3,
                        color=col, label=f"G''")
        if np.isfinite(wc[k]):
            a.axvline(wc[k], color=col, lw=0.6, ls=":")
    a.set(xscale="log", yscale="log", xlabel=r"$\omega \tau_0$", ylabel=r"$\langle G'\rangle/G_0$, $\langle G''\rangle/G_0$",
          title=f"Oscillatory shear, N = {cs[0]['N']}, smallest $\\gamma_0$")
    b.set(xscale="log", yscale="log", xlabel=r"$\omega / \omega_c$",
          title=r"against $\omega/\omega_c$, $\omega_c$ where $\langle G''\rangle = \langle G'\rangle$")
    a.legend(fontsize=7, ncol=2)
    save(fig, out, "fig_oscillation")


def fig_creep(conds, out):
    """Ensemble-mean creep compliance <J(t)> G0 = <gamma> G0 / sigma against t, every condition,
    with the fraction of runs that arrested in the legend."""
    cs = with_data(conds, "creep")
    if not cs:
        return print("fig_creep: no creep data; skipped")
    fig, a = plt.subplots(figsize=(6.2, 4.3))
    for c, col in zip(cs, colours(len(cs))):
        g = c["g"]["creep"]
        band(a, g["t"][:], g["J_G0"][:], g["J_G0_se"][:], color=col,
             label=f"N = {c['N']}, p = {c['p']:.2g}: arrested {g.attrs['arrested_fraction']:.2f}")
    a.axhline(1.0, color="0.5", ls="--", lw=0.8)
    a.set(xscale="log", yscale="log", xlabel=r"$t/\tau_0$", ylabel=r"$\langle J(t)\rangle G_0 = \langle\gamma\rangle G_0/\sigma$",
          title="Creep: ensemble-mean compliance (band: standard error)")
    a.legend(fontsize=7)
    save(fig, out, "fig_creep")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("analysis")
    ap.add_argument("-o", "--out", default=".")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    f, conds, deltas, ex = load(a.analysis)
    fig2(conds, a.out)
    fig3(conds, ex, a.out)
    fig4_5(conds, deltas, a.out)
    fig6(conds, deltas, a.out)
    fig7(conds, ex, a.out)
    fig8(conds, a.out)
    fig_oscillation(conds, a.out)
    fig_creep(conds, a.out)


if __name__ == "__main__":
    main()

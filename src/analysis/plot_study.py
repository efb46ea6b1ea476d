#!/usr/bin/python3
"""The paper's figures (Boschan et al. 2016, Figs. 1-9) from a `jamrheo analyze` file.

Usage: plot_study.py analysis.h5 -o OUTDIR [--fixed-steps OTHER_analysis.h5]
Writes fig1_stress_strain, fig2_relaxation, fig3_collapses, fig4_quasistatic, fig5_softening,
fig6_hertz, fig7_contact_changes, fig8_startup and fig9_linear_window (and fig_oscillation,
fig_creep), each as PNG and PDF; a figure whose data the study does not have is skipped with a
note. Mean curves that go negative (one packing's plastic event in a small ensemble) are drawn on
a symmetric-log axis rather than dropped. Needs Debian's python3-h5py, python3-numpy,
python3-matplotlib.
"""
import argparse
import os
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.collections import EllipseCollection  # noqa: E402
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
            G0=float(c["G0"][k]), tau=float(c["tau_star"][k]),
            # G_r is averaged over the relaxed packings in linear response: normalised by their G0.
            G0r=float(c["G0_relaxed"][k]) if "G0_relaxed" in c else float(c["G0"][k]), tau_se=float(c["tau_star_se"][k]),
            G0_se=float(c["G0_se"][k]), gd=c["gamma_dagger"][k, :], gd_se=c["gamma_dagger_se"][k, :],
            gdd=float(c["gamma_dot_dagger"][k]), gdd_est=float(c["gamma_dot_dagger_est"][k]),
            gdm=c["gamma_dagger_median"][k, :] if "gamma_dagger_median" in c else None,
            gddm=float(c["gamma_dot_dagger_median"][k]) if "gamma_dot_dagger_median" in c else float("nan"),
            g=f["/condition/" + name] if ("/condition/" + name) in f else None))
    ex = {}
    e = f["/exponents"]
    for k in range(len(e["value"])):
        # By the exponent's stable id (files before ids: by its name).
        key = e.attrs.get(f"e{k}_id", e.attrs[f"e{k}_name"])
        ex[key] = (float(e["value"][k]), float(e["se"][k]))
    return f, conds, list(c["deltas"][:]), ex


def analysis_option(f, key, fallback):
    """A key of the options the analysis ran with (the file's `options` attribute)."""
    for line in str(f.attrs.get("options", "")).splitlines():
        k, _, v = line.partition("=")
        if k.strip() == key:
            return float(v)
    return fallback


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


def fill_se(ax, x, y, se, color, signed=False):
    """The standard-error band of a curve: whole on a symmetric-log axis (signed), where positive
    on a log one."""
    se = np.nan_to_num(se)
    lo, hi = y - se, y + se
    ok = np.isfinite(y) if signed else (lo > 0) & (hi > 0)
    ax.fill_between(x[ok], lo[ok], hi[ok], color=color, alpha=0.25, lw=0)


def band(ax, x, y, se, **kw):
    line, = ax.plot(x, y, **kw)
    fill_se(ax, x, y, se, line.get_color())
    return line


def signed_axis(ax, *ys, linthresh=1e-2):
    """Log y, or symmetric-log where a curve goes to zero or below, so that no point is dropped."""
    neg = any(np.any(np.asarray(y)[np.isfinite(y)] <= 0) for y in ys)
    if neg:
        ax.set_yscale("symlog", linthresh=linthresh)
        ax.axhline(0.0, color="0.6", lw=0.6)
    else:
        ax.set_yscale("log")
    return neg


def reference_delta(deltas):
    """The index of the Delta closest to 0.1 (the analysis' own choice)."""
    return int(np.argmin(np.abs(np.asarray(deltas) - 0.1))) if len(deltas) else None


def interp_log(x, y, x0):
    """y at x0, interpolated linearly in log x (NaN outside the data)."""
    ok = np.isfinite(y) & (x > 0)
    if ok.sum() < 2 or not (x[ok].min() <= x0 <= x[ok].max()):
        return np.nan
    return float(np.interp(np.log(x0), np.log(x[ok]), y[ok]))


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
    """Fig. 2: <G_r>/G0 at several strain amplitudes at the pressure nearest 10^-4.5 (a study
    whose [relax] gamma0 is a list), with one packing's displacements at three times; without
    amplitudes, <G_r>/G0 at each pressure."""
    amp = [c for c in conds if c["g"] is not None and "relax_amplitudes" in c["g"]]
    if amp:
        n = max(c["N"] for c in amp)
        c = min((c for c in amp if c["N"] == n), key=lambda c: (c["alpha"] != 2.0, abs(np.log10(c["p"]) + 4.5)))
        return fig2_amplitudes(c, out)
    cs = with_data(conds, "relax")
    if not cs:
        return print("fig2: no relaxation data; skipped")
    fig, ax = plt.subplots(figsize=(5, 4))
    for c, col in zip(cs, colours(len(cs))):
        r = c["g"]["relax"]
        band(ax, r["t"][:], r["G_r"][:] / c["G0r"], r["G_r_se"][:] / c["G0r"], color=col, label=f"p = {c['p']:.2g}")
    ax.axhline(1.0, color="k", lw=0.8, ls="--")
    ax.set(xscale="log", yscale="log", xlabel=r"$t/\tau_0$", ylabel=r"$G_r(t)/G_0$",
           title=f"Stress relaxation, N = {cs[0]['N']} (cf. Fig. 2; one amplitude: "
                 "list [relax] gamma0 for the paper's four)")
    ax.legend(fontsize=8)
    save(fig, out, "fig2_relaxation")


def draw_field(ax, fl, k, label):
    """One packing's displacement u(t_k) since before the step (less its mean), as arrows on its
    disks, and the non-affine share of it, sum |u - gamma0 y e_x|^2 / sum |u|^2."""
    x, y, r = fl["x"][:], fl["y"][:], fl["radius"][:]
    # The affine part is fixed up to a translation: the mean displacement is taken out.
    ux, uy = fl["ux"][k, :] - np.mean(fl["ux"][k, :]), fl["uy"][k, :] - np.mean(fl["uy"][k, :])
    nx, ny = fl["nonaffine_ux"][k, :], fl["nonaffine_uy"][k, :]
    Lx, Ly = float(fl.attrs["Lx"]), float(fl.attrs["Ly"])
    ax.add_collection(EllipseCollection(2 * r, 2 * r, 0.0, units="xy", offsets=np.c_[x % Lx, y % Ly],
                                        transOffset=ax.transData, facecolors="none", edgecolors="0.75", lw=0.3))
    # The 90th percentile of |u| drawn as the larger of 1.2 mean diameters and 1/15 of the box.
    scale = max(1.2, Lx / 15.0) / max(np.quantile(np.hypot(ux, uy), 0.9), 1e-300)
    ax.quiver(x % Lx, y % Ly, ux * scale, uy * scale, angles="xy", scale_units="xy", scale=1.0, width=0.005,
              headwidth=3, color="C3")
    nx, ny = nx - np.mean(nx), ny - np.mean(ny)
    share = float(np.sum(nx ** 2 + ny ** 2) / max(np.sum(ux ** 2 + uy ** 2), 1e-300))
    ax.set(xlim=(0, Lx), ylim=(0, Ly), aspect="equal", xticks=[], yticks=[])
    ax.set_title(f"({label}) t = {fl['t'][k]:.3g} " + r"$\tau_0$" + f"\nnon-affine share {share:.2f}", fontsize=8)


def fig2_amplitudes(c, out):
    ra = c["g"]["relax_amplitudes"]
    fl = c["g"]["relax_fields"] if "relax_fields" in c["g"] else None
    fig = plt.figure(figsize=(8, 8) if fl is not None else (5, 4))
    ax = fig.add_axes([0.1, 0.47, 0.85, 0.48]) if fl is not None else fig.add_subplot(111)
    keys = sorted(ra.keys(), key=lambda k: float(ra[k].attrs["gamma0"]))
    for k, col in zip(keys, colours(len(keys))):
        a = ra[k]
        band(ax, a["t"][:], a["G_r"][:] / c["G0r"], a["G_r_se"][:] / c["G0r"], color=col,
             label=rf"$\gamma_0$ = {float(a.attrs['gamma0']):.0e}")
    ax.axhline(1.0, color="k", lw=0.8, ls="--")
    npk = int(np.max(ra[keys[0]]["n"][:])) if keys else 0
    ax.set(xscale="log", yscale="log", xlabel=r"$t/\tau_0$", ylabel=r"$\langle G_r(t)\rangle/G_0$",
           title=f"Stress relaxation at four amplitudes (cf. Fig. 2): N = {c['N']}, p = {c['p']:.3g}, "
                 f"{npk} packings")
    ax.legend(fontsize=8)
    if fl is not None:
        for k, label in enumerate("abc"):
            draw_field(fig.add_axes([0.06 + 0.31 * k, 0.02, 0.28, 0.28]), fl, k, label)
            ax.axvline(fl["t"][k], color="0.5", lw=0.6, ls=":")
        fig.text(0.5, 0.375, f"displacements since before the step (arrows, scaled per panel) of "
                 f"{fl.attrs['sample']}, gamma0 = {float(fl.attrs['gamma0']):.0e}", ha="center", fontsize=8)
    save(fig, out, "fig2_relaxation")


def fig3(conds, ex, out):
    cs = [c for c in conds if c["alpha"] == 2.0]
    if not cs:
        return print("fig3: no harmonic conditions; skipped")
    mu = exponent(ex, "mu", 0.5)
    lam = exponent(ex, "lambda", 1.13)
    theta = exponent(ex, "theta_fit", mu / lam)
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
    master = []
    for c, cc in zip(sorted(cs, key=lambda c: (c["N"], -c["p"])), allc):
        if c["g"] is None or "relax" not in c["g"] or not np.isfinite(c["tau"]):
            continue
        t, G = c["g"]["relax"]["t"][:], c["g"]["relax"]["G_r"][:]
        keep = t >= 10.0
        s = t[keep] / c["tau"]
        master.append(G[keep] / c["G0r"])
        axs[2].plot(s, master[-1], color=cc, lw=1, label=f"N={c['N']}, p={c['p']:.1g}")
        if len(s):
            smin, smax = min(smin, s.min()), max(smax, s.max())
    if np.isfinite(smin):
        ss = np.logspace(np.log10(smin), np.log10(min(smax, 0.3)), 20)
        axs[2].plot(ss, 0.5 * ss ** (-theta), "k--", lw=1, label=fr"slope $-\theta$ = {-theta:.2f}")
    # A mean that a packing's plastic event takes below zero stays on the axis (symmetric log).
    signed_axis(axs[2], *master, linthresh=0.1)
    axs[2].set(xscale="log", xlabel=r"$t/\tau^*$", ylabel=r"$G_r/G_0$",
               title=r"(c) master curve, $t \geq 10\tau_0$ (cf. Fig. 3c)")
    for a in axs:
        a.legend(fontsize=6)
    save(fig, out, "fig3_collapses")


def bands(ax, curves, neg):
    for x, y, se, col in curves:
        fill_se(ax, x, y, se, col, neg)


def what_carries(ax, x, q, name, scale, col):
    """Beside the mean: the median over packings (dashed), the bootstrap band of the mean (shaded)
    and a cross where one packing moves the mean by more than its standard error (the mean is
    that packing's there). Files from before these datasets: nothing drawn."""
    if name + "_median" in q:
        ax.plot(x, q[name + "_median"][:] * scale, color=col, ls="--", lw=0.7)
    if name + "_band_lo" in q:
        lo, hi = q[name + "_band_lo"][:] * scale, q[name + "_band_hi"][:] * scale
        ok = np.isfinite(lo) & np.isfinite(hi)
        ax.fill_between(x[ok], lo[ok], hi[ok], color=col, alpha=0.15, lw=0)
    if name + "_dominance" in q:
        one = q[name + "_dominance"][:] > 1.0
        ax.plot(x[one], (q[name][:] * scale)[one], "x", color=col, ms=3, mew=0.8)


def quasistatic_panel(ax, cs, xscale_power, label):
    ys, curves = [], []
    for c, col in zip(cs, colours(len(cs))):
        q = c["g"]["quasistatic"]
        x = q["gamma"][:] / c["p"] ** xscale_power
        y = q["sigma_over_gamma"][:] / c["G0"]
        ys.append(y)
        ax.plot(x, y, color=col, label=f"p = {c['p']:.2g}")
        what_carries(ax, x, q, "sigma_over_gamma", 1.0 / c["G0"], col)
    neg = signed_axis(ax, *ys)
    ax.set(xscale="log", xlabel=label, ylabel=r"$\sigma/(G_0\gamma)$" + (" (symmetric log)" if neg else ""))
    ax.legend(fontsize=7, loc="lower left")


def softening_inset(ax, cs, deltas, power, nu=None):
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
    if nu is not None and np.isfinite(nu) and len(p):
        # The guide line of the onset collapse exponent, through the mean of the Delta = 0.1 points.
        ref = reference_delta(deltas)
        y = np.array([c["gd"][ref] for c in cs]) if ref is not None else np.array([np.nan])
        ok = np.isfinite(y) & (y > 0)
        if ok.any():
            a0 = np.exp(np.mean(np.log(y[ok]) - nu * np.log(p[ok])))
            pp = np.logspace(np.log10(p.min()), np.log10(p.max()), 10)
            ins.plot(pp, a0 * pp ** nu, "k-", lw=1.0, label=fr"$p^{{\nu}}$, $\nu$ = {nu:.2f} (collapse)")
    ins.set(xscale="log", yscale="log")
    ins.set_xlabel("p", fontsize=7)
    ins.set_ylabel(r"$\gamma^\dagger$", fontsize=7)
    ins.tick_params(which="both", labelsize=6)
    ins.legend(fontsize=5)


def fig4_5(conds, deltas, ex, out, fixed=None):
    """Fig. 4 (and 5): <sigma - sigma(0)> against gamma; with `fixed` (the conditions of another
    study's analysis, fixed strain steps), its curves dashed at the same pressures, as the
    paper's dashed curves (steps of 1e-3 to a strain of 1)."""
    cs = with_data(conds, "quasistatic")
    fs = with_data(fixed, "quasistatic") if fixed else []
    if not cs and not fs:
        return print("fig4/5: no quasistatic data; skipped")
    fig, ax = plt.subplots(figsize=(5, 4))
    ys = []
    ps = sorted({c["p"] for c in cs} | {c["p"] for c in fs}, reverse=True)
    col_of = dict(zip(ps, colours(len(ps))))
    for c in cs:
        q = c["g"]["quasistatic"]
        g = q["gamma"][:]
        ys.append(q["sigma_over_gamma"][:] * g)
        ax.plot(g, ys[-1], color=col_of[c["p"]], label=f"p = {c['p']:.2g}")
        ax.plot(g, c["G0"] * g, color=col_of[c["p"]], ls=":", lw=0.8)
        what_carries(ax, g, q, "sigma_over_gamma", g, col_of[c["p"]])
    for c in fs:
        q = c["g"]["quasistatic"]
        g = q["gamma"][:]
        ys.append(q["sigma_over_gamma"][:] * g)
        ax.plot(g, ys[-1], color=col_of[c["p"]], ls="--", lw=1.0,
                label=None if any(d["p"] == c["p"] for d in cs) else f"p = {c['p']:.2g}")
    G0s = [c["G0"] for c in cs + fs if np.isfinite(c["G0"])]
    neg = signed_axis(ax, *ys, linthresh=min(G0s) * 1e-6 if G0s else 1e-8)
    title = (f"Quasistatic shear, N = {(cs or fs)[0]['N']} (cf. Fig. 4; mean, its bootstrap band, median dashed,\n"
             "x: one packing moves the mean by more than its se; dotted: Hooke")
    if fs:
        q = fs[0]["g"]["quasistatic"]
        title += f";\ndashed: fixed steps, N = {fs[0]['N']}, to $\\gamma$ = {q['gamma'][-1]:.2g}"
    ax.set(xscale="log", xlabel=r"$\gamma$", ylabel=r"$\sigma - \sigma(0)$" + (" (symmetric log)" if neg else ""),
           title=title + ")")
    ax.legend(fontsize=7)
    save(fig, out, "fig4_quasistatic")
    if not cs:
        return
    nu = exponent(ex, "nu_harmonic_onset_collapse", np.nan)
    fig, axs = plt.subplots(1, 2, figsize=(12, 4.5))
    quasistatic_panel(axs[0], cs, 1.0, r"$\gamma/p$")
    axs[0].set_title(f"(a) Softening, harmonic, N = {cs[0]['N']} (cf. Fig. 5; dashed: median, x: one packing's)")
    softening_inset(axs[0], cs, deltas, 1.0, nu)
    if np.isfinite(nu):
        quasistatic_panel(axs[1], cs, nu, fr"$\gamma/p^{{\nu}}$, $\nu$ = {nu:.3f}")
        axs[1].set_title(r"(b) against $\gamma/p^\nu$, $\nu$ of the onset collapse")
    else:
        axs[1].set_axis_off()
    save(fig, out, "fig5_softening")


def fig6(conds, deltas, ex, out):
    cs = with_data(conds, "quasistatic", 2.5)
    if not cs:
        return print("fig6: no Hertzian quasistatic data; skipped")
    nu = exponent(ex, "nu_hertz_onset_collapse", np.nan)
    fig, axs = plt.subplots(1, 2, figsize=(12, 4.5))
    quasistatic_panel(axs[0], cs, 2.0 / 3.0, r"$\gamma/p^{2/3}$")
    axs[0].set_title(f"(a) Softening, Hertzian, N = {cs[0]['N']} (cf. Fig. 6)")
    softening_inset(axs[0], cs, deltas, 2.0 / 3.0, nu)
    if np.isfinite(nu):
        quasistatic_panel(axs[1], cs, nu, fr"$\gamma/p^{{\nu}}$, $\nu$ = {nu:.3f}")
        axs[1].set_title(r"(b) against $\gamma/p^\nu$, $\nu$ of the onset collapse")
    else:
        axs[1].set_axis_off()
    save(fig, out, "fig6_hertz")


def fig7(conds, ex, out, least=1.0):
    """n_cc against strain at one pressure and at the largest N, and the collapse; in the
    collapse, the strains where a condition's mean counts fewer than `least` changes per packing
    (left out of the fit of tau) are drawn faint."""
    cs = [c for c in conds if c["alpha"] == 2.0 and c["g"] is not None and "quasistatic" in c["g"]]
    if not cs:
        return print("fig7: no quasistatic data; skipped")
    tau = exponent(ex, "tau", 0.5)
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
        n = q["n_cc"][:]
        axs[2].plot(y, np.where(n * c["N"] >= least, n, np.nan) / c["p"] ** tau, color=col, lw=1,
                    label=f"N={c['N']}, p={c['p']:.1g}")
        axs[2].plot(y, np.where(n * c["N"] < least, n, np.nan) / c["p"] ** tau, color=col, lw=0.6, alpha=0.3)
        ymin, ymax = min(ymin, y.min()), max(ymax, y.max())
    if np.isfinite(ymin):
        y1 = np.logspace(np.log10(ymin), 0, 10)
        y2 = np.logspace(0, np.log10(ymax), 10)
        axs[2].plot(y1, 0.3 * y1, "k--", lw=0.8, label="slope 1")
        axs[2].plot(y2, 0.3 * y2 ** 0.5, "k-.", lw=0.8, label="slope 1/2")
    axs[2].set(xscale="log", yscale="log", xlabel=r"$\gamma/p$", ylabel=fr"$n_{{cc}}/p^\tau$, $\tau$ = {tau:.3f}",
               title=fr"(c) collapse (cf. Fig. 7c; faint: $n_{{cc}} N$ < {least:g}, not fitted)")
    # Below one change in the whole ensemble the mean is a single packing's step.
    floor = 0.5 / max(c["N"] * max(1, int(c["g"]["quasistatic"]["n"][:].max())) for c in cs)
    axs[0].set_ylim(bottom=floor)
    axs[1].set_ylim(bottom=floor)
    axs[2].set_ylim(bottom=floor / min(c["p"] for c in cs) ** tau)
    for a in axs:
        a.legend(fontsize=6)
    save(fig, out, "fig7_contact_changes")


def startup_condition(conds):
    """The start-up condition of Figs. 1 and 8: the lowest pressure at the largest N."""
    cs = with_data(conds, "startup")
    return min(cs, key=lambda c: c["p"]) if cs else None


def startup_rates(c):
    su = c["g"]["startup"]
    return su, sorted(su.keys(), key=lambda k: su[k].attrs["gamma_dot"])


def fig1(conds, deltas, out):
    """Ensemble-averaged stress against strain at every rate, the quasistatic curve and Hooke's
    law, with gamma* = gamma-dot tau* and gamma-dagger marked (open circles) where
    gamma* < gamma-dagger."""
    c = startup_condition(conds)
    if c is None:
        return print("fig1: no start-up data; skipped")
    su, rates = startup_rates(c)
    ref = reference_delta(deltas)
    gd = c["gd"][ref] if ref is not None else np.nan
    fig, ax = plt.subplots(figsize=(6, 4.5))
    ys = []
    for k, col in zip(rates, plt.cm.inferno(np.linspace(0.1, 0.85, len(rates)))):
        s = su[k]
        rate = s.attrs["gamma_dot"]
        g = s["gamma"][:]
        sig = s["sigma_over_gamma"][:] * g
        ys.append(sig)
        ax.plot(g, sig, color=col, label=fr"$\dot\gamma_0$ = {rate:.0e}")
        gs = rate * c["tau"]
        if np.isfinite(gs) and np.isfinite(gd) and gs < gd:
            for x0 in (gs, gd):
                ax.plot([x0], [interp_log(g, sig, x0)], "o", mfc="none", mec=col, ms=7)
    if "quasistatic" in c["g"]:
        q = c["g"]["quasistatic"]
        ax.plot(q["gamma"][:], q["sigma_over_gamma"][:] * q["gamma"][:], "ks", ms=3, label="quasistatic")
        ys.append(q["sigma_over_gamma"][:] * q["gamma"][:])
    gg = np.logspace(np.log10(min(su[k]["gamma"][:].min() for k in rates)),
                     np.log10(max(su[k]["gamma"][:].max() for k in rates)), 20)
    ax.plot(gg, c["G0"] * gg, "k--", lw=1, label=r"Hooke, $G_0\gamma$")
    neg = signed_axis(ax, *ys, linthresh=c["G0"] * gg.min())
    ax.set(xscale="log", xlabel=r"$\gamma$", ylabel=r"$\langle\sigma - \sigma(0)\rangle$" + (" (symmetric log)" if neg else ""),
           title=f"Start-up, N = {c['N']}, p = {c['p']:.2g} (cf. Fig. 1; circles: " + r"$\gamma^* = \dot\gamma_0\tau^*$, $\gamma^\dagger$)")
    ax.legend(fontsize=6, loc="upper left")
    save(fig, out, "fig1_stress_strain")


def fig8(conds, ex, out):
    c = startup_condition(conds)
    if c is None:
        return print("fig8: no start-up data; skipped")
    su, rates = startup_rates(c)
    theta = exponent(ex, "theta_fit", 0.44)
    fig, ax = plt.subplots(figsize=(6, 4.5))
    ins = ax.inset_axes([0.6, 0.58, 0.37, 0.38])
    ys, curves, tmin, tmax = [], [], np.inf, 0.0
    for k, col in zip(rates, plt.cm.inferno(np.linspace(0.1, 0.85, len(rates)))):
        s = su[k]
        rate = s.attrs["gamma_dot"]
        y = s["sigma_over_gamma"][:] / c["G0"]
        ys.append(y)
        ax.plot(s["gamma"][:], y, color=col, label=fr"$\dot\gamma_0$ = {rate:.0e}")
        curves.append((s["gamma"][:], y, s["sigma_over_gamma_se"][:] / c["G0"], col))
        t = s["t"][:]
        ins.plot(t, y, color=col, lw=0.8)
        if len(t):
            tmin, tmax = min(tmin, t.min()), max(tmax, t.max())
    if "quasistatic" in c["g"]:
        q = c["g"]["quasistatic"]
        ys.append(q["sigma_over_gamma"][:] / c["G0"])
        ax.plot(q["gamma"][:], ys[-1], color="0.6", lw=3.5, zorder=0, label="quasistatic")  # under the rates
    ax.axhline(1.0, color="k", ls=":", lw=0.8)
    neg = signed_axis(ax, *ys)
    bands(ax, curves, neg)
    ax.set(xscale="log", xlabel=r"$\gamma$", ylabel=r"$\sigma/(G_0\gamma)$" + (" (symmetric log)" if neg else ""),
           title=f"Flow start-up, N = {c['N']}, p = {c['p']:.2g} (cf. Fig. 8)")
    ax.legend(fontsize=6, loc="lower left")
    if np.isfinite(tmin) and np.isfinite(c["tau"]):
        # Early times, before tau*: sigma/(G0 gamma) ~ (t/tau*)^-theta (dashed).
        tt = np.logspace(np.log10(max(tmin, 10.0)), np.log10(min(tmax, c["tau"])), 10)
        if len(tt) and tt[0] < tt[-1]:
            ins.plot(tt, 2.0 * (tt / c["tau"]) ** (-theta), "k--", lw=0.9, label=fr"$\theta$ = {theta:.2f}")
            ins.legend(fontsize=5)
    signed_axis(ins, *ys)
    ins.set_xscale("log")
    ins.set_xlabel(r"$t/\tau_0$", fontsize=7)
    ins.set_ylabel(r"$\sigma/(G_0\gamma)$", fontsize=7)
    ins.tick_params(labelsize=6)
    save(fig, out, "fig8_startup")


def fig9(conds, deltas, out):
    """The window of quasistatic linear response in the (rate, strain) plane at the largest N:
    gamma* = gamma-dot tau* (rising) and gamma-dagger (flat) per pressure, shaded between them
    up to gamma-dot-dagger = gamma-dagger / tau*, the measured gamma-dot-dagger marked (x; +: the
    closing rate at the packings' median gamma-dagger, at that strain)."""
    ref = reference_delta(deltas)
    cs = [c for c in harmonic_largest_N(conds) if ref is not None and np.isfinite(c["tau"]) and
          np.isfinite(c["gd"][ref]) and c["gd"][ref] > 0]
    if not cs:
        return print("fig9: no condition with both tau* and gamma-dagger; skipped")
    fig, ax = plt.subplots(figsize=(6, 4.5))
    rates = np.logspace(-12, -2, 200)
    for c, col in zip(cs, colours(len(cs))):
        gd, tau = c["gd"][ref], c["tau"]
        gs = rates * tau
        ax.plot(rates, gs, color=col, lw=1)
        ax.axhline(gd, color=col, lw=1, ls="--")
        ok = gs < gd
        ax.fill_between(rates[ok], gs[ok], gd, color=col, alpha=0.2, lw=0, label=f"p = {c['p']:.2g}")
        ax.plot([gd / tau], [gd], "o", color=col, mfc="none", ms=6)
        if np.isfinite(c["gdd"]):
            ax.plot([c["gdd"]], [gd], "x", color=col, ms=7)
        if np.isfinite(c["gddm"]):
            ax.plot([c["gddm"]], [c["gdm"][ref]], "+", color=col, ms=8)
    ax.set(xscale="log", yscale="log", xlabel=r"$\dot\gamma_0 \tau_0$", ylabel=r"$\gamma$",
           ylim=(1e-9, 1.0), title=f"Linear window, N = {cs[0]['N']} (cf. Fig. 9; o: " +
           r"$\gamma^\dagger/\tau^*$, x: measured $\dot\gamma^\dagger$, +: at the median $\gamma^\dagger$)")
    ax.legend(fontsize=7, loc="lower right")
    save(fig, out, "fig9_linear_window")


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
    ap.add_argument("--fixed-steps", metavar="ANALYSIS",
                    help="another study's analysis file whose quasistatic runs took fixed strain steps: "
                         "its curves are drawn dashed on Fig. 4, as in the paper")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    f, conds, deltas, ex = load(a.analysis)
    fixed = load(a.fixed_steps)[1] if a.fixed_steps else None
    fig1(conds, deltas, a.out)
    fig2(conds, a.out)
    fig3(conds, ex, a.out)
    fig4_5(conds, deltas, ex, a.out, fixed)
    fig6(conds, deltas, ex, a.out)
    fig7(conds, ex, a.out, analysis_option(f, "ncc_min_changes", 1.0))
    fig8(conds, ex, a.out)
    fig9(conds, deltas, a.out)
    fig_oscillation(conds, a.out)
    fig_creep(conds, a.out)


if __name__ == "__main__":
    main()

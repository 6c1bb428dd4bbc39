"""out/validation/report.md: the tables and plots of a `make validate` run,
from the JSON and image files the suites wrote."""

from __future__ import annotations

import argparse
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

CHANNELS = "RGB"


def _load(path):
    if not os.path.exists(path):
        return None
    with open(path) as f:
        return json.load(f)


def _e(x, digits=2):
    return "–" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.{digits}e}"


# ---- fits --------------------------------------------------------------------

def fits_section(out, plots):
    lines = ["## 1. Extinction fits (Ceres)", ""]
    lib = _load(os.path.join(out, "fit-library.json"))
    if lib:
        lines += ["### 1a. Library transmittance T(d), 64 depths", "",
                  f"Noiseless estimators must recover every coefficient within {lib['exact_tolerance']:g} "
                  f"relative; noisy ones (per-step jitter, ratio tracking) within {lib['z_limit']:g} "
                  "heteroscedasticity-robust standard errors.", "",
                  "| medium | estimator | jitter | rays/depth | max rel. error (all rates, channels, coefficients) | max z |",
                  "|---|---|---|---|---|---|"]
        groups = {}
        for f in lib["fits"]:
            key = (f["medium"], f["source"], f["jitter"], f["rays_per_distance"])
            g = groups.setdefault(key, {"rel": 0.0, "z": 0.0})
            for k, rel in enumerate(f["rel_error"]):
                g["rel"] = max(g["rel"], abs(rel))
                err = f["estimate"][k] - f["truth"][k]
                se = f["robust_std_error"][k]
                if f["rays_per_distance"] > 1 and se > 0:
                    g["z"] = max(g["z"], abs(err) / se)
        for (m, s, j, n), g in groups.items():
            lines.append(f"| {m} | {s} | {j} | {n} | {_e(g['rel'])} | {g['z']:.2f} |" if n > 1 else
                         f"| {m} | {s} | {j} | {n} | {_e(g['rel'])} | – |")
        for cv in lib["convergence"]:
            lines.append("")
            lines.append(f"Ramp, {cv['source']}, per-step jitter: the standard error of b falls as "
                         f"rate^{cv['se_slope']:.2f} (h^1.5 predicts -1.5): "
                         + ", ".join(f"x{r:g}: {se:.1e}" for r, se in zip(cv["step_rate"], cv["std_error_b"])))
        # Plot: one homogeneous fit with residuals, and the ramp convergence.
        fig, ax = plt.subplots(1, 3, figsize=(13, 3.6))
        for f in lib["fits"]:
            if f["medium"] == "homogeneous" and f["source"] == "march" and f["step_rate"] == 1.0:
                x = np.asarray(f["x"])
                ax[0].plot(x, f["y"], ".", ms=3, label=f"{CHANNELS[f['channel']]} data")
                ax[0].plot(x, np.exp(-f["estimate"][0] * x), "-", lw=0.8)
                ax[1].plot(x, f["residual"], ".", ms=3, label=CHANNELS[f["channel"]])
        ax[0].set(xlabel="depth d", ylabel="T(d)", title="homogeneous, dc_march x1: data and fit")
        ax[1].set(xlabel="depth d", ylabel="model - data", title="residuals")
        ax[0].legend(fontsize=7)
        ax[1].legend(fontsize=7)
        for cv in lib["convergence"]:
            ax[2].loglog(cv["step_rate"], cv["std_error_b"], "o-", label=f"{cv['source']}: std error of b")
            ax[2].loglog(cv["step_rate"], cv["abs_rel_error_b"], "x--", label=f"{cv['source']}: |rel. error| of b")
        ax[2].set(xlabel="step rate", title="ramp, per-step jitter, blue")
        ax[2].legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(os.path.join(plots, "fit_library.png"), dpi=110)
        plt.close(fig)
        lines += ["", "![library fits](plots/fit_library.png)", ""]
    pf = _load(os.path.join(out, "povfit", "povfit.json"))
    if pf:
        lines += ["### 1b. Staircase renders: POV-Ray (16-bit PNG) and dcrender (float EXR)", "",
                  f"{pf['size']}x{pf['size']} pixels, 16 slabs of thickness k/8; sigma_t and the background A fitted "
                  "per channel. Tolerance: first-order worst case of the observation errors (POV: half a 16-bit "
                  "code + float32 sums; ours: float32 sums and ray geometry).", "",
                  "| renderer | ch | sigma_t fitted | true | error | tolerance | std error | A fitted |",
                  "|---|---|---|---|---|---|---|---|"]
        fig, ax = plt.subplots(1, 2, figsize=(10, 3.6))
        for f in pf["fits"]:
            lines.append(f"| {f['renderer']} | {CHANNELS[f['channel']]} | {f['estimate'][0]:.8f} | {f['truth']:g} | "
                         f"{f['estimate'][0] - f['truth']:+.2e} | {f['error_bound'][0]:.2e} | "
                         f"{f['std_error'][0]:.1e} | {f['estimate'][1]:.6f} |")
            x = np.asarray(f["x"])
            style = "o" if f["renderer"] == "povray" else "x"
            ax[0].plot(x, f["y"], style, ms=3, label=f"{f['renderer']} {CHANNELS[f['channel']]}")
            xs = np.linspace(0, x.max(), 100)
            ax[0].plot(xs, f["estimate"][1] * np.exp(-f["estimate"][0] * xs), "-", lw=0.6)
            ax[1].plot(x, f["residual"], style, ms=3, label=f"{f['renderer']} {CHANNELS[f['channel']]}")
        ax[1].axhline(0.5 / 65535, color="k", lw=0.5, ls=":")
        ax[1].axhline(-0.5 / 65535, color="k", lw=0.5, ls=":")
        ax[0].set(xlabel="slab thickness", ylabel="pixel value", title="staircase: data and fits")
        ax[1].set(xlabel="slab thickness", ylabel="model - data", title="residuals (dotted: half a 16-bit code)")
        ax[0].legend(fontsize=6, ncol=2)
        fig.tight_layout()
        fig.savefig(os.path.join(plots, "fit_staircase.png"), dpi=110)
        plt.close(fig)
        lines += ["", "![staircase fits](plots/fit_staircase.png)", ""]
    return lines


# ---- POV-Ray cases -------------------------------------------------------------

def _show(ax, img, title, scale):
    ax.imshow(np.clip(img / scale, 0, 1), interpolation="nearest")
    ax.set_title(title, fontsize=8)
    ax.axis("off")


def povray_section(out, plots):
    pv = _load(os.path.join(out, "povray", "povray.json"))
    if not pv:
        return []
    lines = ["## 2. POV-Ray media references", "",
             f"{pv['size']}x{pv['size']} pixels, orthographic unless stated. 'reference' is the independent "
             "quadrature of the physical model; thresholds are the maxima over pixels of per-pixel budgets "
             "(quantisation, POV-Ray's emulated method-2 discretisation, float32, our step bias, 5 sigma of "
             "measured noise), and every pixel must lie within its own budget. rel: over values >= 0.02.", "",
             "| case | POV vs ref max abs / rel | ours vs ref max abs / rel | ours vs POV max abs / mean abs | "
             "ours vs POV max rel / mean rel | threshold abs / rel | POV-Ray s | dcrender s (per seed) |",
             "|---|---|---|---|---|---|---|---|"]
    for c in pv["cases"]:
        a, b, d, t = c["pov_vs_reference"], c["ours_vs_reference"], c["ours_vs_pov"], c["threshold_both"]
        lines.append(f"| {c['name']} | {_e(a['max_abs'])} / {_e(a['max_rel'])} | {_e(b['max_abs'])} / "
                     f"{_e(b['max_rel'])} | {_e(d['max_abs'])} / {_e(d['mean_abs'])} | {_e(d['max_rel'])} / "
                     f"{_e(d['mean_rel'])} | {_e(t['abs'])} / {_e(t['rel'])} | {c['povray']['seconds']:.2f} | "
                     f"{c['ours']['seconds'][0]:.2f} |")
    lines += ["", "Closed forms and settings:", ""]
    for c in pv["cases"]:
        renders = c["ours"].get("renders", 2)
        t_pixel = c["budget"].get("noise_t_per_pixel", 0.0)
        lines.append(f"- **{c['name']}** ({c['title']}): {c['closed_form']}. POV-Ray method 2, "
                     f"{c['povray']['intervals']} interval(s) x {c['povray']['samples']} samples; ours "
                     f"{c['ours']['spp']} spp x {renders} seeds, {c['ours']['light_samples']} light samples, step rate "
                     f"{c['ours']['step_rate']:g}, {c['ours']['jitter']} steps; noise sigma "
                     f"{max(c['budget']['noise_sigma_abs']):.1e}"
                     + (f", per-pixel bound {t_pixel:.2f} x standard error" if t_pixel else "") + ".")
    lines.append("")
    contrasts = [(c["name"], k) for c in pv["cases"] for k in c.get("contrasts", [])]
    if contrasts:
        lines += ["Wrong models each case must tell apart (their reference against the right one; the suite "
                  "requires them outside the ours-vs-POV-Ray budget in at least half of the pixels they change):", "",
                  "| case | wrong model | max abs / rel from the reference | mean rel | pixels outside the budget |",
                  "|---|---|---|---|---|"]
        for name, k in contrasts:
            v = k["vs_reference"]
            lines.append(f"| {name} | {k['label']} | {_e(v['max_abs'])} / {_e(v['max_rel'])} | {_e(v['mean_rel'])} | "
                         f"{k['pixels_over_budget']} of {k['pixels_changed']} |")
        lines.append("")
    for c in pv["cases"]:
        path = os.path.join(out, "povray", c["name"], "images.npz")
        if not os.path.exists(path):
            continue
        z = np.load(path)
        pov, ours, ref, tol = z["povray"], z["ours"], z["reference"], z["tolerance"]
        scale = max(float(ref.max()), 1e-6)
        fig, ax = plt.subplots(1, 5, figsize=(14, 3))
        _show(ax[0], pov, "POV-Ray", scale)
        _show(ax[1], ours, "dcrender", scale)
        _show(ax[2], ref, "reference", scale)
        diff = (ours - pov).mean(axis=-1)
        lim = max(float(np.abs(diff).max()), 1e-9)
        im = ax[3].imshow(diff, cmap="RdBu_r", vmin=-lim, vmax=lim, interpolation="nearest")
        ax[3].set_title("ours - POV (channel mean)", fontsize=8)
        ax[3].axis("off")
        fig.colorbar(im, ax=ax[3], fraction=0.046)
        ratio = (np.abs(ours - pov) / tol).max(axis=-1)
        im = ax[4].imshow(ratio, cmap="magma", vmin=0, vmax=1, interpolation="nearest")
        ax[4].set_title("|ours - POV| / budget (max over RGB)", fontsize=8)
        ax[4].axis("off")
        fig.colorbar(im, ax=ax[4], fraction=0.046)
        fig.suptitle(f"{c['name']}: {c['title']}", fontsize=9)
        fig.tight_layout()
        fig.savefig(os.path.join(plots, f"povray_{c['name']}.png"), dpi=100)
        plt.close(fig)
        lines.append(f"![{c['name']}](plots/povray_{c['name']}.png)")
    lines.append("")
    return lines


# ---- bias ------------------------------------------------------------------------

def bias_section(out, plots):
    bj = _load(os.path.join(out, "bias", "bias.json"))
    if not bj:
        return []
    lines = ["## 3. Bias against ground truth", "",
             "### 3a. Closed forms", "", "| case | spp x 2 | max abs error | RMS error | RMS noise |",
             "|---|---|---|---|---|"]
    for c in bj["closed_forms"]:
        lines.append(f"| {c['name']} | {c['spp']} | {_e(c['max_abs_error'])} | {_e(c['rms_error'])} | "
                     f"{_e(c['noise_rms'])} |")
    lines += ["", "### 3b. Clouds: decoupled vs the unbiased reference", ""]
    for c in bj["clouds"]:
        lines += [f"**{c['name']}**: {c['size']}x{c['size']} pixel-centre rays, {c['signal_pixels']} with signal; "
                  f"decoupled {c['spp']} spp x 16 light samples, reference {c['spp_reference']} spp, each x 2 seeds. "
                  f"Error against the reference falls as rate^{c.get('slope_vs_reference', float('nan')):.2f} over the "
                  f"{c.get('resolved_vs_reference', 0)} rates resolved above 3 standard errors; midpoint steps: "
                  f"per-pixel RMS of successive refinements falls as rate^{c['slope_midpoint_rms']:.2f}.",
                  "", "| step rate | mean(D-R)/mean(R) | +- std error | mean abs(D-R)/R | X_r - X_2r per step (image mean) | "
                  "X_r - X_2r midpoint (per-pixel RMS) |", "|---|---|---|---|---|---|"]
        ps = {s["step_rate"]: s for s in c["successive"]["per_step"]}
        mp = {s["step_rate"]: s for s in c["successive"]["midpoint"]}
        for row in c["vs_reference"]:
            r = row["step_rate"]
            a = f"{ps[r]['mean_rel']:+.1e} +- {ps[r]['mean_rel_se']:.0e}" if r in ps else "–"
            b = f"{mp[r]['rms_rel']:.1e} +- {mp[r]['rms_rel_se']:.0e}" if r in mp else "–"
            lines.append(f"| x{r:g} | {row['mean_rel']:+.2e} | {row['mean_rel_se']:.1e} | {row['mean_abs_rel']:.2e} | "
                         f"{a} | {b} |")
        lines.append("")
        fig, ax = plt.subplots(1, 2, figsize=(11, 3.8))
        rates = [r["step_rate"] for r in c["vs_reference"]]
        ax[0].errorbar(rates, [abs(r["mean_rel"]) for r in c["vs_reference"]],
                       yerr=[r["mean_rel_se"] for r in c["vs_reference"]], fmt="o-", label="|mean(D-R)/mean(R)| (per step)")
        sr = [s["step_rate"] for s in c["successive"]["per_step"]]
        ax[0].plot(sr, [max(abs(s["mean_rel"]), 1e-9) for s in c["successive"]["per_step"]], "s--",
                   label="|X_r - X_2r| image mean, per step")
        ax[0].plot(sr, [max(s["rms_rel"], 1e-9) for s in c["successive"]["midpoint"]], "^--",
                   label="X_r - X_2r per-pixel RMS, midpoint")
        ax[0].axhline(0.01, color="k", lw=0.6, ls=":", label="1 %")
        ax[0].set(xscale="log", yscale="log", xlabel="step rate", ylabel="relative error",
                  title=f"{c['name']}: bias vs step rate")
        ax[0].legend(fontsize=7)
        path = os.path.join(out, "bias", f"{c['name']}.npz")
        if os.path.exists(path):
            z = np.load(path)
            ref = z["reference"].mean(axis=-1)
            d1 = z["per_step_x1"].mean(axis=-1)
            rel = np.where(z["signal"], (d1 - ref) / np.maximum(ref, 1e-9), np.nan)
            lim = np.nanmax(np.abs(rel)) if np.any(np.isfinite(rel)) else 1.0
            im = ax[1].imshow(rel, cmap="RdBu_r", vmin=-lim, vmax=lim, interpolation="nearest")
            ax[1].set_title("(D x1 - R) / R, pixels with signal (noise of both included)", fontsize=8)
            ax[1].axis("off")
            fig.colorbar(im, ax=ax[1], fraction=0.046)
        fig.tight_layout()
        fig.savefig(os.path.join(plots, f"bias_{c['name']}.png"), dpi=110)
        plt.close(fig)
        lines += [f"![{c['name']}](plots/bias_{c['name']}.png)", ""]
    return lines


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description="write out/validation/report.md")
    ap.add_argument("--out", required=True)
    args = ap.parse_args(argv)
    plots = os.path.join(args.out, "plots")
    os.makedirs(plots, exist_ok=True)
    lines = ["# decoupled: validation report", "",
             "Generated by `make validate`; what each case proves is in docs/VALIDATION.md.", ""]
    results = os.path.join(args.out, "results")
    if os.path.isdir(results):
        lines += ["| suite | passed | failed |", "|---|---|---|"]
        for name in sorted(os.listdir(results)):
            with open(os.path.join(results, name)) as f:
                parts = f.read().split()
            lines.append(f"| {parts[0]} | {parts[1]} | {parts[2]} |")
        lines.append("")
    lines += fits_section(args.out, plots) + povray_section(args.out, plots) + bias_section(args.out, plots)
    with open(os.path.join(args.out, "report.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    print(f"report: {os.path.join(args.out, 'report.md')}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

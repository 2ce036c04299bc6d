#!/usr/bin/python3
"""Plot a ddmr-remote delay sweep: SWEEP_DIR/sweep.csv + roots.csv -> stability_chart.png.

The theoretical curve is the real part of the rightmost root of
(s + chi1)(s^2 + chi2 s + chi3 e^{-s tau}); the markers are growth/decay rates
fitted to simulated y2 - y_m. Optional SWEEP_DIR/errors_tau_*.csv files
(time, err_y2) give sweep_errors.png. Needs numpy and matplotlib.
"""

import argparse
import glob
import os
import re
import sys
import warnings

PROG = os.path.basename(sys.argv[0]) if sys.argv and sys.argv[0] else "plot_sweep.py"

SWEEP_COLS = ["tau", "fitted_rate", "rightmost_root_real", "rightmost_root_imag", "tau_max"]
ROOT_COLS = ["tau", "root_real", "root_imag"]
ERR_COLS = ["time", "err_y2"]
MAX_ERR_CURVES = 10
DPI = 150


def fail(msg):
    """One-line error on stderr, exit status 2."""
    print(f"{PROG}: error: {msg}", file=sys.stderr)
    sys.exit(2)


def warn(msg):
    print(f"{PROG}: warning: {msg}", file=sys.stderr)


def parse_args():
    p = argparse.ArgumentParser(
        description="Plot a ddmr-remote delay sweep (SWEEP_DIR/sweep.csv and SWEEP_DIR/roots.csv).",
        epilog="Writes stability_chart.png, and sweep_errors.png when SWEEP_DIR/errors_tau_*.csv "
               "files are present.")
    p.add_argument("sweep_dir", metavar="SWEEP_DIR", help="directory containing sweep.csv and roots.csv")
    p.add_argument("--out", metavar="DIR", default=None,
                   help="output directory for the PNGs (default: SWEEP_DIR)")
    return p.parse_args()


def import_libs():
    """Import numpy/matplotlib (Agg backend) or exit with a hint."""
    global np, plt
    try:
        import numpy as np
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as e:
        print(f"{PROG}: error: numpy and matplotlib are required ({e}); "
              f"run deploy/install-deps.sh or use /usr/bin/python3", file=sys.stderr)
        sys.exit(2)


def read_csv(path, required):
    """Return {column: float array} for the required columns of a CSV file ('nan' allowed)."""
    if not os.path.isfile(path):
        fail(f"file not found: {path}")
    try:
        with open(path, "r", encoding="utf-8-sig") as f:
            header = f.readline()
    except OSError as e:
        fail(f"cannot read {path}: {e.strerror}")
    if not header.strip():
        fail(f"{path}: empty file (no header row)")
    names = [h.strip().strip('"') for h in header.strip().split(",")]
    missing = [c for c in required if c not in names]
    if missing:
        fail(f"{path}: missing column(s): {', '.join(missing)}")
    cols = [names.index(c) for c in required]
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # "input contained no data" is reported below
            data = np.loadtxt(path, delimiter=",", skiprows=1, usecols=cols, ndmin=2)
    except ValueError as e:
        fail(f"{path}: malformed data ({str(e).splitlines()[0]})")
    if data.shape[0] == 0:
        fail(f"{path}: no data rows")
    return {c: data[:, i] for i, c in enumerate(required)}


def pick_tau_max(values):
    """The sweep's tau_max (one value expected; the median if they differ)."""
    v = values[np.isfinite(values)]
    if v.size == 0:
        return None
    if np.ptp(v) > 1e-9 * max(1.0, abs(v[0])):
        warn(f"tau_max differs between rows ({v.min():g}..{v.max():g}); using the median")
    return float(np.median(v))


def stability_chart(sw, rt, tau_max, path):
    """Top: rightmost-root real part vs tau, fitted rates; bottom: relative difference."""
    o = np.argsort(rt["tau"])
    tr, ar = rt["tau"][o], rt["root_real"][o]
    ts, fit, th = sw["tau"], sw["fitted_rate"], sw["rightmost_root_real"]

    fig, (ax, ax2) = plt.subplots(2, 1, figsize=(8, 7), sharex=True,
                                  gridspec_kw={"height_ratios": [3, 1.6]},
                                  constrained_layout=True)
    ax.plot(tr, ar, color="tab:blue", lw=1.8, label=r"theory: Re $\alpha$ (rightmost root)")
    ok = np.isfinite(th)
    ax.plot(ts[ok], th[ok], "o", mfc="none", mec="tab:blue", ms=8, mew=1.2,
            label="theory at sweep points")
    okf = np.isfinite(fit)
    ax.plot(ts[okf], fit[okf], "x", color="tab:red", ms=8, mew=2.0,
            label=f"fitted rate of $y_2 - y_m$ ({okf.sum()}/{ts.size} runs)")
    ax.axhline(0.0, color="k", lw=0.8)

    # x range covering both grids; the unstable side is tau >= tau_max.
    xs = np.concatenate([tr, ts])
    xlo, xhi = float(np.nanmin(xs)), float(np.nanmax(xs))
    pad = 0.02 * (xhi - xlo if xhi > xlo else 1.0)
    xlo, xhi = xlo - pad, xhi + pad
    for a in (ax, ax2):
        if tau_max is not None:
            a.axvline(tau_max, color="tab:red", lw=1.2, ls="--",
                      label=fr"$\tau_{{\mathrm{{max}}}}$ = {tau_max:.4g} s" if a is ax else None)
            if tau_max < xhi:
                a.axvspan(max(tau_max, xlo), xhi, color="tab:red", alpha=0.08, lw=0,
                          label="unstable side" if a is ax else None)
    if tau_max is None:
        # No bound known: shade the right half-plane of root real parts instead.
        ax.axhspan(0.0, max(1e-12, float(np.nanmax(np.concatenate([ar, th, fit[okf]])))) * 1.1,
                   color="tab:red", alpha=0.08, lw=0, label="unstable (Re > 0)")
    ax.set_xlim(xlo, xhi)
    ax.set_ylabel(r"growth rate Re $\alpha$ [1/s]")
    ax.set_title("Stability vs delay: rightmost root of "
                 r"$(s+\chi_1)(s^2+\chi_2 s+\chi_3 e^{-s\tau})$")
    ax.grid(True, alpha=0.35)
    ax.legend(loc="best", fontsize=9, framealpha=0.85)

    # Relative difference where both are defined (and theory is not ~0).
    both = okf & ok & (np.abs(th) > 1e-12)
    if both.any():
        rel = (fit[both] - th[both]) / np.abs(th[both])
        tb, mag = ts[both], np.abs(rel)
        # Log scale of |rel. diff.|; the marker tells the sign.
        mag_plot = np.where(mag > 0, mag, np.nan)
        ax2.plot(tb, mag_plot, "-", color="tab:purple", lw=0.8, alpha=0.6)
        pos = rel > 0
        ax2.plot(tb[pos], mag_plot[pos], "^", color="tab:purple", ms=7,
                 label="fitted > theory")
        ax2.plot(tb[~pos], mag_plot[~pos], "v", mfc="white", mec="tab:purple", mew=1.4, ms=7,
                 label="fitted < theory")
        if np.any(mag > 0):
            ax2.set_yscale("log")
        skipped = int((okf & ok).sum() - both.sum())
        note = f"; {skipped} with theory = 0 omitted" if skipped else ""
        ax2.set_title(f"max |relative difference| = {np.max(mag):.2e} "
                      f"({both.sum()} runs{note})", fontsize=10)
        ax2.legend(loc="best", fontsize=9, framealpha=0.85)
    else:
        ax2.text(0.5, 0.5, "no run with both a fitted and a theoretical rate",
                 transform=ax2.transAxes, ha="center", va="center", color="0.4")
    ax2.set_ylabel("|fitted − theory| / |theory|")
    ax2.set_xlabel(r"delay $\tau$ [s]")
    ax2.grid(True, alpha=0.35, which="both")
    fig.savefig(path, dpi=DPI)
    plt.close(fig)


def tau_from_name(path):
    """errors_tau_0.55.csv / errors_tau_0p55.csv -> 0.55 (None if unparsable)."""
    m = re.match(r"errors_tau_(.+)\.csv$", os.path.basename(path))
    if not m:
        return None
    try:
        return float(m.group(1).replace("p", "."))
    except ValueError:
        return None


def sweep_errors(files, tau_max, path):
    """log10|err_y2| vs time for up to MAX_ERR_CURVES evenly spaced taus."""
    entries = []
    for f in files:
        tau = tau_from_name(f)
        if tau is None:
            warn(f"cannot read tau from file name {os.path.basename(f)}; skipped")
            continue
        entries.append((tau, f))
    if not entries:
        return False
    entries.sort()
    if len(entries) > MAX_ERR_CURVES:
        idx = np.unique(np.round(np.linspace(0, len(entries) - 1, MAX_ERR_CURVES)).astype(int))
        entries = [entries[i] for i in idx]

    fig, ax = plt.subplots(figsize=(8, 5.5), constrained_layout=True)
    cmap = plt.get_cmap("viridis")
    for k, (tau, f) in enumerate(entries):
        d = read_csv(f, ERR_COLS)
        with np.errstate(divide="ignore", invalid="ignore"):
            le = np.log10(np.abs(d["err_y2"]))
        le[~np.isfinite(le)] = np.nan  # exact zeros have no logarithm
        unstable = tau_max is not None and tau >= tau_max
        ax.plot(d["time"], le, lw=1.1, ls="--" if unstable else "-",
                color=cmap(k / max(1, len(entries) - 1)),
                label=fr"$\tau$ = {tau:g} s" + (r" ($\geq \tau_{\mathrm{max}}$)" if unstable else ""))
    ax.set_xlabel("time [s]")
    ax.set_ylabel(r"$\log_{10} |y_2 - y_m|$  [$\log_{10}$ rad]")
    ttl = r"Heading error after a perturbation, per delay $\tau$"
    if tau_max is not None:
        ttl += fr" ($\tau_{{\mathrm{{max}}}}$ = {tau_max:.4g} s)"
    ax.set_title(ttl)
    ax.grid(True, alpha=0.35)
    ax.legend(loc="center left", bbox_to_anchor=(1.01, 0.5), fontsize=9, framealpha=0.85)
    fig.savefig(path, dpi=DPI)
    plt.close(fig)
    return True


def main():
    args = parse_args()
    import_libs()

    sweep_dir = args.sweep_dir
    if not os.path.isdir(sweep_dir):
        fail(f"sweep directory not found: {sweep_dir}")
    sw = read_csv(os.path.join(sweep_dir, "sweep.csv"), SWEEP_COLS)
    rt = read_csv(os.path.join(sweep_dir, "roots.csv"), ROOT_COLS)
    tau_max = pick_tau_max(sw["tau_max"])

    out_dir = args.out or sweep_dir
    try:
        os.makedirs(out_dir, exist_ok=True)
    except OSError as e:
        fail(f"cannot create output directory {out_dir}: {e.strerror}")

    written = []
    p = os.path.join(out_dir, "stability_chart.png")
    stability_chart(sw, rt, tau_max, p)
    written.append(p)

    err_files = sorted(glob.glob(os.path.join(sweep_dir, "errors_tau_*.csv")))
    if err_files:
        p = os.path.join(out_dir, "sweep_errors.png")
        if sweep_errors(err_files, tau_max, p):
            written.append(p)

    for p in written:
        print(p)


if __name__ == "__main__":
    main()

#!/usr/bin/python3
"""Plot a ddmr-study folder: STUDY_DIR/samples.csv, worst_*.csv, sensitivity.csv ->
study_histograms.png (one histogram per metric), study_scatter.png (each metric
against each varied parameter), study_worst.png (err_y2 of the worst samples) and,
when the folder has sensitivity.csv, study_sensitivity.png. Needs numpy and matplotlib.
"""

import argparse
import csv
import glob
import math
import os
import sys

PROG = os.path.basename(sys.argv[0]) if sys.argv and sys.argv[0] else "plot_study.py"
# samples.csv: sample, <varied keys...>, valid, <METRICS...>, stable
METRICS = ["max_abs_err_y2", "max_abs_err_y1", "settling_time", "overshoot",
           "peak_voltage", "peak_current", "growth_rate", "saturated_steps"]
UNITS = {"max_abs_err_y2": "rad", "max_abs_err_y1": "m/s", "settling_time": "s", "overshoot": "-",
         "peak_voltage": "V", "peak_current": "A", "growth_rate": "1/s",
         "saturated_steps": "-"}
DPI = 150


def save(fig, d, name):
    """Lays out, writes d/name and closes the figure; returns the path written."""
    import matplotlib.pyplot as plt  # imported by plot() before any figure exists
    fig.tight_layout()
    out = os.path.join(d, name)
    fig.savefig(out, dpi=DPI)
    plt.close(fig)
    return out


def fail(msg, code=2):
    """One-line error on stderr."""
    print(f"{PROG}: error: {msg}", file=sys.stderr)
    sys.exit(code)


def read_csv(path):
    try:
        with open(path, newline="") as f:
            rows = list(csv.reader(f))
    except OSError as e:
        fail(f"cannot read {path}: {e.strerror}")
    if not rows:
        fail(f"{path}: empty file")
    return rows[0], rows[1:]


def number(text):
    try:
        return float(text)
    except ValueError:
        return math.nan


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("study_dir", help="a ddmr-study --output folder")
    args = parser.parse_args()
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        import numpy as np
    except ImportError as e:
        fail(f"matplotlib or numpy is missing ({e}); install python3-matplotlib and python3-numpy", 3)

    d = args.study_dir
    header, rows = read_csv(os.path.join(d, "samples.csv"))
    missing = [c for c in ["sample", "valid", "stable"] + METRICS if c not in header]
    if missing:
        fail(f"{d}/samples.csv: missing columns {', '.join(missing)}")
    varied = header[1:header.index("valid")]
    col = {name: np.array([number(r[i]) for r in rows]) for i, name in enumerate(header)}
    valid = col["valid"] == 1
    stable = col["stable"] == 1
    written = []

    # Histograms, one per metric, of the valid samples whose figure exists.
    cols = 4
    lines = math.ceil(len(METRICS) / cols)
    fig, axes = plt.subplots(lines, cols, figsize=(4 * cols, 3.2 * lines), squeeze=False)
    for k, m in enumerate(METRICS):
        ax = axes[k // cols][k % cols]
        v = col[m][valid & np.isfinite(col[m])]
        ax.hist(v, bins=max(5, min(30, len(v) // 3 or 1)), color="tab:blue", alpha=0.8)
        ax.set_xlabel(f"{m} [{UNITS[m]}]")
        ax.set_ylabel("samples")
        ax.set_title(f"{len(v)} of {len(rows)} samples", fontsize=9)
    for k in range(len(METRICS), lines * cols):
        axes[k // cols][k % cols].axis("off")
    fig.suptitle(f"{os.path.basename(os.path.normpath(d))}: {int(valid.sum())} runs, "
                 f"{int((valid & ~stable).sum())} unstable")
    written.append(save(fig, d, "study_histograms.png"))

    # Each metric against each varied parameter; unstable samples in red.
    fig, axes = plt.subplots(len(METRICS), len(varied), figsize=(4 * len(varied), 2.4 * len(METRICS)),
                             squeeze=False)
    for i, m in enumerate(METRICS):
        for j, p in enumerate(varied):
            ax = axes[i][j]
            ok = valid & stable
            bad = valid & ~stable
            ax.scatter(col[p][ok], col[m][ok], s=8, color="tab:blue", label="stable")
            if bad.any():
                ax.scatter(col[p][bad], col[m][bad], s=12, color="tab:red", label="unstable")
            if i == len(METRICS) - 1:
                ax.set_xlabel(p)
            if j == 0:
                ax.set_ylabel(f"{m}\n[{UNITS[m]}]", fontsize=8)
            ax.tick_params(labelsize=7)
    written.append(save(fig, d, "study_scatter.png"))

    # The worst samples' error traces.
    worst = sorted(glob.glob(os.path.join(d, "worst_*.csv")))
    if worst:
        fig, ax = plt.subplots(figsize=(8, 4))
        for path in worst:
            h, r = read_csv(path)
            if h[:2] != ["time", "err_y2"]:
                fail(f"{path}: expected columns time,err_y2")
            t = np.array([number(x[0]) for x in r])
            e = np.array([number(x[1]) for x in r])
            ax.plot(t, e, lw=0.9, label=os.path.basename(path))
        ax.set_xlabel("time [s]")
        ax.set_ylabel("y2 - y_m [rad]")
        ax.set_title("the worst samples by max |y2 - y_m| (summary.json: worst)")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
        written.append(save(fig, d, "study_worst.png"))

    # The one-at-a-time sweep, when there is one: max |y2 - y_m| per parameter and sign.
    sens = os.path.join(d, "sensitivity.csv")
    if os.path.exists(sens):
        h, r = read_csv(sens)
        if h[:4] != ["parameter", "error", "max_abs_err_y2", "growth_rate"]:
            fail(f"{sens}: expected columns parameter,error,max_abs_err_y2,growth_rate")
        params = [p for p in dict.fromkeys(x[0] for x in r) if p != "nominal"]
        fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(12, 0.35 * len(params) + 1.5))
        y = np.arange(len(params))
        for ax, c, xlabel in ((ax1, 2, "max |y2 - y_m| [rad]"), (ax2, 3, "fitted rate of y2 - y_m [1/s]")):
            for sign, colour, off in ((1, "tab:red", -0.2), (-1, "tab:blue", 0.2)):
                vals = [next((number(x[c]) for x in r if x[0] == p and number(x[1]) * sign > 0), math.nan)
                        for p in params]
                ax.barh(y + off, vals, height=0.4, color=colour, label="+error" if sign > 0 else "-error")
            ax.set_yticks(y)
            ax.set_yticklabels([p.replace("plant_error.", "") for p in params], fontsize=8)
            ax.set_xlabel(xlabel)
            ax.grid(True, axis="x", alpha=0.3)
        ax1.set_xscale("log")
        ax1.legend(fontsize=8)
        ax2.axvline(0.0, color="k", lw=0.8)
        written.append(save(fig, d, "study_sensitivity.png"))

    print(f"{PROG}: wrote " + ", ".join(written))


if __name__ == "__main__":
    main()

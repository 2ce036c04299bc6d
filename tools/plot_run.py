#!/usr/bin/python3
"""Plot one ddmr-remote run: RUN_DIR/run.csv (+ optional summary.json) -> PNGs.

Figures 1 and 2 mirror the paper's "closed loop linear velocity / orientation
angle response"; the others show the actuator-level and internal signals.
Needs numpy and matplotlib (Debian python3-numpy, python3-matplotlib).
"""

import argparse
import json
import os
import sys
import warnings

PROG = os.path.basename(sys.argv[0]) if sys.argv and sys.argv[0] else "plot_run.py"

# Columns this script needs; anything else in run.csv is ignored.
REQUIRED = [
    "time", "w1", "r", "y1", "y1_model", "y2", "y_m", "err_y1", "err_y2",
    "omega_l", "omega_r", "phi_rate", "current_l", "current_r",
    "voltage_l", "voltage_r", "w2", "w2_tilde", "g", "pos_x", "pos_y",
]

DPI = 150


def fail(msg):
    """One-line error on stderr, exit status 2."""
    print(f"{PROG}: error: {msg}", file=sys.stderr)
    sys.exit(2)


def warn(msg):
    print(f"{PROG}: warning: {msg}", file=sys.stderr)


def parse_args():
    p = argparse.ArgumentParser(
        description="Plot a ddmr-remote run (RUN_DIR/run.csv, optional RUN_DIR/summary.json).",
        epilog="Writes fig1_linear_velocity.png, fig2_orientation.png, wheel_velocities.png, "
               "motor_currents.png, supply_voltages.png, tracking_errors.png, trajectory.png, "
               "control_signals.png.")
    p.add_argument("run_dir", metavar="RUN_DIR", help="directory containing run.csv")
    p.add_argument("--out", metavar="DIR", default=None,
                   help="output directory for the PNGs (default: RUN_DIR)")
    return p.parse_args()


def import_libs():
    """Import numpy/matplotlib (Agg backend) or exit with a hint."""
    global np, plt, ScalarFormatter
    try:
        import numpy as np
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        from matplotlib.ticker import ScalarFormatter
    except ImportError as e:
        print(f"{PROG}: error: numpy and matplotlib are required ({e}); "
              f"run deploy/install-deps.sh or use /usr/bin/python3", file=sys.stderr)
        sys.exit(2)


def read_csv(path, required):
    """Return {column: float array} for the required columns of a CSV file."""
    if not os.path.isfile(path):
        fail(f"file not found: {path}")
    try:
        with open(path, "r", encoding="utf-8-sig") as f:
            header = f.readline()
    except OSError as e:
        fail(f"cannot read {path}: {e.strerror}")
    names = [h.strip().strip('"') for h in header.strip().split(",")]
    if not header.strip():
        fail(f"{path}: empty file (no header row)")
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


def read_summary(path):
    """Optional summary.json -> dict (empty if absent or unreadable)."""
    if not os.path.isfile(path):
        return {}
    try:
        with open(path, "r", encoding="utf-8") as f:
            s = json.load(f)
        return s if isinstance(s, dict) else {}
    except (OSError, ValueError) as e:
        warn(f"ignoring {path}: {e}")
        return {}


def num(summary, key):
    """summary[key] as float, or None."""
    try:
        v = float(summary[key])
    except (KeyError, TypeError, ValueError):
        return None
    return v


def delay_text(summary):
    """E.g. 'τ = 0.3 s (τ_max = 0.5 s)' from the summary, '' if unknown."""
    tau, tmax = num(summary, "tau"), num(summary, "tau_max")
    parts = []
    if tau is not None:
        parts.append(f"$\\tau$ = {tau:g} s")
    if tmax is not None:
        parts.append(f"$\\tau_{{\\mathrm{{max}}}}$ = {tmax:g} s")
    if len(parts) == 2:
        return f"{parts[0]} ({parts[1]})"
    return ", ".join(parts)


def title(base, *extra):
    bits = [b for b in extra if b]
    return base + ("\n" + ", ".join(bits) if bits else "")


def sci_axis(ax):
    """Scientific notation on the y axis (errors are tiny)."""
    fmt = ScalarFormatter(useMathText=True)
    fmt.set_powerlimits((-2, 3))
    ax.yaxis.set_major_formatter(fmt)


def style(ax, ylabel, legend=True):
    ax.set_ylabel(ylabel)
    ax.grid(True, alpha=0.35)
    if legend and ax.get_legend_handles_labels()[0]:
        ax.legend(loc="best", fontsize=9, framealpha=0.85)


def max_abs(a):
    a = a[np.isfinite(a)]
    return float(np.max(np.abs(a))) if a.size else float("nan")


def save(fig, out_dir, name, written):
    path = os.path.join(out_dir, name)
    fig.savefig(path, dpi=DPI)
    plt.close(fig)
    written.append(path)


def response_figure(t, sig, ref, cmd, err, labels, ylabel, err_label, err_unit, ttl):
    """Two panels: output vs reference model (top), their difference (bottom)."""
    fig, (ax, axe) = plt.subplots(2, 1, figsize=(8, 6), sharex=True,
                                  gridspec_kw={"height_ratios": [3, 1.3]},
                                  constrained_layout=True)
    ax.plot(t, sig, color="tab:blue", lw=2.2, label=labels[0])
    ax.plot(t, ref, color="tab:orange", lw=1.4, ls="--", label=labels[1])
    ax.plot(t, cmd, color="0.45", lw=1.0, ls=":", label=labels[2])
    style(ax, ylabel)
    ax.set_title(ttl)
    axe.plot(t, err, color="tab:red", lw=1.0, label=err_label)
    axe.axhline(0.0, color="k", lw=0.6)
    sci_axis(axe)
    style(axe, f"error [{err_unit}]")
    axe.set_xlabel("time [s]")
    return fig


def main():
    args = parse_args()
    import_libs()

    run_dir = args.run_dir
    if not os.path.isdir(run_dir):
        fail(f"run directory not found: {run_dir}")
    d = read_csv(os.path.join(run_dir, "run.csv"), REQUIRED)
    summary = read_summary(os.path.join(run_dir, "summary.json"))

    out_dir = args.out or run_dir
    try:
        os.makedirs(out_dir, exist_ok=True)
    except OSError as e:
        fail(f"cannot create output directory {out_dir}: {e.strerror}")

    t = d["time"]
    dly = delay_text(summary)
    e1 = num(summary, "max_abs_err_y1")
    e2 = num(summary, "max_abs_err_y2")
    e1 = max_abs(d["err_y1"]) if e1 is None else e1
    e2 = max_abs(d["err_y2"]) if e2 is None else e2
    written = []

    # Figure 1 of the paper: linear velocity y1 vs the desired response.
    fig = response_figure(
        t, d["y1"], d["y1_model"], d["w1"], d["err_y1"],
        (r"$y_1$ (robot)", r"$y_{1,\mathrm{model}}$ (desired)", r"$w_1$ (command)"),
        "linear velocity [m/s]", r"$y_1 - y_{1,\mathrm{model}}$", "m/s",
        title("Closed loop linear velocity response", dly, f"max|err_y1| = {e1:.3g} m/s"))
    save(fig, out_dir, "fig1_linear_velocity.png", written)

    # Figure 2 of the paper: heading y2 vs the (downlink-shifted) model output.
    fig = response_figure(
        t, d["y2"], d["y_m"], d["r"], d["err_y2"],
        (r"$y_2$ (robot heading)", r"$y_m(t-\tau_{\mathrm{down}})$ (reference model)", r"$r$ (command)"),
        "orientation angle [rad]", r"$y_2 - y_m$", "rad",
        title("Closed loop orientation angle response", dly, f"max|err_y2| = {e2:.3g} rad"))
    save(fig, out_dir, "fig2_orientation.png", written)

    # Wheel angular velocities, plus the heading rate they produce.
    fig, (ax, ax2) = plt.subplots(2, 1, figsize=(8, 6), sharex=True, constrained_layout=True)
    ax.plot(t, d["omega_l"], color="tab:blue", lw=1.4, label=r"$\omega_l$ (left)")
    ax.plot(t, d["omega_r"], color="tab:green", lw=1.4, ls="--", label=r"$\omega_r$ (right)")
    style(ax, "wheel angular velocity [rad/s]")
    ax.set_title(title("Wheel angular velocities", dly))
    ax2.plot(t, d["phi_rate"], color="tab:purple", lw=1.4, label=r"$\dot\varphi$")
    style(ax2, "heading rate [rad/s]")
    ax2.set_xlabel("time [s]")
    save(fig, out_dir, "wheel_velocities.png", written)

    # Motor currents and supply voltages: left/right on one axis each.
    for name, kl, kr, sym, unit, ylabel, ttl in (
            ("motor_currents.png", "current_l", "current_r", "i", "A", "current [A]",
             "Motor armature currents"),
            ("supply_voltages.png", "voltage_l", "voltage_r", "V", "V", "supply voltage [V]",
             "Motor supply voltages")):
        fig, ax = plt.subplots(figsize=(8, 4.5), constrained_layout=True)
        ax.plot(t, d[kl], color="tab:blue", lw=1.4,
                label=f"${sym}_l$ (left), peak $|{sym}_l|$ = {max_abs(d[kl]):.3g} {unit}")
        ax.plot(t, d[kr], color="tab:green", lw=1.4, ls="--",
                label=f"${sym}_r$ (right), peak $|{sym}_r|$ = {max_abs(d[kr]):.3g} {unit}")
        style(ax, ylabel)
        ax.set_xlabel("time [s]")
        ax.set_title(title(ttl, dly))
        save(fig, out_dir, name, written)

    # Both tracking errors, linear scale with scientific notation.
    fig, (ax, ax2) = plt.subplots(2, 1, figsize=(8, 6), sharex=True, constrained_layout=True)
    ax.plot(t, d["err_y1"], color="tab:blue", lw=1.0,
            label=fr"$y_1 - y_{{1,\mathrm{{model}}}}$, max |·| = {max_abs(d['err_y1']):.3g}")
    ax.axhline(0.0, color="k", lw=0.6)
    sci_axis(ax)
    style(ax, r"$e_{y1}$ [m/s]")
    ax.set_title(title("Tracking errors", dly))
    ax2.plot(t, d["err_y2"], color="tab:red", lw=1.0,
             label=fr"$y_2 - y_m$, max |·| = {max_abs(d['err_y2']):.3g}")
    ax2.axhline(0.0, color="k", lw=0.6)
    sci_axis(ax2)
    style(ax2, r"$e_{y2}$ [rad]")
    ax2.set_xlabel("time [s]")
    save(fig, out_dir, "tracking_errors.png", written)

    # Planar path of the robot, equal axis scales.
    fig, ax = plt.subplots(figsize=(7, 6), constrained_layout=True)
    x, y = d["pos_x"], d["pos_y"]
    ax.plot(x, y, color="tab:blue", lw=1.6, label="path")
    ax.plot(x[0], y[0], "o", color="tab:green", ms=7, label=f"start (t = {t[0]:g} s)")
    ax.plot(x[-1], y[-1], "s", color="tab:red", ms=7, label=f"end (t = {t[-1]:g} s)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("X [m]")
    style(ax, "Y [m]")
    ax.set_title(title("Robot trajectory", dly))
    save(fig, out_dir, "trajectory.png", written)

    # Heading-loop control signals, one panel each (scales may differ).
    fig, axes = plt.subplots(3, 1, figsize=(8, 7), sharex=True, constrained_layout=True)
    for ax, key, sym, lab, col in zip(
            axes, ("w2", "w2_tilde", "g"), (r"$w_2$", r"$\tilde w_2$", r"$g$"),
            (r"$w_2$ (robot layer 2 output)", r"$\tilde w_2$ (operator command)",
             r"$g = G(s,z)\,r$ (feed-forward)"),
            ("tab:blue", "tab:orange", "tab:green")):
        ax.plot(t, d[key], color=col, lw=1.4, label=lab)
        style(ax, f"{sym} [rad]")
    axes[0].set_title(title("Heading control signals", dly))
    axes[-1].set_xlabel("time [s]")
    save(fig, out_dir, "control_signals.png", written)

    for p in written:
        print(p)


if __name__ == "__main__":
    main()

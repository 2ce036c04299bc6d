#!/usr/bin/python3
"""Delay histogram per link from a three-process run's netem_samples.csv.

    tools/plot_delays.py RUN_DIR [--out DIR]

Writes delay_histograms.png: per link (uplink, loop-back, downlink), the emulated network
delay of every offered sample, with the link's hold tau (from RUN_DIR/scenario.yaml when
present) and the counts of delivered, late and lost samples.
"""
import argparse
import os
import sys

LINKS = ["uplink", "loopback", "downlink"]
FATES = {0: "delivered", 1: "lost", 2: "late", 3: "duplicate offer"}


def holds_from_scenario(path):
    """tau_up, tau_down from the resolved scenario (plain text: no YAML dependency)."""
    up = down = None
    try:
        with open(path) as f:
            for line in f:
                s = line.strip()
                if s.startswith("tau_up:"):
                    up = float(s.split(":", 1)[1])
                elif s.startswith("tau_down:"):
                    down = float(s.split(":", 1)[1])
    except OSError:
        return None
    if up is None or down is None:
        return None
    return {"uplink": up, "loopback": up + down, "downlink": down}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run_dir")
    parser.add_argument("--out", help="output folder (default: RUN_DIR)")
    args = parser.parse_args()
    try:
        import numpy as np
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("plot_delays.py: needs numpy and matplotlib: run deploy/install-deps.sh (and use /usr/bin/python3)",
              file=sys.stderr)
        return 2
    path = os.path.join(args.run_dir, "netem_samples.csv")
    if not os.path.isfile(path):
        print(f"plot_delays.py: {path} not found (written by ddmr-netem)", file=sys.stderr)
        return 2
    data = np.genfromtxt(path, delimiter=",", names=True)
    if data.size == 0:
        print(f"plot_delays.py: {path} has no rows", file=sys.stderr)
        return 2
    data = np.atleast_1d(data)
    holds = holds_from_scenario(os.path.join(args.run_dir, "scenario.yaml"))
    fig, axes = plt.subplots(3, 1, figsize=(8, 9), constrained_layout=True)
    for index, (ax, name) in enumerate(zip(axes, LINKS)):
        rows = data[data["link"] == index]
        fate = rows["fate"].astype(int)
        counts = {FATES[k]: int(np.sum(fate == k)) for k in FATES}
        delays_ms = 1e3 * rows["network_delay"][(fate == 0) | (fate == 2)]
        if delays_ms.size:
            ax.hist(delays_ms, bins=100, color="tab:blue", alpha=0.8)
        if holds is not None:
            ax.axvline(1e3 * holds[name], color="tab:red", linestyle="--", label=f"hold tau = {holds[name]:g} s")
            ax.legend(loc="upper right")
        ax.set_title(f"{name}: " + ", ".join(f"{v} {k}" for k, v in counts.items() if v or k == "delivered"))
        ax.set_xlabel("emulated network delay [ms]")
        ax.set_ylabel("samples")
        ax.grid(alpha=0.3)
    out_dir = args.out or args.run_dir
    os.makedirs(out_dir, exist_ok=True)
    out = os.path.join(out_dir, "delay_histograms.png")
    fig.savefig(out, dpi=120)
    print(out)
    return 0


if __name__ == "__main__":
    sys.exit(main())

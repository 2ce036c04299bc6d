#!/usr/bin/env bash
# Smoke test for tools/plot_run.py and tools/plot_sweep.py: synthetic CSVs in a
# temp dir, every expected PNG must exist and be non-empty, and bad input must
# give exit status 2 with a useful message. Prints "N passed, N failed".
set -u

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
py=/usr/bin/python3
run_py="$root/tools/plot_run.py"
sweep_py="$root/tools/plot_sweep.py"

if ! "$py" -c 'import numpy, matplotlib' 2>/dev/null; then
  echo "test_plots: $py lacks numpy/matplotlib; run deploy/install-deps.sh" >&2
  echo "0 passed, 1 failed"
  exit 1
fi

tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

passed=0
failed=0
ok()  { passed=$((passed + 1)); echo "PASS: $1"; }
bad() { failed=$((failed + 1)); echo "FAIL: $1"; }

# Synthetic data: a short run (with an extra, non-numeric column that must be
# ignored), a sweep with one impossible fit, a root grid and three error files.
"$py" - "$tmp" <<'EOF'
import sys, numpy as np
d = sys.argv[1]
import os
for sub in ("run", "sweep", "badrun"):
    os.makedirs(os.path.join(d, sub))
t = np.linspace(0.0, 2.0, 201)
step = (t >= 0.5) * (1 - np.exp(-10 * np.clip(t - 0.5, 0, None)))
cols = {
    "time": t, "w1": 0.5 + 0.05 * (t >= 0.5), "r": 1 + 0.2 * (t >= 0.5),
    "y1": 0.5 + 0.05 * step, "y1_model": 0.5 + 0.05 * step,
    "y2": 1 + 0.2 * step + 1e-6 * np.sin(9 * t), "y_m": 1 + 0.2 * step,
    "err_y1": 1e-7 * np.sin(5 * t), "err_y2": 1e-6 * np.sin(9 * t),
    "omega_l": 5 + step, "omega_r": 5 + 1.2 * step, "phi_rate": np.gradient(step, t),
    "current_l": 0.3 + 0.1 * step, "current_r": 0.3 + 0.2 * step,
    "voltage_l": 2.5 + step, "voltage_r": 2.6 + step,
    "w2": 1 + 0.2 * step, "w2_tilde": 1 + 0.2 * step, "g": 0.86 + 0.17 * step,
    "pos_x": 0.5 * t * np.cos(1 + 0.2 * step), "pos_y": 0.5 * t * np.sin(1 + 0.2 * step),
}
def write(path, names, rows, extra=None):
    with open(path, "w") as f:
        f.write(",".join(names + ([extra[0]] if extra else [])) + "\n")
        for row in rows:
            f.write(",".join(f"{v:.9g}" for v in row) + ("," + extra[1] if extra else "") + "\n")
names = list(cols)
write(f"{d}/run/run.csv", names, np.column_stack([cols[n] for n in names]), ("note", "abc"))
with open(f"{d}/run/summary.json", "w") as f:
    f.write('{"tau": 0.3, "tau_max": 0.5, "max_abs_err_y2": 1e-6}\n')
# Same run without the "current_l" column.
bad = [n for n in names if n != "current_l"]
write(f"{d}/badrun/run.csv", bad, np.column_stack([cols[n] for n in bad]))

taus = np.array([0.3, 0.4, 0.5, 0.6, 0.7])
alpha = np.array([-1.166, -0.387, 0.0, 0.214, 0.3397])
fit = alpha * 1.001
fit[0] = np.nan
with open(f"{d}/sweep/sweep.csv", "w") as f:
    f.write("tau,fitted_rate,rightmost_root_real,rightmost_root_imag,tau_max\n")
    for a, b, c in zip(taus, fit, alpha):
        f.write(f"{a:g},{b:.9g},{c:.9g},3.1,0.5\n")
tf = np.linspace(0.0, 0.8, 41)
write(f"{d}/sweep/roots.csv", ["tau", "root_real", "root_imag"],
      np.column_stack([tf, np.interp(tf, taus, alpha), np.full_like(tf, 3.1)]))
te = np.linspace(0.0, 10.0, 101)
for a, c in zip(taus[::2], alpha[::2]):
    write(f"{d}/sweep/errors_tau_{a:.2f}.csv", ["time", "err_y2"],
          np.column_stack([te, 0.01 * np.exp(c * te) * np.cos(3.1 * te)]))
EOF
if [ $? -ne 0 ]; then
  echo "test_plots: could not generate synthetic data" >&2
  echo "0 passed, 1 failed"
  exit 1
fi

# check_pngs NAME DIR FILE...: every FILE exists in DIR and is non-empty.
check_pngs() {
  local name="$1" dir="$2" f missing=""
  shift 2
  for f in "$@"; do
    [ -s "$dir/$f" ] || missing+=" $f"
  done
  if [ -z "$missing" ]; then ok "$name"; else bad "$name (missing or empty:$missing)"; fi
}

# 1. plot_run.py on a good run, output into --out.
if "$py" "$run_py" "$tmp/run" --out "$tmp/out_run" >"$tmp/run.log" 2>&1; then
  ok "plot_run.py exits 0"
else
  bad "plot_run.py exits 0 (see below)"; cat "$tmp/run.log"
fi
run_pngs=(fig1_linear_velocity.png fig2_orientation.png wheel_velocities.png
          motor_currents.png supply_voltages.png tracking_errors.png
          trajectory.png control_signals.png)
check_pngs "plot_run.py writes all PNGs" "$tmp/out_run" "${run_pngs[@]}"
if [ "$(grep -c '\.png$' "$tmp/run.log")" -eq "${#run_pngs[@]}" ]; then
  ok "plot_run.py prints the files written"
else
  bad "plot_run.py prints the files written"
fi

# 2. Default output directory is RUN_DIR.
"$py" "$run_py" "$tmp/run" >/dev/null 2>&1
check_pngs "plot_run.py defaults to RUN_DIR" "$tmp/run" "${run_pngs[@]}"

# 3. plot_sweep.py on a sweep with error files.
if "$py" "$sweep_py" "$tmp/sweep" --out "$tmp/out_sweep" >"$tmp/sweep.log" 2>&1; then
  ok "plot_sweep.py exits 0"
else
  bad "plot_sweep.py exits 0 (see below)"; cat "$tmp/sweep.log"
fi
check_pngs "plot_sweep.py writes all PNGs" "$tmp/out_sweep" stability_chart.png sweep_errors.png

# 4. A missing column: exit 2 and the column is named.
"$py" "$run_py" "$tmp/badrun" --out "$tmp/out_bad" >"$tmp/bad.log" 2>&1
rc=$?
if [ "$rc" -eq 2 ] && grep -q "current_l" "$tmp/bad.log"; then
  ok "missing column -> exit 2 naming it"
else
  bad "missing column -> exit 2 naming it (rc=$rc: $(head -c 300 "$tmp/bad.log"))"
fi

# 5. A missing file and a header-only file: exit 2.
mkdir -p "$tmp/empty" "$tmp/hdr"
"$py" "$run_py" "$tmp/empty" >/dev/null 2>&1
rc=$?
[ "$rc" -eq 2 ] && ok "missing run.csv -> exit 2" || bad "missing run.csv -> exit 2 (rc=$rc)"
head -n 1 "$tmp/sweep/sweep.csv" >"$tmp/hdr/sweep.csv"
cp "$tmp/sweep/roots.csv" "$tmp/hdr/"
"$py" "$sweep_py" "$tmp/hdr" >/dev/null 2>&1
rc=$?
[ "$rc" -eq 2 ] && ok "empty sweep.csv -> exit 2" || bad "empty sweep.csv -> exit 2 (rc=$rc)"

# 6. --help works.
if "$py" "$run_py" --help >/dev/null 2>&1 && "$py" "$sweep_py" --help >/dev/null 2>&1; then
  ok "--help"
else
  bad "--help"
fi

echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]

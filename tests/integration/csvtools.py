"""CSV and JSON arithmetic for the integration tests (run with /usr/bin/python3, numpy).

    csvtools.py SUBCOMMAND ARGS...

Each subcommand prints what it measured and exits 0 when its check holds, 1 when it
does not (2 on bad input). See the functions below for the subcommands.
"""
import json
import math
import re
import sys

import numpy as np

LINKS = ("uplink", "loopback", "downlink")
STAT_FIELDS = ("received", "delivered", "lost", "late", "duplicated", "reordered", "truncated")


def read_csv(path):
    """Header and a float matrix (one row per line)."""
    with open(path) as f:
        header = f.readline().strip().split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    if data.size == 0:
        data = np.zeros((0, len(header)))
    return header, data


def column(header, data, name):
    return data[:, header.index(name)]


def ticks(seconds):
    """Times [s] on the 1 ms grid as integer ms."""
    return np.rint(np.asarray(seconds) * 1000.0).astype(np.int64)


def netem_stats(netem_summary):
    """The netem's final per-link statistics: {link: {field: int}} from netem_summary.json."""
    with open(netem_summary) as f:
        summary = json.load(f)
    return {link: {k: int(summary[link][k]) for k in STAT_FIELDS} for link in LINKS}


def dotted(tree, key):
    """tree["a"]["b"]... for KEY "a.b..." (a number picks a list's element); a KeyError
    names the part that is missing."""
    node = tree
    for part in key.split("."):
        if isinstance(node, list):
            node = node[int(part)]
        elif isinstance(node, dict) and part in node:
            node = node[part]
        else:
            raise KeyError("%s: no '%s'" % (key, part))
    return node


def cmd_compare(a, b, tol):
    """compare A.csv B.csv TOL: same header, same number of rows, every column within TOL."""
    tol = float(tol)
    ha, da = read_csv(a)
    hb, db = read_csv(b)
    if ha != hb:
        print("headers differ:\n  %s\n  %s" % (",".join(ha), ",".join(hb)))
        return 1
    print("rows: %d vs %d" % (len(da), len(db)))
    if da.shape != db.shape:
        return 1
    diff = np.abs(da - db)
    diff[np.isnan(da) & np.isnan(db)] = 0.0
    worst = np.nanmax(diff, axis=0) if len(diff) else np.zeros(len(ha))
    worst[np.isnan(worst)] = np.inf
    j = int(np.argmax(worst))
    print("max abs difference %.3e (column %s)" % (worst[j], ha[j]))
    bad = [(ha[k], worst[k]) for k in range(len(ha)) if not worst[k] <= tol]
    for name, w in bad:
        i = int(np.nanargmax(np.abs(da[:, ha.index(name)] - db[:, ha.index(name)])))
        print("  column %s: %.3e at time %.3f" % (name, w, da[i, 0]))
    return 0 if not bad else 1


def cmd_same_rows(a, b):
    """same_rows A.csv B.csv: the same lines in any order (an interleaving may differ)."""
    with open(a) as f:
        la = sorted(f.read().splitlines())
    with open(b) as f:
        lb = sorted(f.read().splitlines())
    print("%d vs %d lines" % (len(la), len(lb)))
    return 0 if la == lb else 1


def cmd_stats_vs_sim(netem_summary, summary):
    """stats_vs_sim netem_summary.json summary.json: the netem's final stats equal the simulator's."""
    got = netem_stats(netem_summary)
    with open(summary) as f:
        want = json.load(f)
    ok = True
    for link in LINKS:
        g = got.get(link)
        w = {k: want[link][k] for k in STAT_FIELDS}
        if g != w:
            ok = False
            print("%s: netem %s\n%s  sim   %s" % (link, g, " " * len(link), w))
        else:
            print("%s: %s" % (link, " ".join("%s %d" % (k, w[k]) for k in STAT_FIELDS)))
    return 0 if ok else 1


def cmd_recorded_stats(netem_stats_csv, netem_summary):
    """recorded_stats netem_stats.csv netem_summary.json: the recorder's last row of each link is the
    netem's final statistics (what the operator's summary and netem_stats.csv report)."""
    header, data = read_csv(netem_stats_csv)
    final = netem_stats(netem_summary)
    ok = True
    for i, link in enumerate(LINKS):
        rows = data[column(header, data, "link") == i]
        if len(rows) == 0:
            print("%s: no row recorded; the netem's final: %s" % (link, final.get(link)))
            ok = False
            continue
        last = {k: int(rows[-1, header.index(k)]) for k in STAT_FIELDS}
        want = final.get(link)
        if last != want:
            ok = False
            print("%s: last recorded (t = %.3f s) %s\n  netem's final %s" % (link, rows[-1, 0], last, want))
        else:
            print("%s: last recorded row equals the netem's final stats" % link)
    return 0 if ok else 1


def cmd_same_tick_values(run_csv, operator_csv, *names):
    """same_tick_values run.csv operator.csv COL...: run.csv's COL at t is the operator's
    COL of its tick at t, exactly (the recorder takes the report in force at t)."""
    hr, dr = read_csv(run_csv)
    ho, do = read_csv(operator_csv)
    index = {t: k for k, t in enumerate(ticks(column(ho, do, "time")))}
    tr = ticks(column(hr, dr, "time"))
    rows = np.array([index.get(t, -1) for t in tr])
    ok = bool(np.all(rows >= 0))
    if not ok:
        print("%d run.csv times have no operator tick" % int(np.sum(rows < 0)))
        return 1
    for name in names:
        a = column(hr, dr, name)
        b = column(ho, do, name)[rows]
        differ = np.nonzero(a != b)[0]
        if len(differ):
            ok = False
            k = differ[0]
            print("%s: %d of %d rows differ from the operator's tick at the same time, first at t = %.3f s "
                  "(run.csv %.17g, operator.csv %.17g)" % (name, len(differ), len(a), dr[k, 0], a[k], b[k]))
        else:
            print("%s: all %d rows equal the operator's value at the same tick" % (name, len(a)))
    return 0 if ok else 1


def cmd_heading_delay(operator_csv, robot_csv, tau):
    """heading_delay operator.csv robot.csv TAU_UP: operator psi5, psi6 at tick t equal the
    robot's phi, phi_rate at t - tau (exactly) for t >= tau; and not at t - tau + 1 ms."""
    shift = int(round(float(tau) * 1000.0))
    ho, do = read_csv(operator_csv)
    hr, dr = read_csv(robot_csv)
    to = ticks(column(ho, do, "time"))
    tr = ticks(column(hr, dr, "time"))
    at = {t: k for k, t in enumerate(tr)}
    sel = np.nonzero(to >= shift)[0]
    src = np.array([at.get(t - shift, -1) for t in to[sel]])
    if len(sel) == 0 or np.any(src < 0):
        print("robot.csv does not cover the operator's ticks minus tau")
        return 1
    d5 = column(ho, do, "psi5")[sel] - column(hr, dr, "phi")[src]
    d6 = column(ho, do, "psi6")[sel] - column(hr, dr, "phi_rate")[src]
    print("%d ticks: max |psi5(t) - phi(t - tau)| = %.3e rad, max |psi6(t) - phi'(t - tau)| = %.3e rad/s, "
          "%d and %d not exactly equal" % (len(sel), np.max(np.abs(d5)), np.max(np.abs(d6)),
                                           np.count_nonzero(d5), np.count_nonzero(d6)))
    # Discrimination: one sample newer (t - tau + 1 ms) must not match everywhere.
    src1 = np.array([at.get(t - shift + 1, -1) for t in to[sel]])
    ok1 = src1 >= 0
    d1 = column(ho, do, "psi5")[sel][ok1] - column(hr, dr, "phi")[src1[ok1]]
    print("against phi(t - tau + 1 ms) instead: %d of %d differ (the check can tell 1 ms apart)"
          % (np.count_nonzero(d1), len(d1)))
    return 0 if np.count_nonzero(d5) == 0 and np.count_nonzero(d6) == 0 and np.count_nonzero(d1) > 0 else 1


def cmd_never_early(operator_csv, robot_csv, tau, min_on_time):
    """never_early operator.csv robot.csv TAU_UP MIN_FRACTION (real time): the operator's
    psi5 at tick t never equals the robot's phi at a stamp after t - tau (it never used a
    sample before stamp + tau), and it equals phi(t - tau) exactly (the sample was in
    hand in time, extrapolation age 0) in at least MIN_FRACTION of the ticks."""
    shift = int(round(float(tau) * 1000.0))
    ho, do = read_csv(operator_csv)
    hr, dr = read_csv(robot_csv)
    to = ticks(column(ho, do, "time"))
    tr = ticks(column(hr, dr, "time"))
    phi = dict(zip(tr.tolist(), column(hr, dr, "phi").tolist()))
    psi5 = column(ho, do, "psi5")
    on_time = early = counted = 0
    for k, t in enumerate(to.tolist()):
        if t < shift or (t - shift) not in phi:
            continue
        counted += 1
        if psi5[k] == phi[t - shift]:
            on_time += 1
        # Newer samples: up to 50 ms beyond what was due.
        if any(phi.get(t - shift + j) == psi5[k] and phi.get(t - shift + j) != phi[t - shift] for j in range(1, 51)):
            early += 1
    fraction = on_time / counted if counted else 0.0
    print("%d ticks: %d used phi(t - tau) exactly (%.1f %%), %d used a sample before it was due"
          % (counted, on_time, 100.0 * fraction, early))
    return 0 if counted > 0 and early == 0 and fraction >= float(min_on_time) else 1


def cmd_late_rows(samples_csv, link, hold):
    """late_rows netem_samples.csv LINK HOLD: prints the number of offers of LINK whose
    network delay exceeds HOLD [s] (integer ns), and of those with fate late (2)."""
    header, data = read_csv(samples_csv)
    rows = data[column(header, data, "link") == int(link)]
    delay_ns = np.rint(rows[:, header.index("network_delay")] * 1e9).astype(np.int64)
    hold_ns = int(round(float(hold) * 1e9))
    over = int(np.sum(delay_ns > hold_ns))
    late = int(np.sum(rows[:, header.index("fate")] == 2))
    print(over, late)
    return 0


def cmd_delay_range(samples_csv, link, lo, hi):
    """delay_range netem_samples.csv LINK LO HI: every delivered offer's delay in [LO, HI] s."""
    header, data = read_csv(samples_csv)
    rows = data[(column(header, data, "link") == int(link)) & (column(header, data, "fate") == 0)]
    d = rows[:, header.index("network_delay")]
    print("%d delivered offers, network delay %.6f .. %.6f s, mean %.6f s" % (len(d), d.min(), d.max(), d.mean()))
    return 0 if len(d) > 0 and d.min() >= float(lo) - 1e-9 and d.max() <= float(hi) + 1e-9 else 1


def cmd_fate_count(samples_csv, link, fate):
    """fate_count netem_samples.csv LINK FATE: prints the number of offers with that fate."""
    header, data = read_csv(samples_csv)
    rows = data[(column(header, data, "link") == int(link)) & (column(header, data, "fate") == int(fate))]
    print(len(rows))
    return 0


def cmd_netem_stat(netem_summary, link, field):
    """netem_stat netem_summary.json LINK FIELD: prints one final statistic of the netem."""
    print(netem_stats(netem_summary)[link][field])
    return 0


def cmd_sim_stat(summary, link, field):
    """sim_stat summary.json LINK FIELD: prints one of the simulator's link statistics."""
    with open(summary) as f:
        print(json.load(f)[link][field])
    return 0


def cmd_json(path, *keys):
    """json FILE.json KEY...: prints the value at each KEY, a dotted path (robot_rows,
    loopback_screen.rejected, loop_timing.robot.missed), separated by spaces; numbers and
    strings as they are, anything else (true, false, null, an object) as JSON."""
    if not keys:
        raise ValueError("json FILE KEY...: no KEY")
    with open(path) as f:
        tree = json.load(f)
    out = []
    for key in keys:
        value = dotted(tree, key)
        if isinstance(value, bool) or not isinstance(value, (int, float, str)):
            out.append(json.dumps(value, sort_keys=True))
        else:
            out.append(str(value))
    print(" ".join(out))
    return 0


def cmd_ordered(path, *keys):
    """ordered FILE.json KEY...: the values at the dotted KEYs are numbers in non-decreasing
    order (e.g. loop_timing.min_ns loop_timing.mean_ns loop_timing.max_ns); prints them."""
    with open(path) as f:
        tree = json.load(f)
    values = [dotted(tree, k) for k in keys]
    print(" <= ".join("%s %s" % (k, v) for k, v in zip(keys, values)))
    if len(values) < 2 or not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values):
        print("not %d numbers" % len(values))
        return 1
    return 0 if all(a <= b for a, b in zip(values, values[1:])) else 1


def cmd_past_gate(netem_summary, kept):
    """past_gate netem_summary.json KEPT (real time): for each link, the releases kept as
    past their gate are the first min(released_past_gate, KEPT), each with scheduled_ns <
    actual_ns and in time order, and the run's steady-clock epoch is there; prints the
    counts."""
    with open(netem_summary) as f:
        tree = json.load(f)
    ok = isinstance(tree.get("epoch_steady_ns"), int) and tree["epoch_steady_ns"] > 0
    counts = []
    for link in ("uplink", "loopback", "downlink"):
        count, kept_rows = tree[link]["released_past_gate"], tree["past_gate"][link]
        counts.append("%s %d" % (link, count))
        actual = [r["actual_ns"] for r in kept_rows]
        ok = ok and len(kept_rows) == min(count, int(kept)) and actual == sorted(actual)
        ok = ok and all(r["scheduled_ns"] < r["actual_ns"] for r in kept_rows)
    print(", ".join(counts) + ("" if ok else " (inconsistent)"))
    return 0 if ok else 1


def cmd_slowest(netem_summary, kept):
    """slowest netem_summary.json KEPT (real time): for each link, the slowest releases kept
    are min(release_errors, KEPT), in scheduled order, and the slowest of them is the
    link's release_error_max_ns; prints the largest error of each link [us]."""
    with open(netem_summary) as f:
        tree = json.load(f)
    ok, largest = True, []
    for link in ("uplink", "loopback", "downlink"):
        stats, rows = tree[link], tree["slowest_releases"][link]
        scheduled = [r["scheduled_ns"] for r in rows]
        worst = max((r["error_ns"] for r in rows), default=None)
        largest.append("%s %s us" % (link, "-" if worst is None else "%.0f" % (worst / 1e3)))
        ok = ok and len(rows) == min(stats["release_errors"], int(kept)) and scheduled == sorted(scheduled)
        ok = ok and (worst is None or worst == stats["release_error_max_ns"])
    print(", ".join(largest) + ("" if ok else " (inconsistent)"))
    return 0 if ok else 1


def cmd_bernoulli(netem_summary, link, p):
    """bernoulli netem_summary.json LINK P: lost / received within 4 binomial sigmas of P."""
    s = netem_stats(netem_summary)[link]
    n, k, p = s["received"], s["lost"], float(p)
    sigma = math.sqrt(p * (1 - p) / n)
    rate = k / n
    print("%s: lost %d of %d = %.5f, expected %.5f +- %.5f (4 sigma)" % (link, k, n, rate, p, 4 * sigma))
    return 0 if abs(rate - p) <= 4 * sigma else 1


def cmd_gilbert_elliott(netem_summary, link, p, r, h, k, nsigma):
    """gilbert_elliott netem_summary.json LINK P R H K NSIGMA: lost / received against the stationary
    rate (r (1 - k) + p (1 - h)) / (p + r), within NSIGMA standard deviations of the rate
    over n samples (the state's autocorrelation lambda = 1 - p - r widens it)."""
    p, r, h, k, nsigma = map(float, (p, r, h, k, nsigma))
    s = netem_stats(netem_summary)[link]
    n, lost = s["received"], s["lost"]
    bad = p / (p + r)  # stationary P(Bad)
    rate = (r * (1 - k) + p * (1 - h)) / (p + r)
    lam = 1 - p - r
    # Var of the mean loss indicator: state part (loss probabilities 1-h in Bad, 1-k in Good)
    # with the chain's correlation, plus the per-sample Bernoulli part within each state.
    state_var = (k - h) ** 2 * bad * (1 - bad) * (1 + lam) / (1 - lam)
    within = bad * h * (1 - h) + (1 - bad) * k * (1 - k)
    sigma = math.sqrt((state_var + within) / n)
    got = lost / n
    print("%s: lost %d of %d = %.5f, stationary rate %.5f +- %.5f (%.0f sigma)"
          % (link, lost, n, got, rate, nsigma * sigma, nsigma))
    return 0 if abs(got - rate) <= nsigma * sigma else 1


def local_maxima_rate(run_csv, after=2.0, floor=1e-9):
    header, data = read_csv(run_csv)
    t = column(header, data, "time")
    e = np.abs(column(header, data, "err_y2"))
    i = np.arange(1, len(e) - 1)
    peak = i[(e[i] > e[i - 1]) & (e[i] >= e[i + 1]) & (t[i] > after) & (e[i] > floor)]
    if len(peak) < 3:
        return None, len(peak)
    slope = np.polyfit(t[peak], np.log(e[peak]), 1)[0]
    return slope, len(peak)


def cmd_growth(run_csv, root, rel):
    """growth run.csv ROOT REL: the decay/growth rate of err_y2 (least squares on the log of
    the local maxima of |err_y2| after 2 s, above 1e-9) within REL of ROOT [1/s]."""
    rate, n = local_maxima_rate(run_csv)
    root, rel = float(root), float(rel)
    if rate is None:
        print("only %d local maxima" % n)
        return 1
    print("fitted rate %+.5f 1/s from %d maxima, rightmost root %+.5f 1/s, relative difference %.2f %%"
          % (rate, n, root, 100 * abs(rate - root) / abs(root)))
    return 0 if abs(rate - root) <= rel * abs(root) else 1


def cmd_max_abs(csv, name):
    """max_abs FILE COLUMN: prints max |COLUMN| (nan if any value is not finite)."""
    header, data = read_csv(csv)
    c = column(header, data, name)
    print(np.max(np.abs(c)) if np.all(np.isfinite(c)) else float("nan"))
    return 0


def cmd_complete(csv):
    """complete FILE: ends with a newline, every line has the header's number of fields,
    and every field after the header is a finite number."""
    with open(csv, "rb") as f:
        text = f.read().decode()
    if not text.endswith("\n"):
        print("%s: the last line is not terminated: %r" % (csv, text[-80:]))
        return 1
    lines = text.splitlines()
    width = len(lines[0].split(","))
    for n, line in enumerate(lines[1:], start=2):
        fields = line.split(",")
        if len(fields) != width:
            print("%s line %d: %d fields, header has %d" % (csv, n, len(fields), width))
            return 1
    try:
        if len(lines) > 1:
            [float(x) for x in lines[-1].split(",")]
    except ValueError:
        print("%s: the last line does not parse: %r" % (csv, lines[-1]))
        return 1
    print("%s: %d lines, all complete" % (csv.rsplit("/", 1)[-1], len(lines)))
    return 0


def soak_errors(run_csv):
    """time, |y2 - y_m|, |y1 - y1_model|, seconds since the latest change of r (run.csv)."""
    with open(run_csv) as f:
        header = f.readline().strip().split(",")
    cols = [header.index(n) for n in ("time", "y2", "y_m", "y1", "y1_model", "r")]
    d = np.loadtxt(run_csv, delimiter=",", skiprows=1, usecols=cols, ndmin=2)
    t = d[:, 0]
    e2 = np.abs(d[:, 1] - d[:, 2])
    e1 = np.abs(d[:, 3] - d[:, 4])
    e2[~np.isfinite(e2)] = np.inf
    e1[~np.isfinite(e1)] = np.inf
    changes = np.r_[0, np.nonzero(np.diff(d[:, 5]))[0] + 1] if len(t) else np.zeros(0, dtype=int)
    since = t - t[changes][np.searchsorted(t[changes], t, side="right") - 1] if len(t) else t
    return t, e2, e1, since


def windows_check(t, e, window, bound, ratio, label, extra=None):
    """Per WINDOW [s]: max of e (rows selected by extra, if given); every max < bound and
    the last window's max <= ratio x the second's. Prints one line per window."""
    n = int(math.ceil(round(t[-1] / window, 6))) if len(t) else 0
    maxima = []
    for k in range(n):
        lo, hi = k * window, (k + 1) * window
        sel = (t >= lo) & (t < hi)
        if extra is not None:
            sel &= extra
        if not np.any(sel):
            print("window %2d [%5g, %5g) s: no rows" % (k + 1, lo, hi))
            return 1
        i = np.argmax(e[sel])
        maxima.append(e[sel][i])
        print("window %2d [%5g, %5g) s, %6d rows: %s = %.3e rad (at %.3f s)"
              % (k + 1, lo, hi, int(np.sum(sel)), label, e[sel][i], t[sel][i]))
    if n < 2:
        print("fewer than 2 windows")
        return 1
    worst = max(maxima)
    drift = maxima[-1] / maxima[1] if maxima[1] > 0 else float("inf")
    print("worst window %.3e rad (bound %.1e); last / second window = %.3f (at most %g)" % (worst, bound, drift, ratio))
    return 0 if worst < bound and drift <= ratio else 1


def cmd_window_max(run_csv, window, bound, ratio):
    """window_max run.csv WINDOW BOUND RATIO (the soak): max |y2 - y_m| over each WINDOW [s]
    of the run below BOUND [rad], and the last window's at most RATIO times the second's
    (no drift; RATIO inf: printed only). max |y1 - y1_model| is printed alongside."""
    t, e2, e1, _ = soak_errors(run_csv)
    print("max |y1 - y1_model| over the run = %.3e m/s" % np.max(e1))
    return windows_check(t, e2, float(window), float(bound), float(ratio), "max |y2 - y_m|")


def cmd_settled_max(run_csv, window, settled, bound, ratio="inf"):
    """settled_max run.csv WINDOW SETTLED BOUND [RATIO] (the soak): per WINDOW [s], max
    |y2 - y_m| over the rows at least SETTLED [s] after the latest step of r (the loop at
    rest, where the matching error is ~1e-9 and a late command, constant by then, is
    extrapolated exactly): below BOUND [rad] in every window, and with RATIO the last
    window's at most RATIO times the second's. A drift of the loop shows here first."""
    t, e2, _, since = soak_errors(run_csv)
    return windows_check(t, e2, float(window), float(bound), float(ratio),
                         "max |y2 - y_m| >= %g s after a step of r" % float(settled), since >= float(settled))


def cmd_rss_growth(samples, fraction, bound_mib, heading_samples=None):
    """rss_growth SAMPLES FRACTION BOUND_MIB [HEADING_SAMPLES] (the soak): SAMPLES has lines
    "wall_s name pid vmrss_kib rssanon_kib", taken every ~2 s. Per process: VmRSS at the
    last sample minus VmRSS at the first sample at or after FRACTION of that process's
    sampled span (after warm-up) is below BOUND_MIB; prints first / at FRACTION / last /
    peak and, with HEADING_SAMPLES (the run's total), the growth per heading sample."""
    fraction, bound = float(fraction), float(bound_mib) * 1024.0
    per = {}
    with open(samples) as f:
        for line in f:
            w = line.split()
            if len(w) != 5:
                continue
            per.setdefault(w[1], []).append((float(w[0]), int(w[3]), int(w[4])))
    ok = True
    for name in ("ddmr-netem", "ddmr-operator", "ddmr-robot"):
        rows = per.get(name, [])
        if len(rows) < 5:
            print("%-13s only %d RSS samples" % (name, len(rows)))
            ok = False
            continue
        t0, t1 = rows[0][0], rows[-1][0]
        mark = next(r for r in rows if r[0] >= t0 + fraction * (t1 - t0))
        first, last = rows[0], rows[-1]
        growth = last[1] - mark[1]
        peak = max(r[1] for r in rows)
        per_sample = ""
        if heading_samples is not None and t1 > t0:
            n = float(heading_samples) * (t1 - mark[0]) / (t1 - t0)
            per_sample = ", %+.1f B per heading sample (%.0f samples)" % (growth * 1024.0 / n, n)
        good = growth < bound
        ok = ok and good
        print("%-13s %2d samples over %5.1f s: VmRSS first %7.1f MiB, at %2.0f %% (t %5.1f s) %7.1f MiB, "
              "last %7.1f MiB, peak %7.1f MiB; RssAnon at %2.0f %% %7.1f MiB, last %7.1f MiB; "
              "growth after warm-up %+.2f MiB (bound %g MiB)%s%s"
              % (name, len(rows), t1 - t0, first[1] / 1024.0, 100 * fraction, mark[0] - t0, mark[1] / 1024.0,
                 last[1] / 1024.0, peak / 1024.0, 100 * fraction, mark[2] / 1024.0, last[2] / 1024.0,
                 growth / 1024.0, bound / 1024.0, per_sample, "" if good else "  <-- TOO MUCH"))
    return 0 if ok else 1


def cmd_link_accounting(netem_summary, max_pending):
    """link_accounting netem_summary.json MAX_PENDING (the soak): per link, received = delivered +
    lost + late + pending (duplicate offers, not printed, counted in pending) with
    0 <= pending <= MAX_PENDING."""
    stats = netem_stats(netem_summary)
    ok = True
    for link in LINKS:
        s = stats.get(link)
        if s is None or any(k not in s for k in STAT_FIELDS):
            print("%s: no final statistics in %s" % (link, netem_summary))
            ok = False
            continue
        pending = s["received"] - s["delivered"] - s["lost"] - s["late"]
        good = 0 <= pending <= int(max_pending)
        ok = ok and good
        print("%-8s received %d = delivered %d + lost %d + late %d + pending/duplicate offers %d%s"
              % (link, s["received"], s["delivered"], s["lost"], s["late"], pending, "" if good else "  <-- MISMATCH"))
    return 0 if ok else 1


def cmd_binomial(netem_summary, link, p, nsigma):
    """binomial netem_summary.json LINK P NSIGMA: lost / received within NSIGMA binomial sigmas of P."""
    s = netem_stats(netem_summary)[link]
    n, k, p, nsigma = s["received"], s["lost"], float(p), float(nsigma)
    sigma = math.sqrt(p * (1 - p) / n)
    rate = k / n
    print("%s: lost %d of %d = %.5f, expected %.5f +- %.5f (%g sigma), %.2f sigma off"
          % (link, k, n, rate, p, nsigma * sigma, nsigma, abs(rate - p) / sigma))
    return 0 if abs(rate - p) <= nsigma * sigma else 1


def cmd_fates(samples_csv, netem_summary):
    """fates netem_samples.csv netem_summary.json: per link, netem_samples.csv has one row per offer
    (rows = received) and as many lost / late rows as the final statistics count."""
    counts = {}
    with open(samples_csv) as f:
        f.readline()
        for line in f:
            w = line.split(",")
            key = (int(w[1]), int(w[2]))
            counts[key] = counts.get(key, 0) + 1
    stats = netem_stats(netem_summary)
    ok = True
    for i, link in enumerate(LINKS):
        s = stats[link]
        rows = sum(v for (l, _), v in counts.items() if l == i)
        by_fate = [counts.get((i, fate), 0) for fate in range(4)]
        good = rows == s["received"] and by_fate[1] == s["lost"] and by_fate[2] == s["late"]
        ok = ok and good
        print("%-8s %d rows (received %d): scheduled %d, lost %d (stats %d), late %d (stats %d), duplicate offers %d%s"
              % (link, rows, s["received"], by_fate[0], by_fate[1], s["lost"], by_fate[2], s["late"], by_fate[3],
                 "" if good else "  <-- MISMATCH"))
    return 0 if ok else 1



# --- Fault tests (tests/integration/test_fault_*.sh) ---------------------------------

MODE_NAMES = {1: "closed_loop", 2: "grace", 3: "stopping", 4: "stopped"}


def cmd_all_finite(*paths):
    """all_finite FILE...: every field after the header of every FILE is a finite number
    and every FILE has rows; prints rows and non-finite fields per file."""
    ok = True
    for path in paths:
        with open(path) as f:
            lines = f.read().splitlines()
        bad = 0
        for n, line in enumerate(lines[1:], start=2):
            for x in line.split(","):
                try:
                    v = float(x)
                except ValueError:
                    v = math.nan
                if not math.isfinite(v):
                    if bad == 0:
                        print("%s line %d: %s" % (path.rsplit("/", 1)[-1], n, line[:120]))
                    bad += 1
        print("%s: %d rows, %d non-finite fields" % (path.rsplit("/", 1)[-1], len(lines) - 1, bad))
        ok = ok and bad == 0 and len(lines) > 1
    return 0 if ok else 1


def cmd_mode_sequence(csv, col="mode"):
    """mode_sequence FILE [COLUMN]: prints the modes in the order the rows go through them,
    as NAME@TIME (the first row at which each appears), e.g. "closed_loop@0.000 grace@3.644"."""
    header, data = read_csv(csv)
    t = column(header, data, "time")
    m = column(header, data, col)
    if len(m) == 0:
        print("")
        return 1
    starts = np.r_[0, np.nonzero(np.diff(m))[0] + 1]
    print(" ".join("%s@%.3f" % (MODE_NAMES.get(int(m[i]), "mode%g" % m[i]), t[i]) for i in starts))
    return 0


def cmd_max_abs_in_modes(csv, name, modes, settle="0"):
    """max_abs_in_modes FILE COLUMN MODES [SETTLE]: prints max |COLUMN| over the rows whose mode
    is one of MODES (comma-separated codes, 1 closed_loop .. 4 stopped) and that come at
    least SETTLE [s] after the mode was entered, then how many rows those are ("none 0" if
    there are none; nan if a value is not finite)."""
    header, data = read_csv(csv)
    want = [float(x) for x in modes.split(",")]
    t = column(header, data, "time")
    m = column(header, data, "mode")
    entered = t.copy()
    for k in range(1, len(t)):
        if m[k] == m[k - 1]:
            entered[k] = entered[k - 1]
    sel = np.isin(m, want) & (t - entered >= float(settle) - 1e-9)
    c = column(header, data, name)[sel]
    if len(c) == 0:
        print("none 0")
    else:
        print("%.6g %d" % (np.max(np.abs(c)) if np.all(np.isfinite(c)) else float("nan"), len(c)))
    return 0


def cmd_tail_max_abs(csv, name, seconds):
    """tail_max_abs FILE COLUMN SECONDS: prints max |COLUMN| over the rows with time within
    SECONDS of the last row's time (inclusive), then the rows used and the window start
    (nan if a value is not finite)."""
    header, data = read_csv(csv)
    t = column(header, data, "time")
    if len(t) == 0:
        print("nan 0 nan")
        return 1
    sel = t >= t[-1] - float(seconds) - 1e-9
    c = column(header, data, name)[sel]
    print("%.3e %d %.3f" % (np.max(np.abs(c)) if np.all(np.isfinite(c)) else float("nan"), len(c), t[sel][0]))
    return 0


def cmd_value_at(csv, name, time):
    """value_at FILE COLUMN TIME: prints COLUMN at the last row with time <= TIME."""
    header, data = read_csv(csv)
    t = column(header, data, "time")
    k = int(np.searchsorted(t, float(time) + 1e-9, side="right")) - 1
    if k < 0:
        print("nan")
        return 1
    print("%.9g" % column(header, data, name)[k])
    return 0


def cmd_fate_stamps(samples_csv, link, fate, lo=None, hi=None):
    """fate_stamps netem_samples.csv LINK FATE [FROM TO]: prints "COUNT FIRST LAST": the offers
    of LINK with FATE (0 delivered, 1 lost, 2 late, 3 duplicate), stamped in [FROM, TO) [s]
    if given, and their first and last stamp [s]."""
    header, data = read_csv(samples_csv)
    rows = data[(column(header, data, "link") == int(link)) & (column(header, data, "fate") == int(fate))]
    t = np.sort(rows[:, 0])
    if lo is not None:
        t = t[(t >= float(lo) - 1e-9) & (t < float(hi) - 1e-9)]
    print("%d %s %s" % (len(t), "%.3f" % t[0] if len(t) else "nan", "%.3f" % t[-1] if len(t) else "nan"))
    return 0


def cmd_log_run_time(robot_log, wall, start_delay):
    """log_run_time ROBOT_STDOUT WALL START_DELAY (real time): the run time [s] of the wall-clock
    instant WALL [s since the epoch, e.g. bash's $EPOCHREALTIME], from the robot's
    "[info] engaged:" line (logged right after it chose t = 0 at START_DELAY from then;
    spdlog stamps it to the millisecond): WALL - (that line's time + START_DELAY)."""
    import datetime
    pattern = re.compile(r"^\[(\d{4}-\d\d-\d\d \d\d:\d\d:\d\d\.\d{3})\] \[info\] engaged:")
    with open(robot_log) as f:
        for line in f:
            m = pattern.match(line)
            if m:
                logged = datetime.datetime.strptime(m.group(1), "%Y-%m-%d %H:%M:%S.%f").timestamp()
                print("%.4f" % (float(wall) - (logged + float(start_delay))))
                return 0
    print("nan")
    return 1


COMMANDS = {name[4:]: f for name, f in globals().items() if name.startswith("cmd_")}

if __name__ == "__main__":
    if len(sys.argv) < 2 or sys.argv[1] not in COMMANDS:
        print("subcommands: " + ", ".join(sorted(COMMANDS)))
        sys.exit(2)
    try:
        sys.exit(COMMANDS[sys.argv[1]](*sys.argv[2:]))
    except (OSError, ValueError, KeyError, IndexError, TypeError) as e:
        print("csvtools %s: %s: %s" % (sys.argv[1], type(e).__name__, e), file=sys.stderr)
        sys.exit(2)

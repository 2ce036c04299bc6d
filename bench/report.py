"""bench/run.sh's report: reads the files a run left in OUT, writes OUT/results.json, the
plots (OUT/bench_*.png) and the Markdown block; with --docs DIR, also copies the plots to
DIR/img and replaces the block between <!-- bench:begin --> and <!-- bench:end --> of
DIR/performance.md (appended when the file has none), leaving the rest of the file alone.

  /usr/bin/python3 bench/report.py report OUT [--docs DIR]
  /usr/bin/python3 bench/report.py cyclictest-p99 FILE     (prints the p99 [us])
"""
import glob
import json
import os
import re
import shutil
import statistics
import sys

BEGIN, END = "<!-- bench:begin -->", "<!-- bench:end -->"
LEAD_US = 2000.0  # run.release_lead's default (core::RunSettings), the netem's lead
LINKS = ("uplink", "loopback", "downlink")  # a netem's links, in the order it releases them
TARGETS = {"netem_p99_to_cyclictest": 1.2, "hop_to_raw": 1.5, "lockstep_x": 10.0, "inprocess_x": 200.0,
           "robots": 16}


def fail(message):
    sys.stderr.write("report.py: " + message + "\n")
    sys.exit(1)


def read_json(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError) as e:
        fail("cannot read %s: %s" % (path, e))


def cyclictest(path):
    """min, mean, p99 and max [us] and the sample count of a `cyclictest -q -h` output."""
    hist, fields = [], {}
    with open(path) as f:
        for line in f:
            m = re.match(r"^(\d+)\s+(\d+)\s*$", line)
            if m:
                hist.append((int(m.group(1)), int(m.group(2))))
                continue
            m = re.match(r"^# (Total|Min Latencies|Avg Latencies|Max Latencies|Histogram Overflows):\s+(\d+)", line)
            if m:
                fields[m.group(1)] = int(m.group(2))
    if "Total" not in fields or not hist:
        fail("%s holds no cyclictest histogram" % path)
    total, count, p99 = fields["Total"], 0, None
    for us, n in hist:
        count += n
        if count >= 0.99 * total:
            p99 = us
            break
    if p99 is None:  # in the overflow bin
        p99 = fields["Max Latencies"]
    return {"min_us": fields["Min Latencies"], "mean_us": fields["Avg Latencies"], "p99_us": p99,
            "max_us": fields["Max Latencies"], "samples": total, "overflows": fields.get("Histogram Overflows", 0)}


def time_file(path):
    """user + system CPU [s] and peak RSS [MB] of a /usr/bin/time -f "%U %S %M" file."""
    with open(path) as f:
        parts = f.read().split()
    if len(parts) < 3:
        fail("%s: expected 'user system maxrss'" % path)
    return {"cpu_s": float(parts[0]) + float(parts[1]), "rss_mb": int(parts[2]) / 1024.0}


def rss_of(folder, name):
    """The largest peak RSS [MB] and the summed CPU [s] of the processes called `name`."""
    files = glob.glob(os.path.join(folder, name + ".*"))
    if not files:
        return None
    runs = [time_file(p) for p in files]
    return {"rss_mb": max(r["rss_mb"] for r in runs), "cpu_s": sum(r["cpu_s"] for r in runs), "processes": len(runs)}


def netem_table(path):
    """The rows, the largest N within the bound, and the CPUs the netem ran on (None: any)."""
    rows, best, cpus = [], None, None
    with open(path) as f:
        for line in f:
            if line.startswith("netem cpus: ") and line.split()[-1] != "any":
                cpus = {int(c) for c in line.split()[-1].split(",")}
            parts = line.split()
            if len(parts) == 6 and parts[0].isdigit():
                rows.append({"robots": int(parts[0]), "worst_p99_us": float(parts[1]),
                             "median_p99_us": float(parts[2]), "late": int(parts[3]), "received": int(parts[4]),
                             "past_gate": int(parts[5])})
            m = re.search(r"bound (?:<=|≤)? ?.*: (\d+)$", line)
            if line.startswith("largest N") and m:
                best = int(m.group(1))
    if not rows:
        fail("%s: no result rows (netem_robots.sh: %s)" % (path, open(path).read().strip()[-300:]))
    return rows, best, cpus


def loop(report):
    return {"min_us": report["min_ns"] / 1e3, "mean_us": report["mean_ns"] / 1e3, "sd_us": report["stddev_ns"] / 1e3,
            "p99_us": report["p99_ns"] / 1e3, "max_us": report["max_ns"] / 1e3, "missed": report["missed"],
            "samples": report["samples"]}


def link(stats):
    return {"min_us": stats["release_error_min_ns"] / 1e3, "mean_us": stats["release_error_mean_ns"] / 1e3,
            "p99_us": stats["release_error_p99_ns"] / 1e3, "max_us": stats["release_error_max_ns"] / 1e3,
            "late": stats["late"], "received": stats["received"]}


def ratios(line):
    return [float(x) for x in re.findall(r"([0-9.]+)x real time", line)]


def collect(out):
    r = {"host": {}}
    with open(os.path.join(out, "host.txt")) as f:
        for line in f:
            key, _, value = line.partition(": ")
            r["host"][key] = value.strip()
    r["cyclictest"] = {"other": cyclictest(os.path.join(out, "cyclictest_other.txt"))}
    fifo = os.path.join(out, "cyclictest_fifo.txt")
    if os.path.exists(fifo):
        r["cyclictest"]["fifo"] = cyclictest(fifo)

    r["hop"] = {}
    for path in sorted(glob.glob(os.path.join(out, "probe_*[a-z].json"))):
        if path.endswith(".writer.json"):
            continue
        with open(path) as f:
            lines = [l for l in f if l.startswith("{")]
        if not lines:
            fail("%s: the probe printed no result" % path)
        h = json.loads(lines[-1])
        key = "%s_%s_%s" % (h["layer"], h["type"], h["transport"])
        w = time_file(os.path.join(out, "rss", "probe_writer.%s.%s.%s" % (h["layer"], h["type"], h["transport"])))
        rd = time_file(os.path.join(out, "rss", "probe_reader.%s.%s.%s" % (h["layer"], h["type"], h["transport"])))
        writer = read_json(path[:-len(".json")] + ".writer.json")
        # CPU per sample, writer + reader, over the samples only (no start-up, no discovery).
        h["cpu_per_sample_us"] = (writer["writer_cpu_us"] + h["reader_cpu_us"]) / max(1, h["received"])
        h["rss_mb"] = max(w["rss_mb"], rd["rss_mb"])
        r["hop"][key] = h

    r["netem"] = {}
    for path in sorted(glob.glob(os.path.join(out, "netem_robots_k*.txt"))):
        k = int(re.search(r"_k(\d+)\.txt$", path).group(1))
        rows, best, cpus = netem_table(path)
        for row in rows:
            row["worst_link"] = worst_link_of(kept_summaries(os.path.join(out, "netem_k%d" % k), row["robots"]),
                                              1_000_000)
        probes = os.path.join(out, "timer_floor_netem_k%d" % k)
        r["netem"][k] = {"rows": with_timer_floor(rows, probes, cpus), "largest_within_bound": best,
                         "cpus": sorted(cpus) if cpus else None,
                         "rss": rss_of(os.path.join(out, "rss", "netem_k%d" % k), "netem"),
                         # The one-robot run's releases past their gate, and the probe beside it.
                         "one_robot_past_gate": past_gate_of(read_json(os.path.join(out, "netem_k%d" % k, "n1",
                                                                                    "r1.json"))),
                         "timer_probe": read_json(os.path.join(probes, "n1.json"))}
    # 1, 4 and 16 robots on 100 Hz links, one netem, their phases aligned or spread.
    r["netem_100hz"] = {}
    for phases in ("aligned", "spread"):
        path = os.path.join(out, "netem_robots_100hz_%s.txt" % phases)
        if os.path.exists(path):
            rows = netem_table(path)[0]
            for row in rows:
                summaries = kept_summaries(os.path.join(out, "netem_100hz_%s" % phases), row["robots"])
                row["worst_p99_per_link_us"] = worst_p99_per_link(summaries)
                row["worst_link"] = worst_link_of(summaries, 10_000_000)
            r["netem_100hz"][phases] = {"rows": rows}

    rt = os.path.join(out, "realtime")
    summary = read_json(os.path.join(rt, "summary.json"))
    robot = read_json(os.path.join(rt, "robot_summary.json"))
    netem = read_json(os.path.join(rt, "netem_summary.json"))
    r["realtime"] = {"robot_loop": loop(robot["loop_timing"]),
                     "operator_loop": loop(summary["loop_timing"]["operator"]),
                     "links": {name: link(netem[name]) for name in LINKS},
                     "max_abs_err_y2": summary["max_abs_err_y2"], "max_abs_err_y1": summary["max_abs_err_y1"],
                     "rss": {p: rss_of(os.path.join(out, "rss", "realtime"), p) for p in ("robot", "netem", "operator")}}
    inproc = read_json(os.path.join(out, "tau", "paper-inprocess", "summary.json"))
    r["realtime"]["inprocess_max_abs_err_y2"] = inproc["max_abs_err_y2"]
    # The releases past their gate, and the timer probe that ran beside the job.
    r["realtime"]["past_gate"] = past_gate_of(netem)
    r["timer_probe"] = read_json(os.path.join(out, "timer_floor.json"))
    # The scheduler the nodes ran on, as the netem's log names it ("netem: real time:
    # SCHED_FIFO 20, ..." or "netem: real time: normal scheduler, ...").
    with open(os.path.join(rt, "logs", "netem.log")) as f:
        m = re.search(r"netem: real time: (SCHED_FIFO \d+|normal scheduler)", f.read())
    if not m:
        fail("%s: the netem's log does not say which scheduler it ran on" % os.path.join(rt, "logs", "netem.log"))
    r["realtime"]["scheduler"] = "SCHED_OTHER" if m.group(1) == "normal scheduler" else m.group(1)

    with open(os.path.join(out, "lockstep_speed.txt")) as f:
        text = f.read()
    runs = [x for line in text.splitlines() if line.startswith("run ") for x in ratios(line)]
    if not runs:
        fail("lockstep_speed.txt: no run finished: %s" % text.strip()[-300:])
    waits, periods, telemetry = [], [], []
    for rs in sorted(glob.glob(os.path.join(out, "lockstep", "run*", "robot_summary.json"))):
        s = read_json(rs)
        waits.append(s["lockstep_waits"])
        periods.append(s["heading_samples_sent"])
        telemetry.append((s["telemetry_rows"], s["telemetry_samples"]))
    scen = os.path.join(out, "lockstep", "run1", "scenario.yaml")
    durations = [float(x) for x in re.findall(r"lockstep, ([0-9.]+) s in", text)]
    r["lockstep"] = {"duration_s": sum(durations) / len(durations) if durations else 0, "runs_x": runs, "median_x": statistics.median(runs), "robot_waits": waits,
                     "periods": periods, "telemetry": telemetry, "rss": {p: rss_of(os.path.join(out, "rss", "lockstep"), p)
                                                 for p in ("robot", "netem", "operator")},
                     "rates": scenario_rates(scen)}
    with open(os.path.join(out, "sim_speed.txt")) as f:
        text = f.read()
    runs = [x for line in text.splitlines() if line.startswith("run ") for x in ratios(line)]
    if not runs:
        fail("sim_speed.txt: %s" % text.strip()[-300:])
    r["inprocess"] = {"runs_x": runs, "median_x": statistics.median(runs),
                      "rss": time_file(os.path.join(out, "rss", "bench_sim_speed"))}

    with open(os.path.join(out, "accuracy_vs_rate.md")) as f:
        r["accuracy_vs_rate_md"] = f.read().strip()
    r["accuracy_vs_tau"] = []
    for path in glob.glob(os.path.join(out, "tau", "[0-9]*", "summary.json")):
        s = read_json(path)
        r["accuracy_vs_tau"].append({"tau_up": float(os.path.basename(os.path.dirname(path))), "tau": s["tau"],
                                     "tau_max": s["tau_max"], "max_abs_err_y2": s["max_abs_err_y2"],
                                     "max_abs_err_y1": s["max_abs_err_y1"]})
    r["accuracy_vs_tau"].sort(key=lambda e: e["tau_up"])
    return r


def scenario_rates(path):
    """rates.sensor, rates.operator, rates.record [Hz] of a resolved scenario.yaml."""
    rates, inside = {}, False
    with open(path) as f:
        for line in f:
            if re.match(r"^rates:", line):
                inside = True
                continue
            if inside and not line.startswith(" "):
                break
            m = re.match(r"^\s+(sensor|operator|record):\s*([0-9.eE+-]+)", line)
            if inside and m:
                rates[m.group(1)] = float(m.group(2))
    if len(rates) != 3:
        fail("%s: rates.sensor, rates.operator and rates.record not all found" % path)
    return rates


def kept_summaries(keep_dir, robots):
    """The netem_summary.json of each of the N robots of one row, robot 1 first, as
    bench/netem_robots.sh kept them (DDMR_BENCH_KEEP: DIR/n<N>/r<k>.json)."""
    return [read_json(os.path.join(keep_dir, "n%d" % robots, "r%d.json" % k)) for k in range(1, robots + 1)]


def worst_p99_per_link(summaries):
    """The worst release-error p99 [us] of each link over the robots of one row."""
    worst = {}
    for netem in summaries:
        for name in LINKS:
            worst[name] = max(worst.get(name, 0.0), netem[name]["release_error_p99_ns"] / 1e3)
    return worst


def worst_link_of(summaries, period_ns):
    """The link with the worst release-error p99 over the robots of one row (robot k: the
    k-th summary), and its slowest releases at their instants on the host's steady clock
    [ns] (netem_summary.json keeps each link's 64 slowest), for recurring_phase."""
    worst = None
    for k, netem in enumerate(summaries, start=1):
        for name in LINKS:
            p99 = netem[name]["release_error_p99_ns"] / 1e3
            if worst is None or p99 > worst["p99_us"]:
                slowest = netem.get("slowest_releases", {}).get(name)
                worst = {"robot": k, "link": name, "p99_us": p99, "period_ns": period_ns,
                         "slowest": None if slowest is None else
                         [(netem["epoch_steady_ns"] + x["scheduled_ns"], x["error_ns"]) for x in slowest]}
    return worst


# Periods [ms] at which a link's slow releases are looked for recurring: the host's own
# periodic work (a 100 ms one here, measured in docs/performance.md) and the netem's.
RECURRENCE_PERIODS_MS = (10, 20, 50, 100, 200, 250, 500, 1000)
# The periods of the netem's own work (deploy/dds/profiles.xml and the statistics): a
# recurrence at one of them may be the netem's, at any other it is not.
NETEM_PERIODS_MS = {10: "the stream writers' heartbeat", 50: "the telemetry writers' heartbeat",
                    250: "the writers' liveliness", 500: "the participants' announcements",
                    1000: "the link statistics"}
PHASE_WINDOW_NS = 500_000  # ± around the phase: a stall of a few 100 us, and the release's own jitter


def recurring_phase(instants_ns, period_ns):
    """Whether the instants recur at one phase of a longer period, and of which. For each
    candidate P (RECURRENCE_PERIODS_MS, a multiple of the link's own period and longer):
    the most instants within ± PHASE_WINDOW_NS of one phase of P. P qualifies when that
    holds at least 5 of them, at least half, and at least 3 times the share chance puts
    there (a link releases at P / period phases of P, so one phase holds period / P of its
    releases). Instants at one phase of P are at one phase of every divisor of P too, so
    the answer is the longest P that qualifies and keeps at least 3/4 of the share of each
    qualifying divisor (at twice the true period the instants split between two phases).
    Returns (P [ms], phase [ms]: the mean of those at it, count) or None."""
    n = len(instants_ns)
    if n < 5:
        return None
    found = {}  # P [ms] -> (share, phase [ns], count), the qualifying ones
    for p_ms in RECURRENCE_PERIODS_MS:
        p = p_ms * 1_000_000
        if p <= period_ns or p % period_ns:
            continue
        phases = sorted(t % p for t in instants_ns)
        best, at = 0, 0
        for start in phases:
            # Every phase within [start, start + 2 windows], the circle closed at P; the
            # phase is their mean.
            offsets = [(x - start) % p for x in phases if (x - start) % p <= 2 * PHASE_WINDOW_NS]
            if len(offsets) > best:
                best, at = len(offsets), (start + sum(offsets) / len(offsets)) % p
        if best >= max(5, n / 2.0, 3.0 * n * period_ns / p):
            found[p_ms] = (best / n, at, best)
    for p_ms in sorted(found, reverse=True):
        share = found[p_ms][0]
        if all(share >= 0.75 * found[q][0] for q in found if q < p_ms and p_ms % q == 0):
            return (p_ms, found[p_ms][1] / 1e6, found[p_ms][2])
    return None


def beyond_bound(row, bound_us):
    """For a row beyond the bound: its worst link's releases past the bound, and whether
    they recur at one phase of a longer period (recurring_phase)."""
    w = row.get("worst_link")
    if w is None or w["slowest"] is None:
        return None
    past = [t for t, error in w["slowest"] if error > bound_us * 1e3]
    return {"robot": w["robot"], "link": w["link"], "p99_us": w["p99_us"], "past_bound": len(past),
            "kept": len(w["slowest"]), "recurring": recurring_phase(past, w["period_ns"])}


def probe_threads_on(probe, cpus):
    """The timer probe's threads on `cpus` (None: every CPU's)."""
    return [t for t in probe["threads"] if cpus is None or t["cpu"] in cpus]


def timer_p99_on(probe, cpus):
    """The timer probe's worst p99 [us] over its threads on `cpus` (None: every CPU): how
    late the host woke a SCHED_FIFO sleeper where the netem ran, while it ran."""
    p99 = [t["p99_us"] for t in probe_threads_on(probe, cpus)]
    if not p99:
        fail("the timer probe ran no thread on the netem's CPUs %s" % sorted(cpus))
    return max(p99)


def with_timer_floor(rows, probe_dir, cpus):
    """Each row's timer floor of the same minutes: the probe bench/netem_robots.sh ran beside
    that N (DDMR_BENCH_PROBE: DIR/n<N>.json)."""
    for row in rows:
        row["timer_p99_us"] = timer_p99_on(read_json(os.path.join(probe_dir, "n%d.json" % row["robots"])), cpus)
    return rows


def past_gate_of(netem):
    """A netem_summary.json's releases past their gate (run time) and its run's epoch
    (steady clock), for judge_past_gate."""
    return {"epoch_steady_ns": netem["epoch_steady_ns"],
            "links": {name: {"count": netem[name]["released_past_gate"],
                             "came_in_late": netem[name]["past_gate_came_in_late"],
                             "kept": netem["past_gate"][name]} for name in LINKS}}


def judge_past_gate(releases, probe, own_only=False, cpus=None):
    """The lead target, moment by moment: "no late sample at the default lead whenever the
    host's timer max is below the lead". A release the netem made after its gate (stamp +
    hold: no transport can bring it in time) is excused when the timer probe, on any CPU,
    was itself held back by the lead or more within the interval that made it late: from
    its scheduled release to its actual one, or from its stamp on when it came in too late
    for a release at stamp + hold - lead (its source was late). Every other one counts
    against the target. Only the first releases of each link are kept
    (netem_summary.json), so only those are judged. own_only: judge only those that came
    in in time, the netem's own lateness (where the sources are a stand-in load). cpus:
    the CPUs the netem was pinned to, whose stalls alone can excuse it (None: any CPU's)."""
    def counted(cpu):
        return cpus is None or cpu in cpus
    all_stalls = [(d, d + late) for cpu, d, late in probe["stalls"] if counted(cpu)]
    stalls = [(a, b) for a, b in all_stalls if b - a >= LEAD_US * 1e3]
    epoch = releases["epoch_steady_ns"]
    links = releases["links"]
    judged = excused = 0
    # For those not excused: the longest stall of the probe (any kept, >= its threshold)
    # within the same interval [us], and how long after its end the release left [us].
    unexcused_stall_us, after_stall_us = [], []
    for link in links.values():
        for x in link["kept"]:
            if own_only and x["came_in_late"]:
                continue
            start = epoch + (x["stamp_ns"] if x["came_in_late"] else x["scheduled_ns"])
            end = epoch + x["actual_ns"]
            judged += 1
            if any(a <= end and start <= b for a, b in stalls):
                excused += 1
                continue
            near = [(b - a, b) for a, b in all_stalls if a <= end and start <= b]
            if near:
                length, stall_end = max(near)
                unexcused_stall_us.append(length / 1e3)
                after_stall_us.append((end - stall_end) / 1e3)
            else:
                unexcused_stall_us.append(0.0)
    count = {n: l["count"] - (l["came_in_late"] if own_only else 0) for n, l in links.items()}
    past_gate = sum(count.values())
    return {"past_gate": past_gate, "past_gate_per_link": count,
            "past_gate_judged": judged, "past_gate_during_stall": excused,
            "past_gate_unexcused": judged - excused, "probe_stalls_over_lead": len(stalls),
            "unexcused_stall_us": unexcused_stall_us, "unexcused_after_stall_us": after_stall_us,
            "probe_threshold_us": probe["threshold_us"],
            "probe_max_us": max(t["max_us"] for t in probe_threads_on(probe, cpus)),
            "probe_scheduler": ", ".join(sorted({t["scheduler"] for t in probe["threads"]})),
            "late_target_met": judged == past_gate and judged - excused == 0}


def derive(r):
    """Ratios to the floors and the targets, from the measured figures only."""
    floor = r["cyclictest"]["other"]
    d = {"cyclictest_p99_us": floor["p99_us"], "cyclictest_max_us": floor["max_us"]}
    raw, ours = r["hop"]["raw_heading_udp"], r["hop"]["ddmr_heading_udp"]
    d["hop_mean_to_raw"] = {t: r["hop"]["ddmr_%s_udp" % t]["mean_us"] / r["hop"]["raw_%s_udp" % t]["mean_us"]
                            for t in ("heading", "command")}
    d["hop_p99_to_raw"] = {t: r["hop"]["ddmr_%s_udp" % t]["p99_us"] / r["hop"]["raw_%s_udp" % t]["p99_us"]
                           for t in ("heading", "command")}
    # The target on the median: one scheduling hiccup of a loaded host moves the mean by more
    # than the layer costs.
    d["hop_p50_to_raw"] = {t: r["hop"]["ddmr_%s_udp" % t]["p50_us"] / r["hop"]["raw_%s_udp" % t]["p50_us"]
                           for t in ("heading", "command")}
    d["hop_target_met"] = all(v <= TARGETS["hop_to_raw"] for v in d["hop_p50_to_raw"].values())
    # The netem: within the bound means worst p99 <= 1.2x cyclictest p99, and no release
    # after its gate (a sample that came in late from its source is the source's, counted apart).
    bound = TARGETS["netem_p99_to_cyclictest"] * floor["p99_us"]
    d["netem_bound_us"] = bound
    served = {"1 kHz": 0, "100 Hz": 0}
    runs = [("1 kHz", n) for n in r["netem"].values()] + [("100 Hz", n) for n in r["netem_100hz"].values()]
    for rate, n in runs:
        for row in n["rows"]:
            row["ratio_to_cyclictest"] = row["worst_p99_us"] / floor["p99_us"]
            if "timer_p99_us" in row:  # the 1 kHz runs, which ran the probe beside them
                row["ratio_to_timer"] = row["worst_p99_us"] / row["timer_p99_us"]
            row["late_fraction"] = row["late"] / row["received"] if row["received"] else None
            row["within"] = row["worst_p99_us"] <= bound and row["past_gate"] == 0
            if row["within"]:
                served[rate] = max(served[rate], row["robots"])
            elif row["worst_p99_us"] > bound:
                row["beyond_bound"] = beyond_bound(row, bound)
    d["robots_within_bound"] = served
    d["robots_target_met"] = max(served.values()) >= TARGETS["robots"]
    links = r["realtime"]["links"]
    d["realtime_link_ratio"] = {name: l["p99_us"] / floor["p99_us"] for name, l in links.items()}
    # The lead against the timer of the scheduler the nodes ran on: SCHED_FIFO where
    # permitted (their default priority 20; cyclictest measures that floor at 80, above
    # nothing else that runs here), else the normal one.
    fifo_nodes = r["realtime"]["scheduler"].startswith("SCHED_FIFO") and "fifo" in r["cyclictest"]
    d["lead_floor"] = r["cyclictest"]["fifo"] if fifo_nodes else floor
    d["lead_floor_name"] = "SCHED_FIFO, as the nodes ran" if fifo_nodes else "SCHED_OTHER, as the nodes ran"
    one = r["netem"][min(r["netem"])]["rows"][0]
    d["main_job_lead"] = judge_past_gate(r["realtime"]["past_gate"], r["timer_probe"])
    # The one-robot, one-netem run too, where the load stands in for the robot and the
    # operator: the netem's own late releases only.
    pinned = set(r["netem"][1]["cpus"]) if r["netem"][1]["cpus"] else None
    d["one_robot_lead"] = judge_past_gate(r["netem"][1]["one_robot_past_gate"], r["netem"][1]["timer_probe"],
                                          own_only=True, cpus=pinned)
    d["one_robot_lead"]["cpus"] = r["netem"][1]["cpus"]
    d["late_target_met"] = d["main_job_lead"]["late_target_met"] and d["one_robot_lead"]["late_target_met"]
    d["netem_1robot_ratio"] = one["ratio_to_cyclictest"]
    if "fifo" in r["cyclictest"]:
        d["netem_1robot_ratio_fifo"] = one["worst_p99_us"] / r["cyclictest"]["fifo"]["p99_us"]
    d["netem_target_met"] = one["worst_p99_us"] <= bound
    # Lockstep's floor (the issue's): with tau_down = 0 the robot needs the command of its
    # own period, 2 hops away (operator -> netem -> robot); were each period to wait for
    # them, one period would take 2 median hops (common/dds over shared memory, as in
    # lockstep). Its ceiling: the in-process simulator, the same work without DDS.
    rates = r["lockstep"]["rates"]
    # The robot batches its telemetry rows (its summary says how many samples carried
    # them). The operator's own telemetry is written each tick; no process of the run reads it.
    rows, samples = (sum(x) for x in zip(*r["lockstep"]["telemetry"]))
    d["lockstep_telemetry_rows_per_sample"] = rows / samples
    d["lockstep_samples_per_period"] = (3 * rates["sensor"] + 2 * rates["operator"] + rates["operator"] +
                                        rates["record"] / d["lockstep_telemetry_rows_per_sample"]) / rates["sensor"]
    hop_shm = r["hop"]["ddmr_heading_shm"]["p50_us"]
    d["lockstep_serial_floor_x"] = 1e6 / rates["sensor"] / (2 * hop_shm)
    d["lockstep_to_serial_floor"] = r["lockstep"]["median_x"] / d["lockstep_serial_floor_x"]
    d["lockstep_compute_ceiling_x"] = r["inprocess"]["median_x"]
    d["lockstep_waits_per_period"] = [w / p for w, p in zip(r["lockstep"]["robot_waits"], r["lockstep"]["periods"]) if p]
    d["lockstep_target_met"] = r["lockstep"]["median_x"] >= TARGETS["lockstep_x"]
    # How busy the cores were during lockstep: the three processes' CPU over the runs'
    # wall time (discovery included in both), per core.
    sim_s = float(r["lockstep"].get("duration_s", 0))
    cpu = sum(v["cpu_s"] for v in r["lockstep"]["rss"].values() if v)
    wall = sum(sim_s / x for x in r["lockstep"]["runs_x"]) if sim_s else 0
    d["lockstep_cpu_s"] = {p: v["cpu_s"] for p, v in r["lockstep"]["rss"].items() if v}
    d["lockstep_stepping_wall_s"] = wall
    d["inprocess_target_met"] = r["inprocess"]["median_x"] >= TARGETS["inprocess_x"]
    d["rss_floor_mb"] = r["hop"]["raw_heading_udp"]["rss_mb"]
    return d


def yes(flag):
    return "**met**" if flag else "**not met**"


def f1(x):
    return "%.1f" % x


def unexcused_detail(j):
    """What the probe saw around the late releases it does not excuse, as ": ..." (or nothing)."""
    stalls = [x for x in j["unexcused_stall_us"] if x > 0]
    parts = []
    if stalls:
        parts.append("%d during shorter stalls of the probe (%.0f–%.0f µs), each release leaving %.0f–%.0f µs after "
                     "its stall ended" % (len(stalls), min(stalls), max(stalls), min(j["unexcused_after_stall_us"]),
                                           max(j["unexcused_after_stall_us"])))
    quiet = len(j["unexcused_stall_us"]) - len(stalls)
    if quiet:
        parts.append("%d with no probe wake-up %d µs late or more" % (quiet, j["probe_threshold_us"]))
    return ": " + ", ".join(parts) if parts else ""


LINK_WORDS = {"uplink": "uplink", "loopback": "loop-back", "downlink": "downlink"}


def netem_rows(r):
    """Every robots-per-netem row with its run: (links' rate, "K netem process(es)" or the
    phases, row)."""
    rows = [("1 kHz", "%d netem process%s" % (k, "es" if k > 1 else ""), row)
            for k, n in sorted(r["netem"].items()) for row in n["rows"]]
    return rows + [("100 Hz", phases, row) for phases, n in sorted(r["netem_100hz"].items()) for row in n["rows"]]


def host_stalled_rows(r):
    """"; ..." naming the rows of TARGETS["robots"] robots or more whose worst link lost the
    bound at a recurrence none of the netem's own periods has (the host's), or ""."""
    stalled = ["%d robots at %s, %s" % (row["robots"], rate, run) for rate, run, row in netem_rows(r)
               if row["robots"] >= TARGETS["robots"] and row.get("beyond_bound")
               and row["beyond_bound"]["recurring"] and row["beyond_bound"]["recurring"][0] not in NETEM_PERIODS_MS]
    if not stalled:
        return ""
    return "; %s: the worst link lost it at a recurring stall of the host (below the robots-per-netem tables)" % (
        ", ".join(stalled))


def beyond_bound_lines(r):
    """A sentence per row beyond the bound: where its worst link's slow releases fell."""
    lines = []
    for rate, run, row in netem_rows(r):
        b = row.get("beyond_bound")
        if not b:
            continue
        text = "- %d robot%s (%s, %s): the worst link, robot %d's %s (p99 %.0f µs), " % (
            row["robots"], "s" if row["robots"] > 1 else "", rate, run, b["robot"], LINK_WORDS[b["link"]], b["p99_us"])
        if b["past_bound"] == b["kept"]:
            text += "left all of its %d slowest releases past the bound, and possibly more" % b["kept"]
        else:
            text += "left %d of its %d slowest releases past the bound" % (b["past_bound"], b["kept"])
        rec = b["recurring"]
        if rec:
            text += "; %d of them at one phase (%.2f ms ± %.1f) of a %d ms period of the host's steady clock, %s" % (
                rec[2], rec[1], PHASE_WINDOW_NS / 1e6, rec[0],
                "the period of %s" % NETEM_PERIODS_MS[rec[0]] if rec[0] in NETEM_PERIODS_MS
                else "a period none of the netem's own work has")
        elif b["past_bound"]:
            text += ", at no common phase of a period up to %d ms" % RECURRENCE_PERIODS_MS[-1]
        lines.append(text + ".")
    if not lines:
        return []
    return ["Where the rows beyond the bound lost it (each link keeps its 64 slowest releases with their "
            "instants; see \"A recurring stall of the host\" in docs/performance.md):", ""] + lines + [""]


def markdown(r, d, plots):
    h, c = r["host"], r["cyclictest"]["other"]
    lines = [BEGIN,
             "<!-- Generated by bench/run.sh (bench/report.py): edits between these markers are overwritten. -->",
             "## Benchmark against the host's floor (bench/run.sh)", "",
             "`bench/run.sh%s` on %s, commit %s, %s cores (%s), kernel %s, Fast DDS %s; %s s wall." %
             (" --quick" if h.get("mode") == "quick" else "", h["date"], h["commit"], h["cpus"], h["cpu"], h["kernel"],
              h["fastdds"], h.get("wall_s", "?")),
             "Load at start: `%s`; at end: `%s`. Every figure below comes from this one run; the ratios compare "
             "figures of the same run, so they travel between machines better than the figures do." %
             (h["uptime_start"].split("load average: ")[-1], h.get("uptime_end", "").split("load average: ")[-1]), ""]

    lines += ["### Targets", "", "| target | measured | |", "|---|---|---|"]
    one = r["netem"][min(r["netem"])]["rows"][0]
    lines.append("| netem release error p99 ≤ 1.2× cyclictest p99 (1 robot) | %.1f µs = %.2f× of %d µs (SCHED_OTHER)%s; "
                 "%.2f× of the host's timer on the netem's CPU during that run (the probe, SCHED_FIFO 80: p99 %.0f µs) "
                 "| %s |" %
                 (one["worst_p99_us"], d["netem_1robot_ratio"], c["p99_us"],
                  "; %.2f× of the SCHED_FIFO floor's %d µs" % (d["netem_1robot_ratio_fifo"], r["cyclictest"]["fifo"]["p99_us"])
                  if "netem_1robot_ratio_fifo" in d else "", one["ratio_to_timer"], one["timer_p99_us"],
                  yes(d["netem_target_met"])))
    lines.append("| one DDS hop ≤ 1.5× raw Fast DDS (median; UDP as in real time) | HeadingSample %.2f×, Command %.2f× "
                 "(means %.2f×, %.2f×) | %s |" %
                 (d["hop_p50_to_raw"]["heading"], d["hop_p50_to_raw"]["command"], d["hop_mean_to_raw"]["heading"],
                  d["hop_mean_to_raw"]["command"], yes(d["hop_target_met"])))
    main, one_lead = d["main_job_lead"], d["one_robot_lead"]
    per_link = main["past_gate_per_link"]
    lines.append("| no late sample at the default lead (2 ms) while the host's timer stays below the lead | main job: "
                 "%d releases after their gate (uplink %d, loop-back %d, downlink %d)%s; %d of them while the timer "
                 "probe beside it (%s, a thread per CPU) was itself held back %d µs or more, %d while it was not%s; "
                 "the probe's max %.0f µs, %d stalls over the lead. The 1-robot netem run: %d of the netem's own%s, "
                 "%d during a stall%s, %d not%s; probe max %.0f µs. cyclictest before them: max %d µs (%s) | %s |" %
                 (main["past_gate"], per_link["uplink"], per_link["loopback"], per_link["downlink"],
                  "" if main["past_gate_judged"] == main["past_gate"]
                  else ", the first %d judged" % main["past_gate_judged"],
                  main["past_gate_during_stall"], main["probe_scheduler"], LEAD_US, main["past_gate_unexcused"],
                  unexcused_detail(main), main["probe_max_us"], main["probe_stalls_over_lead"], one_lead["past_gate"],
                  "" if one_lead["past_gate_judged"] == one_lead["past_gate"]
                  else ", %d judged" % one_lead["past_gate_judged"],
                  one_lead["past_gate_during_stall"],
                  " of the netem's CPU %s" % ",".join(map(str, one_lead["cpus"])) if one_lead["cpus"] else "",
                  one_lead["past_gate_unexcused"], unexcused_detail(one_lead),
                  one_lead["probe_max_us"], d["lead_floor"]["max_us"], d["lead_floor_name"],
                  yes(d["late_target_met"])))
    lines.append("| lockstep ≥ 10× real time | %.1f× (floor, 2 serial hops per period: %.1f×; ceiling, in process: %.0f×) | %s |" %
                 (r["lockstep"]["median_x"], d["lockstep_serial_floor_x"], d["lockstep_compute_ceiling_x"],
                  yes(d["lockstep_target_met"])))
    lines.append("| in process ≥ 200× real time | %.0f× | %s |" % (r["inprocess"]["median_x"],
                                                                   yes(d["inprocess_target_met"])))
    lines.append("| ≥ 16 robots within the release bound (p99 ≤ %.0f µs, none released past its gate) | "
                 "%d with 1 kHz links, %d with 100 Hz links%s | %s |" %
                 (d["netem_bound_us"], d["robots_within_bound"]["1 kHz"], d["robots_within_bound"]["100 Hz"],
                  host_stalled_rows(r), yes(d["robots_target_met"])))
    lines.append("")

    lines += ["### Latency against the floors", "",
              "Wake-up lateness and one-way latency [µs]; the ratio is p99 over the floor's p99 (cyclictest for "
              "wake-ups and releases; the raw Fast DDS hop of the same type and transport for our hop, with the "
              "median's ratio in brackets). CPU per sample: writer + reader, over the samples only.", "",
              "| figure | min | median | mean | p99 | max | ratio p99 (p50) | note |",
              "|---|---|---|---|---|---|---|---|"]
    lines.append("| cyclictest 1 kHz, SCHED_OTHER (floor) | %d | | %d | %d | %d | 1.00 | %d wake-ups, `-m` |" %
                 (c["min_us"], c["mean_us"], c["p99_us"], c["max_us"], c["samples"]))
    if "fifo" in r["cyclictest"]:
        ff = r["cyclictest"]["fifo"]
        lines.append("| cyclictest 1 kHz, SCHED_FIFO 80 | %d | | %d | %d | %d | %.2f | |" %
                     (ff["min_us"], ff["mean_us"], ff["p99_us"], ff["max_us"], ff["p99_us"] / c["p99_us"]))
    for t in ("heading", "command"):
        for tr in ("udp", "shm"):
            raw, ours = r["hop"].get("raw_%s_%s" % (t, tr)), r["hop"].get("ddmr_%s_%s" % (t, tr))
            if not raw:
                continue
            kind = "HeadingSample" if t == "heading" else "Command"
            lines.append("| raw Fast DDS hop, %s, %s (floor) | %s | %s | %s | %s | %s | 1.00 | %d of %d, CPU %.0f µs/sample |" %
                         (kind, tr.upper(), f1(raw["min_us"]), f1(raw["p50_us"]), f1(raw["mean_us"]), f1(raw["p99_us"]),
                          f1(raw["max_us"]), raw["received"], raw["expected"], raw["cpu_per_sample_us"]))
            lines.append("| common/dds hop, %s, %s | %s | %s | %s | %s | %s | %.2f (%.2f) | %d of %d, CPU %.0f µs/sample |" %
                         (kind, tr.upper(), f1(ours["min_us"]), f1(ours["p50_us"]), f1(ours["mean_us"]),
                          f1(ours["p99_us"]), f1(ours["max_us"]), ours["p99_us"] / raw["p99_us"],
                          ours["p50_us"] / raw["p50_us"], ours["received"], ours["expected"], ours["cpu_per_sample_us"]))
    rt = r["realtime"]
    for name in ("robot", "operator"):
        l = rt[name + "_loop"]
        lines.append("| %s loop wake-up, main job | %s | | %s | %s | %s | %.2f | σ %s, missed %d of %d |" %
                     (name, f1(l["min_us"]), f1(l["mean_us"]), f1(l["p99_us"]), f1(l["max_us"]),
                      l["p99_us"] / c["p99_us"], f1(l["sd_us"]), l["missed"], l["samples"]))
    for name, l in rt["links"].items():
        lines.append("| netem release, %s, main job | %s | | %s | %s | %s | %.2f | past the gate %d, came in late %d, "
                     "of %d |" % (name, f1(l["min_us"]), f1(l["mean_us"]), f1(l["p99_us"]), f1(l["max_us"]),
                                  d["realtime_link_ratio"][name], d["main_job_lead"]["past_gate_per_link"][name], l["late"],
                                  l["received"]))
    lines += ["", "The main job: `deploy/launch.sh --scenario deploy/scenarios/paper-network.yaml` in real time "
              "(τ split 0.295 / 0.005 s, the model-based holds), the nodes on %s; max |y2 − y_m| = %.3g rad "
              "(`ddmr-sim` on the same scenario: %.3g rad, ratio %.2f)." %
              (rt["scheduler"], rt["max_abs_err_y2"], rt["inprocess_max_abs_err_y2"],
               rt["max_abs_err_y2"] / rt["inprocess_max_abs_err_y2"]), ""]

    lines += ["### Robots per netem", "",
              "`bench/netem_robots.sh 1,4,16 D BOUND K`: K netem processes share N robots "
              "(`deploy/netem-pool.sh`), fed by `bench_netem_load`; paper-network links; on two CPUs or more "
              "the load runs on CPU 0 and the netem processes on the others (`--cpu`). Worst and median "
              "release-error p99 over every robot and link [µs], ratio of the worst to cyclictest p99; releases "
              "after their gate (stamp + hold: late at the consumer whatever the transport) of samples that came "
              "in in time for a release at stamp + hold − lead (the netem's own lateness), and samples that came "
              "in from the load after stamp + hold (dropped: the load's lateness, not the netem's), with their "
              "fraction of those received. Beside each row ran the timer probe (SCHED_FIFO 80, a thread per "
              "CPU): its p99 on the netem's CPUs is the host's timer floor of the same minutes, which moves "
              "with the load the row puts on the host; the ratio to it is the worst p99 over it.", "",
              "| robots | netem processes | worst p99 | median p99 | ratio | timer p99 meanwhile (ratio) | past the gate | came in late | late fraction | within bound | peak RSS per netem [MB] |",
              "|---|---|---|---|---|---|---|---|---|---|---|"]
    for k in sorted(r["netem"]):
        n = r["netem"][k]
        rss = n["rss"]["rss_mb"] if n["rss"] else float("nan")
        for row in n["rows"]:
            lines.append("| %d | %d | %s | %s | %.2f | %s (%.2f) | %d | %d | %s | %s | %s |" %
                         (row["robots"], k, f1(row["worst_p99_us"]), f1(row["median_p99_us"]),
                          row["ratio_to_cyclictest"], f1(row["timer_p99_us"]), row["ratio_to_timer"],
                          row["past_gate"], row["late"],
                          "%.2g" % row["late_fraction"] if row["late_fraction"] is not None else "-",
                          "yes" if row["within"] else "no", "%.0f (largest)" % rss))
    lines.append("")
    if r["netem_100hz"]:
        first = next(iter(r["netem_100hz"].values()))["rows"][0]
        per_link = first["received"] // (len(LINKS) * first["robots"])
        lines += ["The same with 100 Hz links, which the model-based holds make as exact as 1 kHz (release lead "
                  "and τ_down 10 ms, τ_up 0.29 s; `DDMR_BENCH_RATE=100 DDMR_BENCH_PHASES=P bench/netem_robots.sh "
                  "1,4,16 D BOUND 1`, each link's p99 over its %d samples), one netem: every robot sampling at "
                  "the same instants (aligned: with 16, 48 writes within 0.1 ms), and robot k of N k/N of a period "
                  "after the first (spread), as robots started independently are. In this split a robot's "
                  "loop-back sample falls due at the same instant as its next uplink one (τ_up is τ less one "
                  "period) and as the command of that instant; the netem sends them 50 µs apart (uplink, "
                  "loop-back, downlink), so that none waits for the others' writes. No timer probe runs beside "
                  "these: its wake-ups on the netem's CPU raised the 16-robot worst p99 several-fold (measured "
                  "in \"Robots per netem\" above)." % per_link, "",
                  "| robots | phases | worst p99 | worst p99 uplink / loop-back / downlink | median p99 | ratio "
                  "| past the gate | came in late | within bound |",
                  "|---|---|---|---|---|---|---|---|---|"]
        for phases, n in sorted(r["netem_100hz"].items()):
            for row in n["rows"]:
                per_link = row["worst_p99_per_link_us"]
                lines.append("| %d | %s | %s | %s | %s | %.2f | %d | %d | %s |" %
                             (row["robots"], phases, f1(row["worst_p99_us"]),
                              " / ".join(f1(per_link[name]) for name in LINKS),
                              f1(row["median_p99_us"]), row["ratio_to_cyclictest"], row["past_gate"],
                              row["late"], "yes" if row["within"] else "no"))
        lines.append("")
    lines += beyond_bound_lines(r)

    ls = r["lockstep"]
    lines += ["### Speed", "",
              "| figure | measured | floor | ratio to floor | target |", "|---|---|---|---|---|",
              "| in process (`bench_sim_speed`, paper scenario) | %.0f× (runs %s) | — | — | ≥ 200× |" %
              (r["inprocess"]["median_x"], ", ".join("%.0f" % x for x in r["inprocess"]["runs_x"])),
              "| lockstep (`bench/lockstep_speed.sh`), three processes | %.1f× (runs %s) | %.1f× | %.2f | ≥ 10× |" %
              (ls["median_x"], ", ".join("%.1f" % x for x in ls["runs_x"]), d["lockstep_serial_floor_x"],
               d["lockstep_to_serial_floor"]), "",
              "Lockstep's floor: τ_down = 0 makes the robot need the operator's command of its own period, two "
              "DDS hops away (operator → netem → robot). Were each period to wait for them, it would take two "
              "hops (median %.0f µs each over shared memory, as in lockstep): %.1f× real time. "
              "A ratio above 1 shows the hops overlap: the operator runs up to τ_up ahead of the robot (its "
              "uplink is held τ_up), so the robot finds its commands waiting; it still waited on its inputs %s "
              "times per period, for the netem and the operator, which carry the load. The ceiling is the "
              "in-process speed (%.0f×): the same computation without DDS. So the time goes to DDS's "
              "per-sample work: %.1f reliable samples written per simulated period (3 heading links and 2 "
              "command links; the operator's telemetry, which nothing reads; the robot's, %.1f rows a sample), "
              "by three processes on %s cores; CPU of the lockstep "
              "runs (start-up and discovery included) [s]: %s, for %.2f s of stepping wall time." %
              (r["hop"]["ddmr_heading_shm"]["p50_us"], d["lockstep_serial_floor_x"],
               ", ".join("%.3f" % w for w in d["lockstep_waits_per_period"]) or "?", d["lockstep_compute_ceiling_x"],
               d["lockstep_samples_per_period"], d["lockstep_telemetry_rows_per_sample"], h["cpus"],
               ", ".join("%s %.2f" % (p, v) for p, v in sorted(d["lockstep_cpu_s"].items())),
               d["lockstep_stepping_wall_s"]), ""]

    lines += ["### Peak RSS per process", "",
              "Peak resident set [MB] (`/usr/bin/time`), and its ratio to a minimal Fast DDS process "
              "(the raw probe's, %.1f MB)." % d["rss_floor_mb"], "",
              "| process | real time | ratio | lockstep | ratio |", "|---|---|---|---|---|"]
    for p in ("robot", "netem", "operator"):
        a, b = rt["rss"][p], ls["rss"][p]
        lines.append("| %s | %s | %s | %s | %s |" % (
            p, "%.1f" % a["rss_mb"] if a else "-", "%.2f" % (a["rss_mb"] / d["rss_floor_mb"]) if a else "-",
            "%.1f" % b["rss_mb"] if b else "-", "%.2f" % (b["rss_mb"] / d["rss_floor_mb"]) if b else "-"))
    for k in sorted(r["netem"]):
        n = r["netem"][k]["rss"]
        if n:
            lines.append("| netem, %d process(es), largest of the 1-, 4- and 16-robot runs | %.1f | %.2f | | |" %
                         (k, n["rss_mb"], n["rss_mb"] / d["rss_floor_mb"]))
    lines.append("| bench_sim_speed (in process) | %.1f | %.2f | | |" %
                 (r["inprocess"]["rss"]["rss_mb"], r["inprocess"]["rss"]["rss_mb"] / d["rss_floor_mb"]))
    lines.append("")

    lines += ["### Accuracy against the network rate and τ", "",
              "In process (`ddmr-sim`), paper scenario; max |y2 − y_m| [rad]. Against the rate "
              "(`bench/accuracy_vs_rate.sh`):", "", r["accuracy_vs_rate_md"], "",
              "Against τ (1 kHz, τ_down = 0; the floor is the default τ's error):", "",
              "| τ_up [s] | τ_max [s] | max \\|y2 − y_m\\| [rad] | ratio to τ = 0.3 s | max \\|y1 − y1_model\\| [m/s] |",
              "|---|---|---|---|---|"]
    ref = next((e["max_abs_err_y2"] for e in r["accuracy_vs_tau"] if abs(e["tau_up"] - 0.3) < 1e-9), None)
    for e in r["accuracy_vs_tau"]:
        lines.append("| %g | %.3g | %.3g | %s | %.3g |" % (e["tau_up"], e["tau_max"], e["max_abs_err_y2"],
                                                          "%.2f" % (e["max_abs_err_y2"] / ref) if ref else "-",
                                                          e["max_abs_err_y1"]))
    lines += [""] + ["![%s](img/%s)" % (title, name) for name, title in plots] + ["", END]
    return "\n".join(lines) + "\n"


def plot(r, d, out):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    made = []
    c = r["cyclictest"]["other"]

    fig, ax = plt.subplots(figsize=(9, 5.5))
    rows = [("cyclictest (floor)", c["p99_us"], c["max_us"])]
    if "fifo" in r["cyclictest"]:
        rows.append(("cyclictest SCHED_FIFO", r["cyclictest"]["fifo"]["p99_us"], r["cyclictest"]["fifo"]["max_us"]))
    for key, label in (("raw_heading_udp", "raw Fast DDS hop (floor)"), ("ddmr_heading_udp", "common/dds hop"),
                       ("raw_heading_shm", "raw hop, SHM"), ("ddmr_heading_shm", "common/dds hop, SHM")):
        if key in r["hop"]:
            rows.append((label, r["hop"][key]["p99_us"], r["hop"][key]["max_us"]))
    for name in ("robot", "operator"):
        l = r["realtime"][name + "_loop"]
        rows.append(("%s loop wake-up" % name, l["p99_us"], l["max_us"]))
    for name, l in r["realtime"]["links"].items():
        rows.append(("netem release, %s" % name, l["p99_us"], l["max_us"]))
    y = list(range(len(rows)))[::-1]
    ax.barh(y, [x[1] for x in rows], color="tab:blue", label="p99")
    ax.scatter([x[2] for x in rows], y, color="tab:red", marker="|", s=200, label="max", zorder=3)
    ax.axvline(d["netem_bound_us"], color="gray", ls="--", label="1.2× cyclictest p99")
    ax.axvline(LEAD_US, color="tab:orange", ls=":", label="release lead 2 ms")
    ax.set_yticks(y)
    ax.set_yticklabels([x[0] for x in rows])
    ax.set_xscale("log")
    ax.set_xlabel("µs")
    ax.set_title("Latency against the host's floor (p99 bars, max ticks)")
    ax.legend(loc="lower right", fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "bench_latency.png"), dpi=110)
    plt.close(fig)
    made.append(("bench_latency.png", "latency against the floors"))

    fig, ax = plt.subplots(figsize=(7, 4.5))
    for k in sorted(r["netem"]):
        rows = r["netem"][k]["rows"]
        ax.plot([x["robots"] for x in rows], [x["worst_p99_us"] for x in rows], "o-",
                label="%d netem process%s, worst p99" % (k, "" if k == 1 else "es"))
    for (phases, n), marker in zip(sorted(r["netem_100hz"].items()), ("s", "^")):
        ax.plot([x["robots"] for x in n["rows"]], [x["worst_p99_us"] for x in n["rows"]], marker, ms=8,
                label="100 Hz links, phases %s, 1 netem, worst p99" % phases)
    ax.axhline(d["netem_bound_us"], color="gray", ls="--", label="bound: 1.2× cyclictest p99")
    ax.axhline(LEAD_US, color="tab:orange", ls=":", label="release lead 2 ms")
    ax.set_xscale("log", base=2)
    ax.set_yscale("log")
    ax.set_xlabel("robots")
    ax.set_ylabel("release error p99 [µs]")
    ax.set_title("Robots per netem (paper-network links)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "bench_netem_robots.png"), dpi=110)
    plt.close(fig)
    made.append(("bench_netem_robots.png", "robots per netem"))

    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4))
    table = [l for l in r["accuracy_vs_rate_md"].splitlines() if l.startswith("|")]
    if len(table) > 2:
        rates = [float(x.split()[0]) for x in table[0].strip("|").split("|")[2:]]
        for line in table[2:]:
            cells = [x.strip() for x in line.strip("|").split("|")]
            a1.plot(rates, [float(v) for v in cells[2:]], "o-", label="%s, loss %s" % (cells[0], cells[1]))
        a1.set_xscale("log")
        a1.set_yscale("log")
        a1.set_xlabel("network rate [Hz]")
        a1.set_ylabel("max |y2 − y_m| [rad]")
        a1.legend(fontsize=7)
        a1.set_title("against the rate")
    t = r["accuracy_vs_tau"]
    a2.plot([e["tau_up"] for e in t], [e["max_abs_err_y2"] for e in t], "o-")
    a2.set_yscale("log")
    a2.set_xlabel("τ_up [s] (τ_down = 0)")
    a2.set_ylabel("max |y2 − y_m| [rad]")
    a2.set_title("against τ (1 kHz)")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "bench_accuracy.png"), dpi=110)
    plt.close(fig)
    made.append(("bench_accuracy.png", "accuracy against rate and tau"))
    return made


def replace_block(path, block):
    text = open(path).read() if os.path.exists(path) else "# Performance: measured figures\n"
    if BEGIN in text and END in text:
        head, rest = text.split(BEGIN, 1)
        tail = rest.split(END, 1)[1]
        text = head + block.rstrip("\n") + tail
    else:
        text = text.rstrip("\n") + "\n\n" + block
    with open(path, "w") as f:
        f.write(text)


def main(argv):
    if len(argv) >= 2 and argv[0] == "cyclictest-p99":
        print(cyclictest(argv[1])["p99_us"])
        return 0
    if len(argv) < 2 or argv[0] != "report":
        fail("usage: report.py report OUT [--docs DIR] | cyclictest-p99 FILE")
    out = argv[1]
    docs = argv[argv.index("--docs") + 1] if "--docs" in argv else None
    r = collect(out)
    d = derive(r)
    plots = plot(r, d, out)
    block = markdown(r, d, plots)
    with open(os.path.join(out, "results.json"), "w") as f:
        json.dump({"measured": r, "derived": d}, f, indent=1, default=str)
    with open(os.path.join(out, "performance_block.md"), "w") as f:
        f.write(block)
    if docs:
        os.makedirs(os.path.join(docs, "img"), exist_ok=True)
        for name, _ in plots:
            shutil.copy(os.path.join(out, name), os.path.join(docs, "img", name))
        replace_block(os.path.join(docs, "performance.md"), block)
    sys.stdout.write(block)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

"""bench/report.py's lead verdict (judge_past_gate) on made-up runs: a release after its
gate counts against the target unless the timer probe was held back by the lead or more
across that release's interval. Also the per-link worst p99, the timer floor measured
beside each netem run, and where a row beyond the bound lost it (recurring_phase,
beyond_bound). Run by ctest (bench_report_verdict) with /usr/bin/python3."""
import json
import os
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "bench"))
import report  # noqa: E402

MS = 1_000_000
EPOCH = 1_000 * MS


def run(*releases, count=None):
    """A main job whose downlink left `releases` late: [(stamp, scheduled, actual) run time
    [ns], came in late]; the hold is 5 ms and the lead 2 ms."""
    kept = [{"stamp_ns": t, "scheduled_ns": s, "actual_ns": a, "came_in_late": late} for (t, s, a), late in releases]
    none = {"count": 0, "came_in_late": 0, "kept": []}
    return {"epoch_steady_ns": EPOCH,
            "links": {"uplink": none, "loopback": none,
                      "downlink": {"count": len(kept) if count is None else count,
                                   "came_in_late": sum(1 for x in kept if x["came_in_late"]), "kept": kept}}}


def probe(*stalls):
    """The probe saw `stalls` [(cpu, deadline steady ns, lateness ns)]."""
    return {"threshold_us": 500, "threads": [{"cpu": 0, "scheduler": "SCHED_FIFO 80", "max_us": 3000.0},
                        {"cpu": 1, "scheduler": "SCHED_FIFO 80", "max_us": 40.0}],
            "stalls": [list(s) for s in stalls]}


class JudgePastGate(unittest.TestCase):
    def test_nothing_late_meets_the_target(self):
        d = report.judge_past_gate(run(), probe())
        self.assertTrue(d["late_target_met"])
        self.assertEqual(d["past_gate"], 0)

    def test_a_late_release_while_the_timer_was_fine_misses_it(self):
        d = report.judge_past_gate(run(((97 * MS, 100 * MS, 103 * MS), False)), probe())
        self.assertFalse(d["late_target_met"])
        self.assertEqual(d["past_gate_unexcused"], 1)

    def test_a_stall_of_the_lead_across_the_release_excuses_it(self):
        d = report.judge_past_gate(run(((97 * MS, 100 * MS, 103 * MS), False)), probe((0, EPOCH + 99 * MS, 3 * MS)))
        self.assertTrue(d["late_target_met"])
        self.assertEqual(d["past_gate_during_stall"], 1)
        self.assertEqual(d["probe_stalls_over_lead"], 1)

    def test_a_stall_shorter_than_the_lead_does_not_but_is_described(self):
        d = report.judge_past_gate(run(((97 * MS, 100 * MS, 103 * MS), False)), probe((0, EPOCH + 100 * MS, 1.9 * MS)))
        self.assertFalse(d["late_target_met"])
        self.assertEqual(d["unexcused_stall_us"], [1900.0])
        self.assertAlmostEqual(d["unexcused_after_stall_us"][0], 1100.0)

    def test_a_stall_at_another_moment_does_not(self):
        d = report.judge_past_gate(run(((97 * MS, 100 * MS, 103 * MS), False)), probe((1, EPOCH + 200 * MS, 5 * MS)))
        self.assertFalse(d["late_target_met"])
        self.assertEqual(d["past_gate_unexcused"], 1)

    def test_a_stall_before_its_scheduled_release_does_not_excuse_one_that_came_in_in_time(self):
        d = report.judge_past_gate(run(((97 * MS, 100 * MS, 103 * MS), False)), probe((0, EPOCH + 97 * MS, 2.5 * MS)))
        self.assertFalse(d["late_target_met"])

    def test_one_that_came_in_late_is_excused_by_a_stall_of_its_source_after_its_stamp(self):
        # Stamped at 97 ms, in at 101.5 ms (after 97 + 5 - 2 = 100 ms), out at 102.1 ms: the
        # stall that held its source back came before its arrival.
        late_source = run(((97 * MS, 101.5 * MS, 102.1 * MS), True))
        self.assertTrue(report.judge_past_gate(late_source, probe((0, EPOCH + 97.5 * MS, 3 * MS)))["late_target_met"])
        self.assertFalse(report.judge_past_gate(late_source, probe((0, EPOCH + 90 * MS, 3 * MS)))["late_target_met"])

    def test_own_only_leaves_out_those_that_came_in_late(self):
        releases = run(((97 * MS, 101.5 * MS, 102.1 * MS), True), ((98 * MS, 101 * MS, 103.5 * MS), False))
        d = report.judge_past_gate(releases, probe(), own_only=True)
        self.assertEqual((d["past_gate"], d["past_gate_judged"], d["past_gate_unexcused"]), (1, 1, 1))
        self.assertFalse(d["late_target_met"])
        d = report.judge_past_gate(run(((97 * MS, 101.5 * MS, 102.1 * MS), True)), probe(), own_only=True)
        self.assertTrue(d["late_target_met"])
        self.assertEqual(d["past_gate"], 0)

    def test_with_the_netem_pinned_only_its_cpus_stalls_excuse(self):
        releases = run(((97 * MS, 100 * MS, 103 * MS), False))
        self.assertFalse(report.judge_past_gate(releases, probe((0, EPOCH + 99 * MS, 3 * MS)), cpus={1})["late_target_met"])
        self.assertTrue(report.judge_past_gate(releases, probe((1, EPOCH + 99 * MS, 3 * MS)), cpus={1})["late_target_met"])

    def test_more_late_releases_than_were_kept_cannot_meet_it(self):
        d = report.judge_past_gate(run(((97 * MS, 100 * MS, 103 * MS), False), count=300), probe((0, EPOCH + 99 * MS, 3 * MS)))
        self.assertEqual(d["past_gate_judged"], 1)
        self.assertFalse(d["late_target_met"])


class WorstP99PerLink(unittest.TestCase):
    def keep(self, robots, p99_us):
        """A DDMR_BENCH_KEEP folder for one N: robot k's links' p99 from p99_us[k-1] (up, loop, down)."""
        d = tempfile.mkdtemp()
        os.makedirs(os.path.join(d, "n%d" % robots))
        for k, (up, loop, down) in enumerate(p99_us, start=1):
            with open(os.path.join(d, "n%d" % robots, "r%d.json" % k), "w") as f:
                json.dump({name: {"release_error_p99_ns": us * 1000}
                           for name, us in (("uplink", up), ("loopback", loop), ("downlink", down))}, f)
        return d

    def test_each_link_takes_its_worst_robot(self):
        d = self.keep(3, [(80, 100, 60), (90, 95, 70), (70, 110, 65)])
        self.assertEqual(report.worst_p99_per_link(report.kept_summaries(d, 3)),
                         {"uplink": 90.0, "loopback": 110.0, "downlink": 70.0})

    def test_a_robot_missing_from_the_kept_summaries_is_an_error(self):
        d = self.keep(2, [(80, 100, 60)])
        with self.assertRaises(SystemExit):
            report.kept_summaries(d, 2)


class TimerFloorMeanwhile(unittest.TestCase):
    PROBE = {"threads": [{"cpu": 0, "p99_us": 300.0}, {"cpu": 1, "p99_us": 90.0}, {"cpu": 2, "p99_us": 120.0}]}

    def test_the_floor_is_the_worst_thread_on_the_netems_cpus(self):
        self.assertEqual(report.timer_p99_on(self.PROBE, {1}), 90.0)
        self.assertEqual(report.timer_p99_on(self.PROBE, {1, 2}), 120.0)
        self.assertEqual(report.timer_p99_on(self.PROBE, None), 300.0)

    def test_no_probe_thread_on_the_netems_cpus_is_an_error(self):
        with self.assertRaises(SystemExit):
            report.timer_p99_on(self.PROBE, {5})

    def test_each_row_takes_the_probe_of_its_own_n(self):
        d = tempfile.mkdtemp()
        for n, p99 in ((1, 80.0), (16, 140.0)):
            with open(os.path.join(d, "n%d.json" % n), "w") as f:
                json.dump({"threads": [{"cpu": 1, "p99_us": p99}]}, f)
        rows = report.with_timer_floor([{"robots": 1}, {"robots": 16}], d, {1})
        self.assertEqual([row["timer_p99_us"] for row in rows], [80.0, 140.0])


class RecurringPhase(unittest.TestCase):
    """Slow releases of a 100 Hz link (period 10 ms) at steady-clock instants [ns]."""
    PERIOD = 10 * MS

    def test_releases_at_one_phase_of_100_ms_recur_there(self):
        # 20 slow releases, each in a different 100 ms cycle, all 62.06 ms into it; 2 elsewhere.
        instants = [c * 100 * MS + 62_060_000 for c in range(3, 23)] + [5_012 * MS, 7_032 * MS]
        period, phase, count = report.recurring_phase(instants, self.PERIOD)
        self.assertEqual(period, 100)
        self.assertAlmostEqual(phase, 62.06, places=6)
        self.assertEqual(count, 20)

    def test_releases_at_every_phase_of_every_period_recur_nowhere(self):
        # One slow release in each of 10 consecutive periods of the link: 10 phases of 100 ms,
        # 5 of 50 ms; no period holds half of them at one phase (20 ms holds them at two).
        instants = [k * self.PERIOD + 3 * MS for k in range(10)]
        self.assertIsNone(report.recurring_phase(instants, self.PERIOD))

    def test_a_period_that_chance_fills_is_not_taken(self):
        # All at one phase of 20 ms, the link's own period doubled: half of a link's releases
        # sit at each of its two phases, so that says nothing; the answer is the 100 ms below it.
        instants = [c * 100 * MS + 40 * MS for c in range(12)]
        self.assertEqual(report.recurring_phase(instants, self.PERIOD)[0], 100)

    def test_too_few_say_nothing(self):
        self.assertIsNone(report.recurring_phase([c * 100 * MS for c in range(4)], self.PERIOD))

    def test_the_phase_circle_closes_at_the_period(self):
        # 99.8 ms and 0.1 ms into their cycles are 0.3 ms apart, around 99.95 ms.
        instants = [c * 100 * MS + (99_800_000 if c % 2 else 100_000) for c in range(10)]
        period, phase, count = report.recurring_phase(instants, self.PERIOD)
        self.assertEqual(count, 10)
        self.assertAlmostEqual(phase % 100, 99.95, places=6)


class BeyondBound(unittest.TestCase):
    def keep(self, robots):
        """Kept summaries whose robot 2's loop-back is the worst link, slow at 62 ms of each 100 ms."""
        d = tempfile.mkdtemp()
        os.makedirs(os.path.join(d, "n%d" % robots))
        for k in range(1, robots + 1):
            slow = [{"scheduled_ns": c * 100 * MS + 62 * MS, "error_ns": 260_000} for c in range(20)] if k == 2 else []
            slow += [{"scheduled_ns": c * 10 * MS, "error_ns": 70_000} for c in range(30)]
            summary = {"epoch_steady_ns": EPOCH, "slowest_releases": {"uplink": [], "loopback": slow, "downlink": []}}
            for name in report.LINKS:
                summary[name] = {"release_error_p99_ns": 262_000 if (k == 2 and name == "loopback") else 60_000}
            with open(os.path.join(d, "n%d" % robots, "r%d.json" % k), "w") as f:
                json.dump(summary, f)
        return d

    def test_the_worst_links_releases_past_the_bound_and_their_recurrence(self):
        row = {"robots": 3, "worst_link": report.worst_link_of(report.kept_summaries(self.keep(3), 3), 10 * MS)}
        b = report.beyond_bound(row, 120.0)
        self.assertEqual((b["robot"], b["link"], b["p99_us"]), (2, "loopback", 262.0))
        self.assertEqual((b["past_bound"], b["kept"]), (20, 50))  # the 70 us ones are within the bound
        self.assertEqual(b["recurring"][0], 100)
        self.assertAlmostEqual(b["recurring"][1], (EPOCH + 62 * MS) % (100 * MS) / 1e6)

    def test_summaries_without_the_slowest_releases_say_nothing(self):
        d = self.keep(1)
        path = os.path.join(d, "n1", "r1.json")
        with open(path) as f:
            summary = json.load(f)
        del summary["slowest_releases"]
        with open(path, "w") as f:
            json.dump(summary, f)
        row = {"robots": 1, "worst_link": report.worst_link_of(report.kept_summaries(d, 1), 10 * MS)}
        self.assertIsNone(report.beyond_bound(row, 50.0))


class HostStalledRows(unittest.TestCase):
    def result(self, recurring):
        beyond = {"recurring": recurring}
        return {"netem": {1: {"rows": [{"robots": 16, "beyond_bound": {"recurring": None}}]}},
                "netem_100hz": {"spread": {"rows": [{"robots": 4}, {"robots": 16, "beyond_bound": beyond}]}}}

    def test_a_recurrence_at_a_period_of_the_hosts_names_the_row(self):
        self.assertIn("16 robots at 100 Hz, spread", report.host_stalled_rows(self.result((100, 61.0, 17))))

    def test_one_at_a_period_of_the_netems_own_does_not(self):
        self.assertEqual(report.host_stalled_rows(self.result((1000, 61.0, 17))), "")

    def test_no_recurrence_does_not(self):
        self.assertEqual(report.host_stalled_rows(self.result(None)), "")


if __name__ == "__main__":
    unittest.main()

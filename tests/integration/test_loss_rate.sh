#!/usr/bin/env bash
# Emulated loss (lockstep, 10 s): Bernoulli 10 % on the uplink and a bursty
# Gilbert-Elliott channel on the loop-back. The measured rates match the models, the
# loop never waits on a lost sample (the run completes), and tracking stays bounded.
#   tests/integration/test_loss_rate.sh BUILD_DIR DOMAIN_ID
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"

p=0.05 r=0.3 h=0.2 k=0.99  # Gilbert-Elliott: P(G->B), P(B->G), P(through | B), P(through | G)
loss=(--duration 10 --set links.seed=5
  --set links.uplink.loss_model=bernoulli --set links.uplink.loss=0.1
  --set links.loopback.loss_model=gilbert_elliott --set links.loopback.ge_p=$p --set links.loopback.ge_r=$r
  --set links.loopback.ge_h=$h --set links.loopback.ge_k=$k)
launch "$tmp/loss" "$paper" lockstep "${loss[@]}" --timeout 60
check "lossy links: the run completes, all three exit 0 (${launch_wall} s, no deadlock)" test "$launch_rc" -eq 0
out="$tmp/loss"
netem="$out/netem_summary.json"
check "lossy links: run.csv has 10 s of rows (10000)" test "$(($(wc -l < "$out/run.csv") - 1))" -eq 10000
check "lossy links: run.csv is complete" tool complete "$out/run.csv"
check "uplink: lost / received within 4 binomial sigmas of 0.1" tool bernoulli "$netem" uplink 0.1
check "loop-back: lost / received near the Gilbert-Elliott stationary rate (r(1-k)+p(1-h))/(p+r)" \
  tool gilbert_elliott "$netem" loopback $p $r $h $k 5
for link in 0:uplink 1:loopback; do
  n=${link%%:*} name=${link#*:}
  lost=$("$py" "$tools" netem_stat "$netem" "$name" lost)
  logged=$("$py" "$tools" fate_count "$out/netem_samples.csv" "$n" 1)
  check "$name: netem_samples.csv logs each loss ($logged rows, $lost lost)" test "${lost:-x}" = "${logged:-y}"
done
down=$("$py" "$tools" netem_stat "$netem" downlink lost)
check "downlink: no loss configured, none lost ($down)" test "${down:-x}" = 0
err=$("$py" "$tools" json "$out/summary.json" max_abs_err_y2)
csv_err=$("$py" "$tools" max_abs "$out/run.csv" err_y2)
echo "  max |err_y2| = $err rad (summary.json), $csv_err rad (run.csv)"
check "lossy links: tracking bounded (max |err_y2| finite and < 0.05 rad)" \
  "$py" -c "import math,sys; e=float(sys.argv[1]); c=float(sys.argv[2]); sys.exit(not (math.isfinite(e) and math.isfinite(c) and e < 0.05 and c < 0.05))" \
  "$err" "$csv_err"

finish

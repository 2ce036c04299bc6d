#!/usr/bin/env bash
# Bad input, one case per rule: every executable (ddmr-robot, ddmr-netem, ddmr-operator
# and, where it takes the input, ddmr-sim) must exit 2 with exactly one line on stderr
# that names the key and the rule, and never crash (no "terminate called", "what():",
# "Aborted", stack trace). Each case is a scenario derived from deploy/scenarios/paper.yaml
# (a file edited with sed or appended to, or --set overrides), or a bad command line.
#   tests/integration/test_bad_scenarios.sh BUILD_DIR DOMAIN_ID
#
# A configuration error is found before any DDS discovery, so each call returns at once;
# `timeout 20` makes a hang a failure. The executables of a case run side by side. The
# three processes also get --set run.discovery_timeout=0.5 --set run.robot_id=N (1 robot,
# 2 netem, 3 operator) ahead of the case's own overrides: a case that is wrongly accepted
# then fails after 0.5 s of waiting for peers rather than 10, and the three never pair up
# (every topic is keyed by robot id). A case's own run.* override, or a file error, comes
# later and wins.
#
# Rules not reachable from a scenario file or the command line of one process (no case):
#   - ImpairmentParams "p32 is only used with loss_model: four_state" (netem.cpp): p32 > 0
#     with the default p31 = 1 breaks "p31 + p32 <= 1" first, and any other p31 is itself
#     reported as unused first.
#   - LinkParams::validate (netem.cpp): hold >= 0 and release_lead in [0, hold]; the hold
#     is an already validated tau and netem_links.cpp clamps the lead to the hold.
#   - The validate() "must be a finite number" checks of RobotParams.com_offset,
#     DesignParams.k2, OperatingPoint, StepSchedule values, Disturbances, the reference
#     model's lists: the YAML reader rejects .inf, .nan and overflow first, with the same
#     key and "must be a finite number" (covered by the reader cases below).
#   - seconds_to_ns "must be a finite number of seconds" (time.cpp): its callers pass
#     values already checked finite; InnerLoop's "period <= 0" (a validated rate gives
#     >= 1 ns); analyse_stability's tau >= 0 (tau is validated first).
#   - from_root's "scenario: SOURCE: <yaml-cpp exception>" (scenario.cpp): defensive, the
#     readers check every node's type before use.
#   - Cross-process rules that need a peer: the robot's design and sensor period against
#     the operator's/netem's, the operator's operator period and the netem's tau >= tau_max
#     (see test_robot_refuses_a_different_design.sh, test_operator_refuses_tau_beyond_tau_max.sh).
#   - An unreadable (mode 000) file when the test runs as root (root reads it anyway):
#     the case runs only for other users.
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"

cd "$tmp" || exit 1
out="$tmp/out"          # --output of every call (nothing should get that far)
process_names=(robot netem operator)
process_exes=("$robot" "$netem" "$operator")

# derive NAME SED_SCRIPT: $tmp/NAME.yaml is paper.yaml through sed; prints its path.
derive() {
  sed -e "$2" "$paper" > "$tmp/$1.yaml"
  echo "$tmp/$1.yaml"
}
# append NAME TEXT: $tmp/NAME.yaml is paper.yaml with TEXT (printf %b) appended.
append() {
  { cat "$paper"; printf '%b\n' "$2"; } > "$tmp/$1.yaml"
  echo "$tmp/$1.yaml"
}

# The executables of a case run side by side (each call is short; most of its time is
# loading the DDS libraries), then are judged in order.
#   launch SLOT COMMAND...: starts COMMAND under `timeout 20` (a hang is a failure).
#   judge SLOT CASE WHO FRAGMENTS: after `wait`, the call must have exited 2 with one
#   line on stderr, no crash, containing every '|'-separated fixed-string fragment.
# Bash builtins only in judge: the test makes some 750 checks.
crash='terminate called|what\(\)|Aborted|Segmentation fault|core dumped|[Ss]tack trace|[Bb]acktrace'
calls=()
launch() {
  local slot="$1"
  shift
  local shown="" arg
  for arg in "$@"; do  # quoted where the shell would need it, to copy and paste
    if [[ "$arg" == *[[:space:]{}\[\]\'\"\$\;\|\&\<\>\*\?]* ]]; then
      shown+="'${arg//\'/\'\\\'\'}' "
    else
      shown+="$arg "
    fi
  done
  calls[$slot]="${shown//$root\//}"
  (
    timeout 20 "$@" > "$tmp/stdout.$slot" 2> "$tmp/stderr.$slot"
    echo $? > "$tmp/rc.$slot"
  ) &
}
judge() {
  local slot="$1" case="$2" who="$3" frags="$4"
  local rc err_lines=() fragments=() problems=() frag
  read -r rc < "$tmp/rc.$slot"
  mapfile -t err_lines < "$tmp/stderr.$slot"
  local text="${err_lines[*]}"
  [ "$rc" -eq 124 ] && problems+=("hung for 20 s")
  [ "$rc" -ne 2 ] && problems+=("status $rc")
  [ ${#err_lines[@]} -ne 1 ] && problems+=("${#err_lines[@]} lines on stderr")
  [[ "$text" =~ $crash ]] && problems+=("a crash")
  IFS='|' read -r -a fragments <<< "$frags"
  for frag in "${fragments[@]}"; do
    [[ "$text" == *"$frag"* ]] || problems+=("no '$frag'")
  done
  if [ ${#problems[@]} -eq 0 ]; then
    pass "$case: $who: ${text:0:160}"
  else
    local joined want
    joined=$(printf '%s, ' "${problems[@]}")
    want=$(printf "'%s' and " "${fragments[@]}")
    fail "$case: $who: ${joined%, } (want status 2 and one line with ${want% and })"
    echo "    command: ${calls[$slot]}"
    printf '    stderr: %s\n' "${err_lines[@]:0:8}"
  fi
}

# bad CASE FRAGMENTS FILE [ARGS...]: a bad scenario, for all four executables.
# bad_processes CASE FRAGMENTS FILE [ARGS...]: the same for the three processes only (the
# real-time rules and options that ddmr-sim does not have).
bad() { run_case yes "$@"; }
bad_processes() { run_case no "$@"; }
run_case() {
  local with_sim="$1" case="$2" frags="$3" file="$4" i
  shift 4
  for i in 0 1 2; do
    launch $i "${process_exes[$i]}" --scenario "$file" --domain "$domain" --output "$out" \
      --set run.discovery_timeout=0.5 --set "run.robot_id=$((i + 1))" "$@"
  done
  [ "$with_sim" = yes ] && launch 3 "$sim" --scenario "$file" --output "$out" --quiet "$@"
  wait
  for i in 0 1 2; do judge $i "$case" "${process_names[$i]}" "$frags"; done
  [ "$with_sim" = yes ] && judge 3 "$case" sim "$frags"
  return 0
}

# bad_cli CASE FRAGMENTS WHO ARGS...: a bad command line given verbatim (no options
# added); WHO is "all" (the four) or "processes". ARGS may start with VAR=VALUE words,
# put in the environment.
bad_cli() {
  local case="$1" frags="$2" who="$3" i
  shift 3
  local envs=()
  while [ $# -gt 0 ] && [[ "$1" == [A-Z]*=* ]]; do
    envs+=("$1")
    shift
  done
  [ ${#envs[@]} -gt 0 ] && envs=(env "${envs[@]}")
  for i in 0 1 2; do launch $i "${envs[@]}" "${process_exes[$i]}" "$@"; done
  [ "$who" = all ] && launch 3 "${envs[@]}" "$sim" "$@"
  wait
  for i in 0 1 2; do judge $i "$case" "${process_names[$i]}" "$frags"; done
  [ "$who" = all ] && judge 3 "$case" sim "$frags"
  return 0
}

p="$paper"
t0=$(date +%s.%N)

# --- 1. Malformed YAML and unreadable files -------------------------------------------
bad yaml_unbalanced_bracket 'not valid YAML|sequence' "$(derive bracket 's/0.05, 0.06]/0.05, 0.06/')"
indent_line=$(grep -n '^  tau_down:' "$p" | cut -d: -f1)
bad yaml_bad_indentation "not valid YAML|line $indent_line" "$(derive indent 's/^  tau_down:/   tau_down:/')"
bad yaml_tab_indentation 'not valid YAML' "$(derive tab 's/^  tau_up:/\ttau_up:/')"
bad yaml_two_documents 'holds 2 YAML documents' "$(append two_docs '---\nname: second')"
: > "$tmp/empty.yaml"
bad yaml_empty_file 'scenario|is empty' "$tmp/empty.yaml"
printf -- '- robot\n- links\n' > "$tmp/top_list.yaml"
bad yaml_top_level_not_a_mapping 'top level|must be a mapping' "$tmp/top_list.yaml"
bad yaml_key_not_a_name 'keys must be names' "$(append complex_key '? [a, b]\n: 1')"
bad yaml_key_given_twice 'duration|is given twice' "$(append twice 'duration: 5.0')"
bad file_missing "cannot read|does-not-exist.yaml" "$tmp/does-not-exist.yaml"
mkdir -p "$tmp/a_folder.yaml"
bad file_is_a_directory 'cannot read|a directory' "$tmp/a_folder.yaml"
if [ "$(id -u)" -ne 0 ]; then
  cp "$p" "$tmp/unreadable.yaml" && chmod 000 "$tmp/unreadable.yaml"
  bad file_unreadable 'cannot read|unreadable.yaml' "$tmp/unreadable.yaml"
fi

# --- 2. Unknown keys (with the nearest valid name), missing required keys -------------
bad unknown_top_level_key "durration|did you mean 'duration'" "$(derive durration 's/^duration:/durration:/')"
bad unknown_top_level_key_no_near_name 'colour|unknown key; valid keys here: name, robot' \
  "$(append colour 'colour: blue')"
bad unknown_top_level_key_shortened "inner|did you mean 'inner_loop'" "$(derive inner 's/^inner_loop:/inner:/')"
bad unknown_nested_key "robot.wheel_radios|did you mean 'wheel_radius'" \
  "$(derive radios 's/^  wheel_radius:/  wheel_radios:/')"
bad unknown_nested_key_transposed "links.tua_down|did you mean 'tau_down'" \
  "$(derive tua 's/^  tau_down:/  tua_down:/')"
bad unknown_key_in_a_list_item "commands.heading[1].valeu|did you mean 'value'" \
  "$(derive valeu 's/{at: 0.5, value: 1.2}/{at: 0.5, valeu: 1.2}/')"
bad unknown_key_by_set "safety.screen.max_abs_headng|did you mean 'max_abs_heading'" "$p" \
  --set safety.screen.max_abs_headng=1
bad missing_duration 'duration|is a required key but is missing' "$(derive no_duration '/^duration:/d')"
for section in design reference_model links commands; do
  bad "missing_section_$section" "$section|is a required key but is missing" \
    "$(derive "no_$section" "/^$section:/,/^\$/d")"
done
bad missing_nested_key 'links.tau_down|is a required key but is missing' "$(derive no_tau_down '/^  tau_down:/d')"
bad missing_schedule 'commands.linear_velocity|is a required key but is missing' \
  "$(derive no_w1 '/^  linear_velocity: *# w1/,+2d')"
bad missing_key_in_a_list_item 'commands.heading[0].at|is a required key but is missing' \
  "$(derive no_at 's/{at: 0.0, value: 1.0}/{value: 1.0}/')"
bad missing_torque_pulse_start 'disturbance.torque_pulses[0].start|is a required key but is missing' "$p" \
  --set 'disturbance.torque_pulses=[{duration: 0.1, left: 1.0}]'
bad missing_episode_kind 'links.uplink.episodes[0].kind|is a required key but is missing' "$p" \
  --set 'links.uplink.episodes=[{start: 1.0, duration: 0.1}]'

# --- 3. Wrong types ---------------------------------------------------------------------
bad type_string_for_number "robot.chassis_mass|must be a number (got 'heavy')" \
  "$(derive heavy 's/chassis_mass: 9.0/chassis_mass: heavy/')"
bad type_quoted_number 'design.k2|must be a number (got the quoted string' "$p" --set 'design.k2="0.1"'
bad type_list_for_number 'links.tau_up|must be a number (got a list)' "$p" --set 'links.tau_up=[0.3]'
bad type_infinite_number 'design.chi2|must be a finite number' "$p" --set design.chi2=.inf
bad type_nan_number 'operating_point.heading|must be a finite number' "$p" --set operating_point.heading=.nan
bad type_number_overflow 'operating_point.linear_velocity|must be a finite number' "$p" \
  --set operating_point.linear_velocity=1e999
bad type_plain_nan_word 'noise.heading_std|must be a finite number' "$p" --set noise.heading_std=nan
bad type_fraction_for_integer "rates.plant_substeps|must be an integer (got '2.5')" "$p" --set rates.plant_substeps=2.5
bad type_negative_for_unsigned 'noise.seed|must be a non-negative integer' "$p" --set noise.seed=-1
bad type_integer_overflow 'run.robot_id|of at most 4294967295' "$p" --set run.robot_id=99999999999
bad type_list_for_string 'name|must be a string (got a list)' "$p" --set 'name=[a, b]'
bad type_number_for_list 'reference_model.time_constants|must be a list of numbers' "$p" \
  --set reference_model.time_constants=0.05
bad type_word_in_number_list 'reference_model.time_constants[1]|must be a number' "$p" \
  --set 'reference_model.time_constants=[0.04, fast, 0.06]'
bad type_list_for_mapping 'links|must be a mapping of keys (got a list)' "$p" --set 'links=[0.3, 0.0]'
bad type_number_for_section 'robot|must be a mapping of keys' "$(derive robot_scalar 's/^robot: .*/robot: 5/;/^robot:/,/^$/{/^  /d}')"
bad type_mapping_for_list 'commands.heading|must be a list (got a mapping)' "$p" \
  --set 'commands.heading={at: 0.0, value: 1.0}'
bad type_number_for_item_list 'disturbance.torque_pulses|must be a list' "$p" --set disturbance.torque_pulses=3
bad word_inner_loop "schemes.inner_loop|must be one of: sample_instant, midpoint_prediction|did you mean 'midpoint_prediction'" \
  "$p" --set schemes.inner_loop=midpoint
bad word_command_hold 'schemes.command_hold|must be one of: zero_order, first_order, second_order' "$p" \
  --set schemes.command_hold=cubic
bad word_heading_hold "schemes.heading_hold|did you mean 'second_order'" "$(derive ordr 's/heading_hold: second_order/heading_hold: second_ordr/')"
bad word_downlink_hold 'schemes.downlink_hold|must be one of: command_hold, model' "$p" --set schemes.downlink_hold=poly
bad uplink_model_needs_downlink_model 'schemes.uplink_hold|model needs schemes.downlink_hold model' "$p" \
  --set schemes.uplink_hold=model
bad uplink_model_needs_a_loop_delay 'schemes.uplink_hold|model needs a loop delay tau_up + tau_down of at least one inner period' \
  "$p" --set schemes.uplink_hold=model --set schemes.downlink_hold=model --set links.tau_up=0.00005
bad word_distribution 'links.uplink.distribution|must be one of: uniform, normal, pareto, paretonormal' "$p" \
  --set links.uplink.distribution=gauss
bad word_loss_model "links.uplink.loss_model|did you mean 'gilbert_elliott'" "$p" --set links.uplink.loss_model=gilbert
bad word_clock "run.clock|did you mean 'realtime'" "$(append realtime 'run:\n  clock: real-time')"
bad word_episode_kind 'links.uplink.episodes[0].kind|must be one of: outage, delay' "$p" \
  --set 'links.uplink.episodes=[{kind: blackout, start: 1.0, duration: 0.1}]'
bad gain_with_coefficients 'reference_model.gain|is only used with time_constants' "$p" \
  --set 'reference_model={numerator: [1.0], denominator: [1.0, 3.0, 3.0, 1.0], gain: 2.0}'

# --- 4. --set syntax ----------------------------------------------------------------------
bad set_without_equals '--set|expected KEY=VALUE' "$p" --set links.tau_up
bad set_empty_key 'override|is not a valid key' "$p" --set =1
bad set_empty_segment 'links..tau_up|is not a valid key' "$p" --set links..tau_up=0.1
bad set_bad_index 'commands.heading[x].at|is not a valid key' "$p" --set 'commands.heading[x].at=1'
bad set_into_a_number "duration|is not a section; it has no key 'seconds'" "$p" --set duration.seconds=1
bad set_item_out_of_range 'commands.heading|has no item [5]' "$p" --set 'commands.heading[5].at=1'
bad set_value_not_yaml "links.tau_up|the value '[0.3' is not valid YAML" "$p" --set 'links.tau_up=[0.3'
bad set_value_two_documents 'duration|holds 2 YAML documents' "$p" --set $'duration=1\n---\n2'
bad set_unknown_key "links.tau_upp|did you mean 'tau_up'" "$p" --set links.tau_upp=0.3

# --- 5. Scenario::validate --------------------------------------------------------------
bad name_empty 'name|must not be empty' "$p" --set 'name=""'
bad duration_zero 'duration|must be a finite time > 0 s' "$p" --set duration=0
bad duration_below_inner_period 'duration|must be at least one inner period' "$p" --set duration=0.00005
bad duration_beyond_ns_clock 'duration|too large to represent in nanoseconds' "$p" --set duration=1e10
bad output_empty 'output|must not be empty' "$p" --set 'output=""'

# --- 6. RobotParams::validate (robot_params.cpp) ----------------------------------------
for key in wheel_radius half_track chassis_mass wheel_mass chassis_inertia wheel_axle_inertia \
  armature_resistance armature_inductance torque_constant back_emf_constant; do
  bad "robot_${key}_positive" "robot.$key|must be a finite number > 0" "$p" --set "robot.$key=0"
done
bad robot_com_offset_finite 'robot.com_offset|must be a finite number' "$p" --set robot.com_offset=.inf
bad robot_wheel_diameter_inertia_non_negative 'robot.wheel_diameter_inertia|must be a finite number >= 0' "$p" \
  --set robot.wheel_diameter_inertia=-0.001
bad robot_viscous_friction_non_negative 'robot.viscous_friction|must be a finite number >= 0' "$p" \
  --set robot.viscous_friction=-0.01

# --- 7. InnerTuning::validate and the inner loop (onboard_controller.cpp) ---------------
bad inner_lambda01_positive 'inner_loop.lambda01|must be a finite number > 0' "$p" --set inner_loop.lambda01=0
bad inner_lambda11_positive 'inner_loop.lambda11|must be a finite number > 0' "$p" --set inner_loop.lambda11=-20
# An odd inner period (999 ns; every other period a multiple of it) with midpoint
# prediction (tau split so that the real-time rules hold).
bad inner_period_even_for_midpoint 'rates.inner|even number of nanoseconds' "$p" \
  --set links.tau_up=0.295 --set links.tau_down=0.005 \
  --set 'rates={inner: 1001001.001001001, sensor: 1001.001001001001, operator: 1001.001001001001, record: 1001.001001001001}' \
  --set duration=0.01

# --- 8. DesignParams::validate (design.cpp) ---------------------------------------------
bad design_chi1_positive 'design.chi1|must be a finite number > 0' "$p" --set design.chi1=0
bad design_chi2_positive 'design.chi2|must be a finite number > 0' "$p" --set design.chi2=-1
bad design_chi3_positive 'design.chi3|must be a finite number > 0' "$p" --set design.chi3=0
bad design_k2_finite 'design.k2|must be a finite number' "$p" --set design.k2=-.inf
bad design_chi3_below_quarter_chi2_squared 'design.chi3|must satisfy chi3 < chi2^2/4' "$p" --set design.chi3=20000
bad design_chi1_not_a_root 'design.chi1|must differ from (chi2 +- sqrt(chi2^2 - 4 chi3))/2' "$p" \
  --set 'design={chi1: 3.0, chi2: 5.0, chi3: 6.0, k2: 0.1}'
bad design_k2_chi1_not_one 'design.k2|must satisfy k2 chi1 != 1' "$p" \
  --set 'design={chi1: 2.0, chi2: 217.2061, chi3: 676.2171, k2: 0.5}'

# --- 9. ReferenceModelParams::validate (reference_model.cpp) ----------------------------
rm=reference_model
bad ${rm}_both_forms "$rm|give either time_constants (with optional gain) or numerator and denominator" "$p" \
  --set "$rm={time_constants: [0.04, 0.05, 0.06], numerator: [1.0], denominator: [1.0, 3.0, 3.0, 1.0]}"
bad ${rm}_neither_form "$rm|give either time_constants" "$p" --set "$rm.time_constants=[]"
bad ${rm}_time_constant_positive "$rm.time_constants[1]|must be > 0" "$p" --set "$rm.time_constants=[0.04, -0.05, 0.06]"
bad ${rm}_time_constant_finite "$rm.time_constants[2]|must be a finite number" "$p" \
  --set "$rm.time_constants=[0.04, 0.05, .inf]"
bad ${rm}_three_time_constants "$rm.time_constants|needs at least 3 time constants" "$p" \
  --set "$rm.time_constants=[0.04, 0.05]"
bad ${rm}_gain_non_zero "$rm.gain|must be a finite non-zero number" "$p" --set "$rm.gain=0"
bad ${rm}_numerator_required "$rm.numerator|is required with denominator" "$p" \
  --set "$rm={denominator: [1.0, 3.0, 3.0, 1.0]}"
bad ${rm}_denominator_required "$rm.denominator|is required with numerator" "$p" --set "$rm={numerator: [1.0]}"
bad ${rm}_numerator_not_zero "$rm.numerator|must not be identically zero" "$p" \
  --set "$rm={numerator: [0.0], denominator: [1.0, 3.0, 3.0, 1.0]}"
bad ${rm}_denominator_not_zero "$rm.denominator|must not be identically zero" "$p" \
  --set "$rm={numerator: [1.0], denominator: [0.0, 0.0]}"
bad ${rm}_relative_degree "$rm.denominator|must have degree >= deg numerator + 3" "$p" \
  --set "$rm={numerator: [1.0, 1.0], denominator: [1.0, 3.0, 3.0, 1.0]}"
bad ${rm}_stable "$rm.denominator|must be stable" "$p" --set "$rm={numerator: [1.0], denominator: [1.0, -3.0, 3.0, -1.0]}"

# --- 10. LinkDelays and ImpairmentParams::validate (scenario.cpp, netem.cpp) ------------
bad links_tau_up_non_negative 'links.tau_up|must be a finite delay >= 0 s' "$p" --set links.tau_up=-0.1
bad links_tau_down_non_negative 'links.tau_down|must be a finite delay >= 0 s' "$p" --set links.tau_down=-0.001
bad links_tau_up_beyond_ns_clock 'links.tau_up|too large to represent in nanoseconds' "$p" --set links.tau_up=1e10
bad links_seed_non_negative 'links.seed|must be a non-negative integer' "$p" --set links.seed=-3
u=links.uplink
bad impairment_delay_seconds "$u.delay|must be a finite number of seconds in [0, 3600]" "$p" --set $u.delay=-0.01
bad impairment_jitter_seconds "$u.jitter|must be a finite number of seconds in [0, 3600]" "$p" --set $u.jitter=4000
bad impairment_reorder_delay_seconds "$u.reorder_delay|must be a finite number of seconds in [0, 3600]" "$p" \
  --set $u.reorder_delay=3601
bad impairment_delay_correlation "$u.delay_correlation|must be a correlation in [0, 1)" "$p" --set $u.delay_correlation=1
bad impairment_uniform_jitter_below_delay "$u.jitter|must be <= delay for the uniform distribution" "$p" \
  --set "$u={delay: 0.01, jitter: 0.02}"
bad impairment_loss_probability "$u.loss|must be a probability in [0, 1]" "$p" --set $u.loss=1.5
bad impairment_loss_correlation "$u.loss_correlation|must be a correlation in [0, 1)" "$p" --set $u.loss_correlation=-0.1
for key in ge_p ge_r ge_h ge_k p13 p31 p32 p23 p14; do
  bad "impairment_${key}_probability" "$u.$key|must be a probability in [0, 1]" "$p" --set "$u.$key=2"
done
bad impairment_p13_plus_p14 "$u.p14|p13 + p14 must be <= 1" "$p" --set "$u={loss_model: four_state, p13: 0.6, p14: 0.6}"
bad impairment_p31_plus_p32 "$u.p32|p31 + p32 must be <= 1" "$p" --set "$u={loss_model: four_state, p31: 0.7, p32: 0.7}"
for key in loss loss_correlation; do
  bad "impairment_${key}_needs_bernoulli" "$u.$key|is only used with loss_model: bernoulli" "$p" --set "$u.$key=0.5"
done
for key in ge_p ge_r ge_h ge_k; do
  bad "impairment_${key}_needs_gilbert_elliott" "$u.$key|is only used with loss_model: gilbert_elliott" "$p" \
    --set "$u={loss_model: bernoulli, loss: 0.1, $key: 0.5}"
done
for key in p13 p31 p23 p14; do
  bad "impairment_${key}_needs_four_state" "$u.$key|is only used with loss_model: four_state" "$p" --set "$u.$key=0.5"
done
bad impairment_duplicate_probability "$u.duplicate|must be a probability in [0, 1]" "$p" --set $u.duplicate=2
bad impairment_duplicate_correlation "$u.duplicate_correlation|must be a correlation in [0, 1)" "$p" \
  --set $u.duplicate_correlation=1
bad impairment_reorder_probability "$u.reorder|must be a probability in [0, 1]" "$p" --set $u.reorder=-1
bad impairment_reorder_correlation "$u.reorder_correlation|must be a correlation in [0, 1)" "$p" \
  --set $u.reorder_correlation=1.5
bad impairment_on_the_loopback 'links.loopback.delay|must be a finite number of seconds' "$p" --set links.loopback.delay=-1
bad impairment_on_the_downlink 'links.downlink.duplicate|must be a probability' "$p" --set links.downlink.duplicate=2
bad episode_start "$u.episodes[0].start|must be a time in [0, 1e6] s" "$p" \
  --set "$u.episodes=[{kind: outage, start: -1.0, duration: 0.1}]"
bad episode_duration "$u.episodes[1].duration|must be a time in (0, 1e6] s" "$p" \
  --set "$u.episodes=[{kind: outage, start: 1.0, duration: 0.1}, {kind: outage, start: 2.0, duration: 0.0}]"
bad episode_delay_needs_extra_delay "$u.episodes[0].extra_delay|must be a time in (0, 3600] s for kind delay" "$p" \
  --set "$u.episodes=[{kind: delay, start: 1.0, duration: 0.1}]"
bad episode_outage_without_extra_delay "$u.episodes[0].extra_delay|must be 0 (or absent) for kind outage" "$p" \
  --set "$u.episodes=[{kind: outage, start: 1.0, duration: 0.1, extra_delay: 0.1}]"

# --- 11. Rates::validate (scenario.cpp, time.cpp) ---------------------------------------
bad rates_inner_positive 'rates.inner|must be a positive rate in Hz' "$p" --set rates.inner=0
bad rates_inner_whole_ns 'rates.inner|must have a period of a whole number of nanoseconds' "$p" --set rates.inner=3
bad rates_sensor_positive 'rates.sensor|must be a positive rate in Hz' "$p" --set rates.sensor=0
bad rates_record_positive 'rates.record|must be a positive rate in Hz' "$p" --set rates.record=-1
bad rates_operator_multiple_of_inner 'rates.operator|must have a period that is a whole multiple of the inner period' \
  "$p" --set rates.operator=4000
bad rates_plant_substeps_range 'rates.plant_substeps|must be an integer in [1, 1000]' "$p" --set rates.plant_substeps=1001

# --- 12. StepSchedule, Disturbances, Noise (scenario.cpp) -------------------------------
bad step_at_non_negative 'commands.heading[0].at|must be a finite time >= 0 s' "$p" --set 'commands.heading[0].at=-1'
bad step_at_beyond_ns_clock 'commands.heading[1].at|too large to represent in nanoseconds' "$p" \
  --set 'commands.heading[1].at=1e10'
bad step_at_increasing 'commands.linear_velocity[1].at|must be strictly increasing' "$p" \
  --set 'commands.linear_velocity[1].at=0'
bad step_value_finite 'commands.heading[1].value|must be a finite number' "$p" --set 'commands.heading[1].value=.inf'
bad disturbance_offset_finite 'disturbance.heading_history_offset|must be a finite number' "$p" \
  --set disturbance.heading_history_offset=.nan
bad torque_pulse_start 'disturbance.torque_pulses[0].start|must be a finite time >= 0 s' "$p" \
  --set 'disturbance.torque_pulses=[{start: -1.0, duration: 0.1}]'
bad torque_pulse_duration 'disturbance.torque_pulses[1].duration|must be a finite time > 0 s' "$p" \
  --set 'disturbance.torque_pulses=[{start: 1.0, duration: 0.1}, {start: 2.0, duration: 0.0}]'
bad torque_pulse_torque_finite 'disturbance.torque_pulses[0].right|must be a finite number' "$p" \
  --set 'disturbance.torque_pulses=[{start: 1.0, duration: 0.1, right: .inf}]'
bad noise_heading_std 'noise.heading_std|must be a finite number >= 0' "$p" --set noise.heading_std=-0.1
bad noise_heading_rate_std 'noise.heading_rate_std|must be a finite number >= 0' "$p" --set noise.heading_rate_std=-1

# --- 13. RunParams::validate (scenario.cpp) ---------------------------------------------
bad run_robot_id 'run.robot_id|must be >= 1' "$p" --set run.robot_id=0
bad run_domain_id 'run.domain_id|must be a DDS domain id in [0, 232]' "$p" --set run.domain_id=233
bad run_release_lead 'run.release_lead|must be a time in [0, 1] s' "$p" --set run.release_lead=1.5
bad run_discovery_timeout 'run.discovery_timeout|must be a time in (0, 600] s' "$p" --set run.discovery_timeout=0
bad run_start_delay 'run.start_delay|must be a time in [0, 60] s' "$p" --set run.start_delay=61

# --- 14. SafetyParams, ScreenParams, WatchdogParams (safe_mode.cpp, sample_screen.cpp, watchdog.cpp)
bad safety_voltage_limit 'safety.voltage_limit|must be a finite voltage > 0 V' "$p" --set safety.voltage_limit=0
for key in max_abs_heading max_abs_heading_rate max_abs_speed_command max_abs_heading_command max_abs_command_rate; do
  bad "screen_${key}" "safety.screen.$key|must be a finite bound > 0" "$p" --set "safety.screen.$key=0"
done
bad screen_future_tolerance 'safety.screen.future_tolerance|must be a finite time >= 0 s' "$p" \
  --set safety.screen.future_tolerance=-0.01
bad screen_stale_after 'safety.screen.stale_after|must be a finite time >= 0 s' "$p" --set safety.screen.stale_after=-1
bad watchdog_overdue_after 'safety.watchdog.overdue_after|must be a time in (0, 60] s' "$p" \
  --set safety.watchdog.overdue_after=0
bad watchdog_grace 'safety.watchdog.grace|must be a time in (0, 60] s' "$p" --set safety.watchdog.grace=61
bad watchdog_recover_after 'safety.watchdog.recover_after|must be a time in (0, 60] s' "$p" \
  --set safety.watchdog.recover_after=-0.1
bad safety_stop_deceleration 'safety.stop_deceleration|must be a finite deceleration > 0' "$p" \
  --set safety.stop_deceleration=0
bad safety_reengage_time 'safety.reengage_time|must be a time in (0, 60] s' "$p" --set safety.reengage_time=61
bad safety_heading_hold_rate 'safety.heading_hold_rate|must be a finite rate > 0' "$p" \
  --set safety.heading_hold_rate=0
# The stop's heading loop is placed at (s + p)^2 (s + lambda12 - 2p): p must stay below
# lambda12 / 2 (109.3 1/s for the paper's design), a cross rule of the scenario.
bad safety_heading_hold_rate_bound 'safety.heading_hold_rate|lambda12 / 2' "$p" \
  --set safety.heading_hold_rate=150

# --- 15. validate_for_realtime: the processes in real time (not ddmr-sim) ---------------
bad_processes realtime_tau_down_below_release_lead 'links.tau_down|must be at least run.release_lead' "$p" \
  --clock realtime
bad_processes realtime_tau_up_below_release_lead 'links.tau_up|must be at least run.release_lead' "$p" \
  --set links.tau_up=0.001 --set links.tau_down=0.005 --clock realtime
bad_processes realtime_release_lead_covers_a_period 'run.release_lead|must cover a sensor and an operator period' \
  "$p" --set links.tau_up=0.295 --set links.tau_down=0.005 --set run.release_lead=0.0005 --clock realtime

# --- 16. Bad command lines ----------------------------------------------------------------
bad_cli cli_unknown_flag '--bogus' all --scenario "$p" --output "$out" --bogus
bad_cli cli_missing_value '--duration' all --scenario "$p" --output "$out" --duration
bad_cli cli_missing_scenario '--scenario is required' all --output "$out"
bad_cli cli_duration_negative 'duration|must be a finite time > 0 s' all --scenario "$p" --output "$out" --duration -1
bad_cli cli_duration_not_a_number '--duration' all --scenario "$p" --output "$out" --duration soon
bad_cli cli_domain_out_of_range '--domain|must be a DDS domain id in [0, 232]' processes \
  --scenario "$p" --output "$out" --clock lockstep --domain 999
bad_cli cli_domain_not_a_number '--domain' processes --scenario "$p" --output "$out" --clock lockstep --domain ten
bad_cli cli_clock_unknown 'run.clock|must be one of: realtime, lockstep' processes \
  --scenario "$p" --output "$out" --domain "$domain" --clock sometimes
bad_cli cli_robot_id_zero 'run.robot_id|must be >= 1' processes --scenario "$p" --output "$out" --domain "$domain" --robot-id 0
bad_cli env_domain_not_an_integer 'DDMR_DOMAIN_ID|must be an integer DDS domain id' processes \
  DDMR_DOMAIN_ID=12x --scenario "$p" --output "$out" --clock lockstep
bad_cli env_domain_out_of_range 'DDMR_DOMAIN_ID|must be a DDS domain id in [0, 232]' processes \
  DDMR_DOMAIN_ID=500 --scenario "$p" --output "$out" --clock lockstep
launch 3 "$sim" --scenario "$p" --output "$out" --quiet --sweep-tau 0.1
wait
judge 3 cli_sweep_range sim '--sweep-tau|FIRST:LAST:STEP'

# --- 17. Finite but absurd values, and input too large (issue: bad input, the remaining holes)
# 1e308 overflowed the law into NaN in ddmr-sim, which the robot process rejected: now
# every executable refuses it, by the sample screen's bound.
bad command_heading_absurd 'commands.heading[1].value|at most safety.screen.max_abs_heading = 10000 rad' "$p" \
  --set 'commands.heading[1].value=1e308'
bad command_speed_absurd 'commands.linear_velocity[1].value|at most safety.screen.max_abs_speed_command = 10 m/s' \
  "$p" --set 'commands.linear_velocity[1].value=-1e308'
bad operating_heading_absurd 'operating_point.heading|max_abs_heading' "$p" --set operating_point.heading=1e300
bad heading_history_offset_absurd 'disturbance.heading_history_offset|operating_point.heading + heading_history_offset' \
  "$p" --set disturbance.heading_history_offset=1e308
# 1e9 / 10000.5 Hz = 99995.00025 ns was rounded, and the error then blamed rates.sensor.
bad rates_inner_nearly_whole_ns 'rates.inner|whole number of nanoseconds (1e9 / 10000.5 Hz = 99995.00025 ns)' "$p" \
  --set rates.inner=10000.5
# The size limits, checked before the file is parsed: a 50 MB file (it ran for more
# than 30 s and grew to 3-4 GB) is refused at once.
{ cat "$p"; echo 'junk: ['; yes '1,' | head -c 50000000; echo '1]'; } > "$tmp/huge.yaml"
t_huge=$(date +%s.%N)
bad file_too_large "scenario|huge.yaml' is larger than 1048576 bytes (1 MiB)" "$tmp/huge.yaml"
t_huge=$(awk -v a="$t_huge" -v b="$(date +%s.%N)" 'BEGIN { printf "%.1f", b - a }')
check "file_too_large: all four refused the 50 MB file within 10 s ($t_huge s)" le "$t_huge" 10
rm -f "$tmp/huge.yaml"
{ sed '/^disturbance:/,/^$/d' "$p"; printf 'disturbance:\n  torque_pulses:\n'
  for _ in $(seq 10001); do echo '    - {start: 1.0, duration: 0.001}'; done; } > "$tmp/pulses.yaml"
bad list_too_long 'disturbance.torque_pulses|has 10001 items; a list may have at most 10000' "$tmp/pulses.yaml"
{ cat "$p"; printf 'junk: '; printf '[%.0s' $(seq 3000); printf ']%.0s' $(seq 3000); echo; } > "$tmp/deep.yaml"
bad nesting_too_deep 'not valid YAML|nested too deeply for the YAML reader' "$tmp/deep.yaml"

# --- 18. The output folder, checked at start by every executable --------------------
# (The operator used to find out only after engaging: the robot and the netem then
# stalled for 10 s and exited 1 with "lockstep stalled".) A file where the folder
# should be stops root too.
: > "$tmp/a_file"
bad_cli output_unwritable "output|cannot create the folder '$tmp/a_file/out'" processes \
  --scenario "$p" --domain "$domain" --clock lockstep --set run.discovery_timeout=0.5 --output "$tmp/a_file/out"
launch 3 "$sim" --scenario "$p" --quiet --output "$tmp/a_file/out"
wait
judge 3 output_unwritable sim "output|cannot create the folder '$tmp/a_file/out'"
if [ "$(id -u)" -ne 0 ]; then
  mkdir -p "$tmp/read_only" && chmod 555 "$tmp/read_only"
  bad_cli output_read_only "output|cannot write into the folder '$tmp/read_only'" processes \
    --scenario "$p" --domain "$domain" --clock lockstep --set run.discovery_timeout=0.5 --output "$tmp/read_only"
fi
# ddmr-sim wrote into ./out/paper when given --output "" (the processes refused it).
bad_cli output_empty_flag 'output|must not be empty' all --scenario "$p" --output ""

# --- 19. tau >= tau_max: the operator (at once, from its own scenario) and ddmr-sim ---
# refuse it unless --force; robot and netem do not judge stability. The values are
# shown with the digits that tell them apart (six digits printed "0.500000 is not below
# 0.500000").
operator_and_sim() {  # operator_and_sim CASE FRAGMENTS ARGS...
  local case="$1" frags="$2"
  shift 2
  launch 2 "$operator" --scenario "$p" --domain "$domain" --output "$out" --clock lockstep \
    --set run.discovery_timeout=5 --set run.robot_id=3 "$@"
  launch 3 "$sim" --scenario "$p" --output "$out" --quiet "$@"
  wait
  judge 2 "$case" operator "$frags"
  judge 3 "$case" sim "$frags"
}
operator_and_sim tau_beyond_tau_max "links|the scenario's delay tau = tau_up + tau_down = 0.55 s|tau_max|--force" \
  --set links.tau_up=0.55
operator_and_sim tau_at_tau_max "links|tau = tau_up + tau_down = 0.5 s is not below tau_max = 0.4999999908642113 s" \
  --set links.tau_up=0.5
launch 3 "$sim" --scenario "$stability" --output "$out" --quiet
wait
judge 3 tau_beyond_tau_max_stability_yaml sim "links|tau_max|use --force to run anyway; --sweep-tau may cross tau_max"

# --- 20. ddmr-sim's sweep options -------------------------------------------------------
launch 3 "$sim" --scenario "$stability" --output "$out" --quiet --sweep-tau 0.45:0.55:0.1 --fit-start 100
wait
judge 3 sweep_fit_start_beyond_the_end sim '--fit-start|must be a time in [0, duration = 30 s)'
launch 3 "$sim" --scenario "$stability" --output "$out" --quiet --sweep-tau 0.45:0.55:0.1 --fit-floor 0
wait
judge 3 sweep_fit_floor_zero sim '--fit-floor|must be a finite error > 0'

# --- 21. Accepted, but every command out of the screen's range: ddmr-sim and the processes
# screen alike (they diverged: the simulator let such samples reach the law). Below every
# command of the paper run, the bound starves the robot of commands, and it stops.
starve=(--set safety.screen.max_abs_heading_command=0.001 --set duration=1)
"$root/deploy/launch.sh" --scenario "$p" --output "$tmp/starved" --domain "$domain" --clock lockstep --timeout 60 \
  --quiet "${starve[@]}" > "$tmp/starved.launch" 2>&1
check "starved of commands, lockstep: the three processes exit 0" test $? -eq 0
"$sim" --scenario "$p" --output "$tmp/starved_sim" --quiet "${starve[@]}" > "$tmp/starved_sim.out" 2>&1
check "starved of commands: ddmr-sim exits 0" test $? -eq 0
# (The loop-back counts differ by design: ddmr-sim hands every heading over at once, the
# netem releases them as the lockstep promises go, and the robot stops at the end.)
robot_json() { "$py" "$tools" json "$tmp/starved/robot_summary.json" "$1"; }
sim_json() { "$py" "$tools" json "$tmp/starved_sim/summary.json" "$1"; }
want=$(robot_json downlink_screen)
got=$(sim_json downlink_screen)
check "starved of commands: ddmr-sim's command screen $got is the robot's" test -n "$want" -a "$got" = "$want"
check "starved of commands: the robot rejected every command as out of range ($(robot_json downlink_screen.accepted) accepted, $(robot_json downlink_screen.out_of_range) of $(robot_json downlink_screen.rejected) rejected out of range)" \
  test "$(robot_json downlink_screen.accepted) $(robot_json downlink_screen.rejected) $(robot_json downlink_screen.out_of_range)" = "0 1000 1000"
check "starved of commands: ddmr-sim's run.csv is byte-identical to the processes' (the stop included)" \
  cmp "$tmp/starved/run.csv" "$tmp/starved_sim/run.csv"
check "starved of commands: the robot ends stopped ($(robot_json final_mode))" test "$(robot_json final_mode)" = stopped
check "starved of commands: ddmr-sim ends stopped ($(sim_json final_mode))" test "$(sim_json final_mode)" = stopped

t1=$(date +%s.%N)
echo "  $(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.1f", b - a }') s for $((passed + failed)) checks"
finish

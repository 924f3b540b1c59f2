#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# The main job: master_node and slave_node talking over Fast DDS (loopback profile) with the
# paper's parameters, in real time for the config's timing.duration_s (the paper's 20 s),
# recorded by teleop_record (every topic into run.mcap, exported to the analysis table run.csv)
# and plotted from the recording (the paper's Figs. 1-3). Installs dependencies and builds first. Prints the output folder.
# --serve: the recorder also serves the live view (a Foxglove WebSocket server on
# ws://127.0.0.1:PORT, default 8765): the demo says where to connect and, on a terminal, waits
# for a viewer (or Enter) before the pair starts.
#
#   scripts/demo.sh [--lockstep] [--duration S] [--config FILE] [--out DIR] [--set k=v ...]
#                   [--serve [PORT]]
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${BUILD_DIR:-$root/build}
clock=realtime
duration=""  # default: the config's timing.duration_s
config=$root/config/paper.yaml
out=""
sets=()
serve=""
while (( $# )); do
  case $1 in
    --lockstep) clock=lockstep ;;
    --duration) duration=$2; shift ;;
    --config) config=$2; shift ;;
    --out) out=$2; shift ;;
    --set) sets+=(--set "$2"); shift ;;
    --serve)
      serve=8765
      if [[ ${2:-} =~ ^[0-9]+$ ]]; then serve=$2; shift; fi ;;
    -h|--help) sed -n '3,13p' "$0"; exit 0 ;;
    *) echo "demo.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
  shift
done
out=${out:-$root/out/demo-$(date +%Y%m%d-%H%M%S)}

"$root/scripts/install_deps.sh"
# The test command's configuration (scripts/configure.sh), so that neither rebuilds the other's.
"$root/scripts/configure.sh" "$build" >/dev/null
cmake --build "$build" --parallel "$(nproc)" --target master_node slave_node teleop_sim teleop_record
mkdir -p "$out"
py=/usr/bin/python3
domain=$(( (RANDOM % 200) + 20 ))
# Real time: SCHED_FIFO where permitted (the nodes warn and carry on where it is not).
rt=()
[[ $clock == realtime ]] && rt=(--rt-priority 20)

record=$build/tools/teleop_record/teleop_record
pids=()
cleanup() { for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done; }
trap cleanup EXIT

# The recorder first; the nodes start only once it reads their topics (--wait-for-recorder), so
# the recording holds every tick from 0. It stops by itself when both nodes have finished and
# everything they published is in the file (its loss check).
live=()
[[ -n $serve ]] && live=(--serve "127.0.0.1:$serve")
"$record" --out "$out/run.mcap" --domain "$domain" --quiet "${live[@]}" 2>"$out/record.log" &
recorder=$!
pids+=("$recorder")
for _ in $(seq 300); do
  grep -q "ready" "$out/record.log" 2>/dev/null && break
  kill -0 "$recorder" 2>/dev/null || break
  sleep 0.1
done
if ! grep -q "ready" "$out/record.log" 2>/dev/null; then
  echo "demo: teleop_record did not start (log: $out/record.log)" >&2
  cat "$out/record.log" >&2
  exit 1
fi
if [[ -n $serve ]]; then
  echo "demo: live view on ws://127.0.0.1:$serve: in Foxglove or Lichtblick, Open connection >"
  echo "  Foxglove WebSocket > ws://127.0.0.1:$serve, then import the layout"
  echo "  $root/config/foxglove/teleop.json (the paper's Figs. 1-3 as plots)"
  if [[ -t 0 ]]; then
    echo "demo: waiting for a viewer to connect (or press Enter to start without one)"
    for _ in $(seq 1200); do
      grep -q "live view: client .* connected" "$out/record.log" && break
      read -r -t 0.1 && break || true
    done
  fi
fi

dur=()
[[ -z $duration ]] || dur=(--duration "$duration")
echo "demo: slave_node and master_node, $clock clock, ${duration:+$duration s}${duration:-timing.duration_s of the config}, DDS domain $domain, recorded"
"$build/slave_node/slave_node" --config "$config" --clock "$clock" "${dur[@]}" \
  --domain "$domain" --csv "$out/slave.csv" --wait-for-recorder "${rt[@]}" "${sets[@]}" \
  2>"$out/slave.log" &
slave=$!
pids+=("$slave")
set +e
"$build/master_node/master_node" --config "$config" --clock "$clock" "${dur[@]}" \
  --domain "$domain" --csv "$out/master.csv" --wait-for-recorder "${rt[@]}" "${sets[@]}" \
  2> >(tee "$out/master.log" >&2)
master_rc=$?
wait "$slave"
slave_rc=$?
wait "$recorder"
record_rc=$?
set -e
trap - EXIT
tail -n 4 "$out/slave.log" >&2
grep -E "loss check|expected" "$out/record.log" >&2 || true
if (( master_rc != 0 || slave_rc != 0 || record_rc != 0 )); then
  echo "demo: a process failed (master $master_rc, slave $slave_rc, recorder $record_rc);" \
    "logs in $out" >&2
  exit 1
fi
# The analysis table comes from the recording (teleop_sim's columns, master and slave joined
# on the tick); info lists the topics, counts and time range.
"$record" export "$out/run.mcap" --csv "$out/run.csv"
"$record" info "$out/run.mcap" > "$out/run_info.txt"

# The same configuration in one process: the reference to compare the distributed run with.
"$build/tools/teleop_sim/teleop_sim" --config "$config" "${dur[@]}" \
  --csv "$out/teleop_sim.csv" --quiet "${sets[@]}"
# The figures and metrics take the delay, each axis's wall (or none: free space, a MuJoCo
# world's contacts) and units (rad and N m on a revolute joint) from the run's own config and
# its --set overrides (python/teleop/run_config.py).
run_args=(--config "$config" "${sets[@]}")
delay=$("$py" -c 'import sys; sys.path.insert(0, sys.argv[1]); import run_config as r
print(r.run_parameters(sys.argv[2], sys.argv[3::2])["delay_s"])' "$root/python/teleop" "$config" "${sets[@]}")
figure_args=("${run_args[@]}")
"$py" "$root/scripts/plot.py" "$out/run.csv" --out-dir "$out/figures" "${figure_args[@]}" \
  --title "master_node + slave_node over DDS ($clock)" >/dev/null
"$py" "$root/scripts/plot.py" "$out/teleop_sim.csv" --out-dir "$out/figures/teleop_sim" \
  "${figure_args[@]}" --title "teleop_sim (in-process reference)" >/dev/null
# A manipulator run (MuJoCo devices with an end effector): joint, path and contact-force figures
# in joint and Cartesian space, from the recording's export (telemetry carries the end effector).
if head -n 1 "$out/run.csv" | grep -q xs_ee_x && ! head -n 1 "$out/run.csv" | grep -q follow_state; then
  slave_model=$(awk '/^slave:/ {s = 1} s && /^    model: / {print $2; exit}' "$config")
  [[ $slave_model == /* ]] || slave_model=$(dirname "$config")/$slave_model
  "$py" "$root/scripts/plot_arm.py" "$out/run.csv" --model "$slave_model" \
    --delay "${delay:-0.05}" --out-dir "$out/figures/arm" \
    --title "master_node + slave_node over DDS ($clock)" >/dev/null ||
    echo "demo: no arm figures for this model (plot_arm.py draws planar hinge chains)" >&2
fi
# A task-space run (config/desk_to_arm6.yaml): the tool paths, the force and its estimate, the
# tracking and the follow state, and issue 21's measures (docs/task_space.md).
if head -n 1 "$out/run.csv" | grep -q follow_state; then
  "$py" "$root/scripts/plot_task_space.py" "$out/run.csv" --out-dir "$out/figures/task" \
    "${run_args[@]}" --title "master_node + slave_node over DDS ($clock)" >/dev/null
  "$py" "$root/scripts/task_space_metrics.py" "$out/run.csv" "${run_args[@]}" \
    --json "$out/task_space_metrics.json" > "$out/task_space_metrics.txt"
fi
"$py" "$root/scripts/metrics.py" "$out/run.csv" "${run_args[@]}" > "$out/metrics.json"
"$py" "$root/scripts/metrics.py" "$out/teleop_sim.csv" "${run_args[@]}" \
  > "$out/teleop_sim_metrics.json"
echo "demo: done. Output in $out"
echo "  run.mcap (every topic; open it in Foxglove), run_info.txt, run.csv (exported from it)"
echo "  master.csv/slave.csv (each node's own telemetry with link columns), *.log"
echo "  figures/fig1_positions.png fig2_environment_force.png fig3_human_force.png"
echo "  metrics.json; teleop_sim.csv and figures/teleop_sim/ for the in-process reference"
[[ ! -d $out/figures/arm ]] || echo "  figures/arm/: joints, end-effector path, contact torque and force vs estimate"
[[ ! -d $out/figures/task ]] || echo "  figures/task/: tool paths, force and estimate, tracking and follow state; task_space_metrics.txt"
[[ -z $serve ]] || echo "  $(grep -o "live view: [0-9]* clients served.*" "$out/record.log")"

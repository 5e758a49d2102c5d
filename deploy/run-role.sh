#!/usr/bin/env bash
# One roundup process of a run, by role, for running one process per host
# (deploy/README.md): what roundup-launch does on one host, split up.
#   deploy/run-role.sh world | agent-N | target-N | discovery-server
# Settings from the environment (systemd: EnvironmentFile=/etc/roundup/roundup.env):
#   ROUNDUP_BIN       folder of the roundup-* executables (default: build/bin next to this script)
#   ROUNDUP_SCENARIO  scenario YAML (world only; agents and targets get it over DDS)
#   ROUNDUP_OUT       output folder of the world (default runs/<scenario name>)
#   ROUNDUP_DOMAIN    DDS domain id (default 0)
#   ROUNDUP_PROFILE   Fast DDS XML profile (deploy/qos/*.xml; default: none = shared memory + UDP, multicast)
#   ROUNDUP_DISCOVERY_SERVER  IP:PORT of a discovery server: every process is its client (sets
#                     ROS_DISCOVERY_SERVER); the discovery-server role listens there
#   ROUNDUP_STARTUP_TIMEOUT   seconds to wait for the other processes (default 60: hosts start apart)
#   ROUNDUP_ARGS      extra arguments for the process (e.g. "--log-level debug")
#   ROUNDUP_SCHED     batch (default: Linux SCHED_BATCH, as roundup-launch --sched batch) | normal
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
bin=${ROUNDUP_BIN:-$here/../build/bin}
role=${1:?usage: run-role.sh world | agent-N | target-N | discovery-server}
domain=${ROUNDUP_DOMAIN:-0}
timeout=${ROUNDUP_STARTUP_TIMEOUT:-60}
common=(--domain "$domain" --startup-timeout "$timeout")
[[ -n "${ROUNDUP_PROFILE:-}" ]] && common+=(--profile "$ROUNDUP_PROFILE")
if [[ -n "${ROUNDUP_DISCOVERY_SERVER:-}" ]]; then
  export ROS_DISCOVERY_SERVER=$ROUNDUP_DISCOVERY_SERVER
fi
# shellcheck disable=SC2206
extra=(${ROUNDUP_ARGS:-})
case "${ROUNDUP_SCHED:-batch}" in
  batch) pre=(chrt --batch 0) ;;
  normal) pre=() ;;
  *) echo "run-role.sh: ROUNDUP_SCHED must be batch or normal, not '$ROUNDUP_SCHED'" >&2; exit 2 ;;
esac
case "$role" in
  world)
    scenario=${ROUNDUP_SCENARIO:?ROUNDUP_SCENARIO must name the scenario file for the world}
    out=${ROUNDUP_OUT:-runs/$(basename "$scenario" .yaml)}
    exec "${pre[@]}" "$bin/roundup-world" "$scenario" --out "$out" "${common[@]}" "${extra[@]}" ;;
  agent-[0-9]*)
    exec "${pre[@]}" "$bin/roundup-agent" --id "${role#agent-}" "${common[@]}" "${extra[@]}" ;;
  target-[0-9]*)
    exec "${pre[@]}" "$bin/roundup-target" --id "${role#target-}" "${common[@]}" "${extra[@]}" ;;
  discovery-server)
    addr=${ROUNDUP_DISCOVERY_SERVER:?ROUNDUP_DISCOVERY_SERVER=IP:PORT must say where the server listens}
    exec "${pre[@]}" "$bin/roundup-discovery-server" --ip "${addr%:*}" --port "${addr##*:}" "${extra[@]}" ;;
  *)
    echo "run-role.sh: unknown role '$role' (world, agent-N, target-N, discovery-server)" >&2
    exit 2 ;;
esac

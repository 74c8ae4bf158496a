#!/usr/bin/env bash
# Start `crackscope serve` (arguments go to it) in a session of its own, so that once its
# kernels are ready it yields the CPU to a browser on this machine without lowering this
# terminal's session (CRACKSCOPE_SESSION_NICE, here 10 unless set; 0 keeps the priority;
# backend/crackscope/api/priority.py).  Ctrl-C, a hang-up or
# a TERM stops the server as it would stop it in the foreground.
set -uo pipefail
cd "$(dirname "$0")/.."
export CRACKSCOPE_SESSION_NICE="${CRACKSCOPE_SESSION_NICE:-10}"
if ! command -v setsid >/dev/null 2>&1; then
  exec .venv/bin/crackscope serve "$@"
fi
setsid .venv/bin/crackscope serve "$@" &
server=$!
asked=0
trap 'asked=1; kill -TERM "$server" 2>/dev/null' INT TERM HUP
status=0
while kill -0 "$server" 2>/dev/null; do
  wait "$server"
  status=$?
done
# a server that stopped because it was asked to (it re-raises the TERM) stopped cleanly
[ "$asked" = 1 ] && [ "$status" = 143 ] && status=0
exit "$status"

#!/usr/bin/env bash
# Idempotent set-up: a virtualenv in .venv with crackscope installed editable.
#   scripts/setup.sh          the app and its dependencies (no extras)
#   scripts/setup.sh --test   every extra and the test dependencies, and Debian's chromium
#                             for the browser tests (apt-get, as root or with sudo), unless
#                             CRACKSCOPE_CHROMIUM names a Chromium already on the machine or
#                             CRACKSCOPE_SKIP_BROWSER=1 (the browser tests are then deselected)
set -euo pipefail
cd "$(dirname "$0")/.."
want_test=0
[ "${1:-}" = "--test" ] && want_test=1

PY=${PYTHON:-python3}
if [ ! -x .venv/bin/python ]; then
  "$PY" -m venv .venv
fi
extras=""
[ "$want_test" = 1 ] && extras="[test]"
stamp=".venv/.crackscope-installed${extras}"
if [ ! -f "$stamp" ] || [ pyproject.toml -nt "$stamp" ]; then
  echo "setup: installing crackscope${extras} into .venv" >&2
  .venv/bin/python -m pip install -q --upgrade pip
  .venv/bin/python -m pip install -q -e ".${extras}"
  touch "$stamp"
fi

# apt-get, waiting (and saying so) while another install holds the dpkg or apt lock
apt_get() {
  local as=() out status waited=0
  [ "$(id -u)" = 0 ] || as=(sudo)
  while true; do
    status=0
    out=$("${as[@]}" env DEBIAN_FRONTEND=noninteractive apt-get -qq \
          -o DPkg::Lock::Timeout=30 "$@" 2>&1 >/dev/null) || status=$?
    if [ "$status" = 0 ]; then return 0; fi
    if ! grep -qiE "could not get lock|unable to acquire|lock-frontend|is another process using it" <<<"$out" \
       || [ "$waited" -ge 1800 ]; then
      echo "$out" >&2
      return "$status"
    fi
    echo "setup: another package install holds the dpkg/apt lock; waiting for it (${waited} s so far)" >&2
    sleep 10
    waited=$((waited + 40))
  done
}

chromium_wanted() {
  [ "$want_test" = 1 ] || return 1
  if [ -n "${CRACKSCOPE_CHROMIUM:-}" ]; then
    [ -x "$CRACKSCOPE_CHROMIUM" ] && return 1
    echo "setup: CRACKSCOPE_CHROMIUM=$CRACKSCOPE_CHROMIUM is not an executable" >&2
    exit 2
  fi
  case "${CRACKSCOPE_SKIP_BROWSER:-}" in ""|0) ;; *) return 1 ;; esac
  ! command -v chromium >/dev/null 2>&1
}

if chromium_wanted; then
  if [ "$(id -u)" != 0 ] && ! sudo -n true 2>/dev/null; then
    echo "setup: the browser tests need Chromium: installing Debian's needs root or sudo." >&2
    echo "setup: set CRACKSCOPE_CHROMIUM=/path/to/chromium, or CRACKSCOPE_SKIP_BROWSER=1" \
         "to run the suite without its browser tests" >&2
    exit 1
  fi
  echo "setup: installing Debian's chromium for the browser tests (apt-get)" >&2
  apt_get update
  apt_get install -y chromium
fi

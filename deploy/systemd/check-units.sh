#!/usr/bin/env bash
# Checks the systemd units without a running systemd (a container will do):
# - `systemd-analyze verify` finds no error and no unknown or unparsable setting;
# - `systemd-analyze security --offline=true` rates each unit's exposure at 3 or lower;
# - every sandboxing setting that analysis scores is set, but for the few listed below with the
#   reason each unit needs it open; so removing one hardening line fails too, not just several.
set -euo pipefail
cd "$(dirname "$0")"
# ASCII marks in systemd-analyze's table ("-" not set, "+" set), and "." decimals for awk.
export LC_ALL=C

max_exposure=3
units=(siloflowd.service siloflow-worker@.service)
# The scored settings left open, each with why these services need it open.
left_open=(
  'RootDirectory=/RootImage='                # they run the host's installed binaries
  'PrivateNetwork='                          # network services
  'IPAddressDeny='                           # peers may be at any address
  'RestrictAddressFamilies=~AF_(INET|INET6)' # gRPC over TCP
  'RestrictAddressFamilies=~AF_UNIX'         # local sockets (NSS lookups, syslog)
  'PrivateUsers='                            # would hide files readable through a group (a TLS key)
  'DeviceAllow='                             # ProtectClock= itself leaves the RTC readable
)

if ! command -v systemd-analyze >/dev/null 2>&1; then
  echo "check-units: systemd-analyze not found; it is in Debian's systemd package" \
    "(deploy/install-deps.sh --test installs it)" >&2
  exit 1
fi

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# verify refuses an ExecStart= binary that is not installed, so it reads copies whose
# /usr/local/bin/ is a folder of stand-in executables; the rest of each unit is unchanged.
mkdir "$tmp/bin" "$tmp/units"
for exe in siloflowd siloflow-worker; do
  printf '#!/bin/sh\nexit 0\n' >"$tmp/bin/$exe"
  chmod 755 "$tmp/bin/$exe"
done
for unit in "${units[@]}"; do
  sed "s|/usr/local/bin/|$tmp/bin/|g" "$unit" >"$tmp/units/$unit"
done

failed=0
fail() {
  echo "check-units: $*" >&2
  failed=1
}

# verify exits 0 after an unknown key unless --recursive-errors= is given; its output counts too.
# A missing siloflow user is no error here (systemd 252 does not check it; a later one might).
verify() {
  local arg=$1 name=${1##*/} out rc=0 rest
  out=$(systemd-analyze verify --recursive-errors=no --man=no "$arg" 2>&1) || rc=$?
  rest=$(grep -viE "(user|group).*siloflow" <<<"$out" || true)
  if [ -n "$rest" ] || { [ "$rc" -ne 0 ] && [ -z "$out" ]; }; then
    fail "$name: systemd-analyze verify failed (exit $rc):"
    printf '%s\n' "$out" >&2
  else
    echo "check-units: $name: verify ok"
  fi
}
verify "$tmp/units/siloflowd.service"
# A template is verified as one of its instances, so that %i is filled in.
verify "$tmp/units/siloflow-worker@.service:siloflow-worker@1.service"

# --threshold= counts on the 0-100 scale behind the 0.0-10.0 that is printed (systemd 252), so 3.0
# is 30; the printed level is compared too, which holds whatever scale --threshold= uses.
for unit in "${units[@]}"; do
  rc=0
  out=$(systemd-analyze security --no-pager --offline=true --threshold="$((max_exposure * 10))" \
    "$unit" 2>&1) || rc=$?
  level=$(sed -n 's/.*Overall exposure level for [^:]*: \([0-9.]*\).*/\1/p' <<<"$out")
  if [ -z "$level" ] || [ "$rc" -ne 0 ] ||
    ! awk -v l="$level" -v m="$max_exposure" 'BEGIN { exit !(l <= m) }'; then
    fail "$unit: exposure ${level:-unknown}, more than $max_exposure (exit $rc):"
    grep -v '^+ ' <<<"$out" >&2 || true
    continue
  fi
  echo "check-units: $unit: exposure $level (at most $max_exposure)"
  while read -r mark setting description; do
    [ "$mark" = "-" ] || continue
    open=0
    for allowed in "${left_open[@]}"; do [ "$setting" = "$allowed" ] && open=1; done
    [ "$open" -eq 1 ] && continue
    fail "$unit: $setting is not set ($(sed -E 's/ +[0-9.]+ *$//' <<<"$description"))"
  done <<<"$out"
done

exit "$failed"

# Shared helpers of the netem scripts (sourced). DRY_RUN=1 prints every command instead of
# running it; checks are skipped in a dry run so the commands can be reviewed anywhere.
DRY_RUN=${DRY_RUN:-0}
RELAY_HINT="use the userspace relay instead: build/netem_scripts/delay_relay --listen ADDR:PORT --forward ADDR:PORT --delay-fwd SPEC --delay-back SPEC (README, 'Without netem')"

run() {
  if [ "$DRY_RUN" = 1 ]; then
    echo "$*"
  else
    "$@"
  fi
}

# Like run, but a failure is ignored (cleanup of things that may not exist).
run_quiet() {
  if [ "$DRY_RUN" = 1 ]; then
    echo "$*"
  else
    "$@" 2>/dev/null || true
  fi
}

die() {
  echo "$(basename "$0"): $*" >&2
  exit 1
}

need_root_and_tools() {
  [ "$DRY_RUN" = 1 ] && return 0
  [ "$(id -u)" -eq 0 ] || die "must run as root (tc and ip need CAP_NET_ADMIN); try --dry-run to see the commands"
  for t in "$@"; do
    command -v "$t" >/dev/null 2>&1 || die "'$t' not found (Debian package iproute2)"
  done
}

# True when the running kernel has the netem qdisc. Probed in a throw-away namespace so the
# host's interfaces are never touched.
netem_available() {
  local ns="tm_probe_$$" ok=1
  ip netns add "$ns" 2>/dev/null || return 1
  ip -n "$ns" link set lo up 2>/dev/null
  ip netns exec "$ns" tc qdisc add dev lo root netem delay 1ms 2>/dev/null && ok=0
  ip netns del "$ns" 2>/dev/null
  return $ok
}

need_netem() {
  [ "$DRY_RUN" = 1 ] && return 0
  netem_available || die "this kernel has no netem qdisc (tc answers 'Specified qdisc kind is unknown'); $RELAY_HINT"
}

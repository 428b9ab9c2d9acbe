#!/bin/sh
# Runs a command inside a private network namespace (only its own loopback, brought up with
# multicast on), so DDS traffic of a test can never reach a real interface and tests cannot see
# each other. Falls back to an unprivileged user+network namespace, and when neither is permitted
# runs the command as is (the DDS defaults are loopback only, no multicast), saying so.
#   tests/netns_run.sh COMMAND [ARGS...]
if [ "$#" -eq 0 ]; then
  echo "usage: netns_run.sh COMMAND [ARGS...]" >&2
  exit 2
fi
setup='ip link set lo up && ip link set lo multicast on && exec "$@"'
if command -v ip >/dev/null 2>&1; then
  if unshare -n true 2>/dev/null; then
    exec unshare -n sh -c "$setup" netns_run "$@"
  fi
  if unshare -rn true 2>/dev/null; then
    exec unshare -rn sh -c "$setup" netns_run "$@"
  fi
fi
echo "netns_run: no private network namespace here (unshare refused or no ip); running in the host namespace" >&2
exec "$@"

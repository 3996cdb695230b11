#!/usr/bin/env bash
# netns.sh COMMAND [ARG...]: run COMMAND in a private network namespace whose only interface
# is loopback, with multicast on and a multicast route, so that DDS discovery (multicast) and
# all DDS traffic stay on this machine. Every process of one test must run under the SAME call.
#
#   launch_scripts/netns.sh cargo test --release
#
# Needs root, or unprivileged user namespaces (then --map-root-user is used).
set -euo pipefail
if [[ $# -eq 0 ]]; then
  echo "usage: netns.sh COMMAND [ARG...]" >&2
  exit 2
fi
if [[ "${BLADE_NETNS_INSIDE:-}" == 1 ]]; then
  exec "$@"
fi
for tool in unshare ip; do
  command -v "$tool" >/dev/null || { echo "netns.sh: '$tool' not found (apt-get install util-linux iproute2)" >&2; exit 2; }
done
# Inside there is no network: in the source tree, the crates a build inside may need
# (blade_node.sh builds the node if needed) are fetched first (a second when they are here).
root="$(cd "$(dirname "$0")/.." && pwd)"
if [[ -f "$root/Cargo.toml" ]] && command -v cargo >/dev/null && command -v rustc >/dev/null; then
  cargo fetch --quiet --manifest-path "$root/Cargo.toml" --target "$(rustc -vV | sed -n 's/^host: //p')" \
    || echo "netns.sh: cargo fetch failed: a cargo build inside the namespace (no network) may not find its crates" >&2
fi
flags=(--net)
[[ $(id -u) -eq 0 ]] || flags+=(--map-root-user)
exec unshare "${flags[@]}" bash -c '
  set -e
  ip link set lo up
  ip link set lo multicast on
  ip route add 224.0.0.0/4 dev lo
  export BLADE_NETNS_INSIDE=1
  exec "$@"
' netns.sh "$@"

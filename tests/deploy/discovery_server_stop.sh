#!/bin/sh
# The discovery-server unit stops fast-discovery-server with its KillSignal:
# that signal must end it with exit 0 and leave no /dev/shm/fastrtps_*
# segment. As root the server runs in a mount namespace with a /dev/shm of
# its own, so other tests' segments do not count; otherwise only the exit
# code is checked. Arguments: the installed unit file (read for its
# KillSignal), a free UDP port. Skips (77) without fast-discovery-server.
set -u
unit=$1
port=$2
command -v fast-discovery-server >/dev/null 2>&1 || { echo "fast-discovery-server absent: skipped"; exit 77; }
if [ "$(id -u)" -eq 0 ] && [ -z "${POMNET_PRIVATE_SHM:-}" ] && command -v unshare >/dev/null 2>&1; then
  POMNET_PRIVATE_SHM=1 exec unshare --mount sh -c 'mount -t tmpfs tmpfs /dev/shm && exec sh "$0" "$@"' "$0" "$@"
fi
signal=$(sed -n 's/^KillSignal=SIG//p' "$unit")
[ -n "$signal" ] || signal=TERM  # systemd's default
segments() { ls /dev/shm 2>/dev/null | grep -c '^fastrtps_' || true; }
before=$(segments)
# Job control on: a non-interactive shell's background job would ignore SIGINT.
set -m 2>/dev/null
fast-discovery-server -i 0 -l 127.0.0.1 -p "$port" > /dev/null 2>&1 &
pid=$!
set +m 2>/dev/null
# Up once it has made its shared-memory segments (at most 10 s).
i=0
while [ "$(segments)" -le "$before" ] && [ $i -lt 100 ]; do
  sleep 0.1
  i=$((i + 1))
done
during=$(segments)
kill -s "$signal" "$pid"
i=0
while kill -0 "$pid" 2>/dev/null && [ $i -lt 100 ]; do
  sleep 0.1
  i=$((i + 1))
done
if kill -0 "$pid" 2>/dev/null; then
  kill -9 "$pid"
  echo "FAIL: fast-discovery-server did not stop within 10 s of SIG$signal"
  exit 1
fi
wait "$pid"
code=$?
after=$(segments)
where="shared /dev/shm: segments not checked"
[ -n "${POMNET_PRIVATE_SHM:-}" ] && where="private /dev/shm"
echo "KillSignal=SIG$signal: exit $code; fastrtps segments $before before, $during running, $after after ($where)"
[ "$code" -eq 0 ] || { echo "FAIL: fast-discovery-server exited $code on SIG$signal"; exit 1; }
if [ -n "${POMNET_PRIVATE_SHM:-}" ] && [ "$after" -gt "$before" ]; then
  echo "FAIL: SIG$signal left $((after - before)) shared-memory segments"
  exit 1
fi
exit 0

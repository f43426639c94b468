#!/usr/bin/env bash
# Cleanup of the DDS tests (a FIXTURES_CLEANUP test): removes the Fast DDS shared-memory files they leave.
#
# `fastdds shm clean` removes zombie segments and ports that carry a lock file. A process killed with SIGKILL
# (as the liveliness test does on purpose) can also leave a port file that it only *wrote to*: no lock marks it
# as a zombie, so the tool keeps it. Those are removed here, but only ports of the given domain ids (RTPS port
# range 7400 + 250 * domain .. + 249) and only when no live process has the file mapped.
# Usage: clean_shm.sh DOMAIN...
set -uo pipefail

command -v fastdds >/dev/null && fastdds shm clean >/dev/null 2>&1

in_use() {
  grep -qsF "$1" /proc/[0-9]*/maps
}

removed=0
for domain in "$@"; do
  first=$((7400 + 250 * domain))
  for file in /dev/shm/fastrtps_port*; do
    [ -e "$file" ] || continue
    name="${file##*/}"
    port="${name#fastrtps_port}"
    port="${port%%_*}"
    [[ "$port" =~ ^[0-9]+$ ]] || continue
    if [ "$port" -ge "$first" ] && [ "$port" -lt $((first + 250)) ] && ! in_use "$file"; then
      rm -f "$file" "/dev/shm/sem.fastrtps_port${port}_mutex" "/dev/shm/fastrtps_port${port}_el"
      removed=$((removed + 1))
    fi
  done
done
echo "clean_shm: removed $removed port file(s) of domains $*"
exit 0

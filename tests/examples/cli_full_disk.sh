#!/bin/sh
# A run to a full filesystem: exit 2, one line naming the path and ENOSPC, and
# no file in the output folder. Uses a 1 MiB tmpfs when mounting is permitted
# (CI runs as root); otherwise the writer's test hook RLC_TEST_WRITE_LIMIT_BYTES
# makes every output file fail after 100 000 bytes. Prints which it used.
# The disk fills while the run writes, after the free-space check passed: on
# the tmpfs, RLC_TEST_FREE_BYTES stands in for that check's figure (a run too
# big for the disk from the start is cli_no_room.sh's case).
#   cli_full_disk.sh PAPER_REPRODUCTION WORK_DIR
exe=$1 dir=$2/full_disk
mkdir -p "$dir" || exit 1
if mount -t tmpfs -o size=1m tmpfs "$dir" 2>/dev/null; then
  echo "full disk: 1 MiB tmpfs at $dir"
  trap 'umount "$dir"' EXIT
  RLC_TEST_FREE_BYTES=1000000000 sh "$(dirname "$0")/cli_case.sh" 2 \
    "'$dir/.*': No space left on device" "$dir" \
    "$exe" --cycles 2 --out "$dir"
else
  echo "full disk: mount not permitted; injected failure RLC_TEST_WRITE_LIMIT_BYTES=100000"
  rm -rf "$dir" && mkdir -p "$dir"
  RLC_TEST_WRITE_LIMIT_BYTES=100000 sh "$(dirname "$0")/cli_case.sh" 2 \
    "'$dir/trace.csv': No space left on device" "$dir" "$exe" --cycles 2 --out "$dir"
fi

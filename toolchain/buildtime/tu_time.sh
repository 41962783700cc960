#!/bin/sh
# Compiler launcher that records what one translation unit costs to build:
#   CMAKE_CXX_COMPILER_LAUNCHER="/path/tu_time.sh" (before ccache if both are used)
# appends one line per compiler call to $FW_TU_TIMES (default /tmp/fw_tu_times.log):
#   <wall s> <user s> <sys s> <peak RSS KiB> <exit status> <output file>
# The output file is the argument after -o (made absolute). CPU seconds (user + sys) are the figure that
# does not depend on what else the machine runs; wall time does.
LOG=${FW_TU_TIMES:-/tmp/fw_tu_times.log}
out=?
prev=
for a in "$@"; do
  if [ "$prev" = "-o" ]; then out=$a; fi
  prev=$a
done
case "$out" in /*|\?) ;; *) out="$PWD/$out" ;; esac
tmp=$(mktemp)
/usr/bin/time -f "%e %U %S %M" -o "$tmp" "$@"
rc=$?
printf '%s %s %s\n' "$(tail -n 1 "$tmp")" "$rc" "$out" >> "$LOG"
rm -f "$tmp"
exit $rc

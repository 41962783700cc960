#!/bin/sh
# The runners' command lines as a user meets them (hil, can_hil):
#   cli_test.sh HIL CAN_HIL WORK_DIR
# - every bad value gives one line on stderr and exit status 2, before anything runs;
# - an --out or --fault containing a quote, a ';' or $(...) is data, never a shell command.
set -u
HIL=$1; CAN=$2; W=$3
rm -rf "$W"; mkdir -p "$W"
fails=0
ok() { echo "ok   $*"; }
bad() { echo "FAIL $*"; fails=$((fails + 1)); }
refused() {  # refused WHAT CMD...: exit 2 and exactly one line on stderr
  what=$1; shift
  timeout 20 "$@" > "$W/out.txt" 2> "$W/err.txt" < /dev/null; rc=$?
  n=$(wc -l < "$W/err.txt")
  if [ "$rc" -eq 2 ] && [ "$n" -eq 1 ]; then ok "$what: $(cat "$W/err.txt")"; else bad "$what: rc $rc, $n stderr lines: $(head -c 300 "$W/err.txt")"; fi
}
# Every case names a CAN interface that does not exist: a value that is wrongly accepted
# then ends the run at once ("no CAN interface", exit 1) instead of starting a VM.
N=vcan:nosuchcan0
for exe in "$HIL" "$CAN"; do
  name=$(basename "$exe")
  refused "$name --duration nan" "$exe" run robot-vfc --bus $N --out "$W/o" --duration nan
  refused "$name --duration inf" "$exe" run robot-vfc --bus $N --out "$W/o" --duration inf
  refused "$name --duration -2" "$exe" run robot-vfc --bus $N --out "$W/o" --duration -2
  refused "$name --scalar quad" "$exe" run robot-vfc --bus $N --out "$W/o" --scalar quad
  refused "$name --mode fast" "$exe" run robot-vfc --bus $N --out "$W/o" --mode fast
  refused "$name --bus usb" "$exe" run robot-vfc --out "$W/o" --bus usb
  refused "$name --fault drop=nan" "$exe" run robot-vfc --bus $N --out "$W/o" --fault drop=nan
  refused "$name --fault burst=huge" "$exe" run robot-vfc --bus $N --out "$W/o" --fault burst=9223372036854775807:10
  refused "$name --duration (missing)" "$exe" run robot-vfc --bus $N --out "$W/o" --duration
done
# The options of a run over CAN: one parser for hil run and can_hil run (CanArgs::parse_options).
for exe in "$HIL" "$CAN"; do
  name=$(basename "$exe")
  refused "$name --tick-timeout-ms 1e12" "$exe" run robot-vfc --bus $N --out "$W/o" --tick-timeout-ms 1000000000000
  refused "$name --node-kill 0" "$exe" run robot-vfc --bus $N --out "$W/o" --node-kill 0
  refused "$name --node-kill 2.5" "$exe" run robot-vfc --bus $N --out "$W/o" --node-kill 2.5
  refused "$name --node-restart 200" "$exe" run robot-vfc --bus $N --out "$W/o" --node-restart 200
  refused "$name --node-restart 200:-1" "$exe" run robot-vfc --bus $N --out "$W/o" --node-restart 200:-1
  refused "$name --node-restart 200:nan" "$exe" run robot-vfc --bus $N --out "$W/o" --node-restart 200:nan
  refused "$name --node-restart x:1" "$exe" run robot-vfc --bus $N --out "$W/o" --node-restart x:1
  refused "$name --plant-kill -3" "$exe" run robot-vfc --bus $N --out "$W/o" --plant-kill -3
  refused "$name --plant-kill (missing)" "$exe" run robot-vfc --bus $N --out "$W/o" --plant-kill
  refused "$name --node-kill with --plant-kill" "$exe" run robot-vfc --bus $N --out "$W/o" --node-kill 5 --plant-kill 5
  refused "$name --node-restart under pil" "$exe" run robot-vfc --bus pil --out "$W/o" --node-restart 5:1
done
# Scenario options (--key=value): a value the scenario cannot run with is refused before
# anything runs, by both front ends (the scenario's own configuration parser).
for exe in "$HIL" "$CAN"; do
  name=$(basename "$exe")
  refused "$name robot --velocity_hz=nan" "$exe" run robot-vfc --bus $N --out "$W/o" --velocity_hz=nan
  refused "$name robot --velocity_hz=-40" "$exe" run robot-vfc --bus $N --out "$W/o" --velocity_hz=-40
  refused "$name robot --velocity_hz=600 (above Nyquist)" "$exe" run robot-vfc --bus $N --out "$W/o" --velocity_hz=600
  refused "$name robot --theta0=1,2,3,4,inf" "$exe" run robot-vfc --bus $N --out "$W/o" --theta0=1,2,3,4,inf
  refused "$name robot --payload=-5" "$exe" run robot-vfc --bus $N --out "$W/o" --payload=-5
  refused "$name robot --q0=1" "$exe" run robot-nf --bus $N --out "$W/o" --q0=1
  refused "$name robot --bogus=1" "$exe" run robot-vfc --bus $N --out "$W/o" --bogus=1
  refused "$name wing --gamma=1x" "$exe" run wing-u20 --bus $N --out "$W/o" --gamma=1x
  refused "$name wing --gamma=nan" "$exe" run wing-u20 --bus $N --out "$W/o" --gamma=nan
  refused "$name wing --rate-hz=0" "$exe" run wing-u20 --bus $N --out "$W/o" --rate-hz=0
  refused "$name wing --actuator=bogus" "$exe" run wing-u20 --bus $N --out "$W/o" --actuator=bogus
  refused "$name wing --law=bogus" "$exe" run wing-u15-lco --bus $N --out "$W/o" --law=bogus
  refused "$name wing --bogus=1" "$exe" run wing-u20 --bus $N --out "$W/o" --bogus=1
  refused "$name uuv --mu=nan" "$exe" run uuv-track --bus $N --out "$W/o" --mu=nan
  refused "$name uuv --rate=-400" "$exe" run uuv-track --bus $N --out "$W/o" --rate=-400
  refused "$name uuv --nav=gps" "$exe" run uuv-practical --bus $N --out "$W/o" --nav=gps
  refused "$name uuv --substeps=0" "$exe" run uuv-track --bus $N --out "$W/o" --substeps=0
done
refused "hil wing side-by-side --gamma=nan" "$HIL" run wing-u20-zero-box --bus inproc --out "$W/o" --gamma=nan
refused "hil uuv-sweep --mu=-1" "$HIL" run uuv-sweep --bus inproc --out "$W/o" --mu=-1
refused "hil demo --velocity_hz=nan" "$HIL" demo --bus inproc --out "$W/o" --velocity_hz=nan
refused "hil --node-kill with --bus inproc" "$HIL" run robot-vfc --bus inproc --out "$W/o" --node-kill 5
refused "hil --if (can_hil's internal option)" "$HIL" run robot-vfc --bus inproc --out "$W/o" --if vcan0
refused "hil --unknown" "$HIL" run robot-vfc --bus $N --out "$W/o" --unknown
refused "hil unknown scenario" "$HIL" run no-such-scenario --bus $N --out "$W/o"
refused "hil unknown verb" "$HIL" runn robot-vfc
refused "hil run without a scenario" "$HIL" run
# Help: exit 0, on stdout, names every option run accepts and every scenario.
for h in "--help" "help" "run --help" "run robot-vfc --help"; do
  # shellcheck disable=SC2086
  timeout 20 "$HIL" $h > "$W/help.txt" 2> "$W/err.txt"; rc=$?
  miss=""
  for o in --out --bus --mode --scalar --duration --fault --no-plots VM_ACCEL; do
    grep -q -- "$o" "$W/help.txt" || miss="$miss $o"
  done
  if [ "$rc" -eq 0 ] && [ -z "$miss" ] && [ ! -s "$W/err.txt" ]; then ok "hil $h"; else bad "hil $h: rc $rc, missing:$miss"; fi
done
timeout 20 "$HIL" run --help > "$W/help.txt" 2>&1
for s in $("$HIL" list | awk '!/^#/ {print $1}'); do grep -q "^  $s " "$W/help.txt" || bad "hil run --help does not list $s"; done
# hil list says how long each scenario runs: a simulated length ("30 s", "2 x 20 s") on every row.
bad_len=$("$HIL" list | awk '!/^#/ && !($3 ~ /^[0-9]+$/ && $4 == "s") && !($3 ~ /^[0-9]+$/ && $4 == "x" && $5 ~ /^[0-9]+$/ && $6 == "s") {print $1}')
[ -z "$bad_len" ] && ok "hil list gives every scenario's simulated length" || bad "hil list rows without a length: $bad_len"
[ -e "$W/o" ] && bad "a refused run created its output directory" || ok "no refused run wrote an output"
# One scenario table per system: every can_hil scenario (but the CAN layer's test fixture) is a
# hil scenario of the same system.
"$HIL" list | awk '!/^#/ {print $1, $2}' > "$W/hil_list.txt"
n_can=0
for s in $("$CAN" list | awk '$2 != "fixture" {print $1 ":" $2}'); do
  n_can=$((n_can + 1))
  grep -qx "${s%%:*} ${s#*:}" "$W/hil_list.txt" || bad "can_hil scenario $s is not a hil scenario of that system"
done
[ "$n_can" -gt 0 ] && ok "can_hil lists $n_can scenarios, each a hil scenario" || bad "can_hil lists no scenario"

# Injection: --out with a quote. The bus is an interface that does not exist, so can_hil
# stops at once ("no CAN interface"); a shell command line would have run `touch`.
M="$W/pwned"
timeout 60 "$HIL" run robot-vfc --bus vcan:nosuchcan0 --out "$W/x'; touch $M; echo '" --no-plots > "$W/inj.txt" 2>&1
timeout 60 "$HIL" run robot-vfc --bus vcan:nosuchcan0 --out "$W/y\$(touch $M)" --no-plots >> "$W/inj.txt" 2>&1
[ -e "$M" ] && bad "a quote in --out ran a command ($M exists)" || ok "--out with quotes and \$(...) ran no command"
ls "$W" | grep -q "x'; touch" && ok "the output went to the directory named literally" || bad "no directory with the literal name: $(ls "$W")"
[ "$fails" -eq 0 ] && echo "cli_test: all passed" || echo "cli_test: $fails failed"
[ "$fails" -eq 0 ]

#!/usr/bin/env bash
# smoke_run.sh - check the README's first command end to end, as a user would run it:
# start `./maglev run` in a process group of its own, wait for five status lines in hold,
# press "Ctrl-C" (SIGINT to the whole group, as a terminal does), and check that the
# platform landed, the coils went off and the command exited 0.
#
#   tools/smoke_run.sh [JUNIT_XML]     (writes a one-case JUnit file when given)
set -uo pipefail
TOP=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
OUT=${1:-}
LOG=$TOP/build/smoke_run.log
mkdir -p "$TOP/build"

start=$(date +%s)
setsid "$TOP/maglev" run rviz:=false >"$LOG" 2>&1 </dev/null &
pid=$!
ok=1 why=""
for _ in $(seq 900); do
	[ "$(grep -c 'mode=hold' "$LOG")" -ge 5 ] && break
	kill -0 "$pid" 2>/dev/null || break
	sleep 1
done
if [ "$(grep -c 'mode=hold' "$LOG")" -lt 5 ]; then
	ok=0 why="fewer than 5 status lines in mode hold"
fi
kill -INT -- "-$pid" 2>/dev/null
for _ in $(seq 60); do kill -0 "$pid" 2>/dev/null || break; sleep 0.5; done
if kill -0 "$pid" 2>/dev/null; then
	kill -KILL -- "-$pid" 2>/dev/null
	ok=0 why="${why:+$why; }did not exit within 30 s of Ctrl-C"
fi
wait "$pid"
rc=$?
[ "$rc" = 0 ] || { ok=0; why="${why:+$why; }exit status $rc"; }
grep -q "landed, coils off" "$LOG" || { ok=0; why="${why:+$why; }no 'landed, coils off'"; }
grep -q "mode=landing" "$LOG" || { ok=0; why="${why:+$why; }never reported mode landing"; }
secs=$(( $(date +%s) - start ))
tail -12 "$LOG"
if [ -n "$OUT" ]; then
	esc=$(printf '%s' "$why" | sed 's/&/\&amp;/g; s/</\&lt;/g; s/"/\&quot;/g')
	{
		echo '<?xml version="1.0" encoding="UTF-8"?>'
		echo "<testsuite name=\"run-smoke\" tests=\"1\" failures=\"$((1 - ok))\" time=\"$secs\">"
		if [ "$ok" = 1 ]; then
			echo '<testcase classname="maglev" name="run_levitates_then_lands_on_ctrl_c"/>'
		else
			echo "<testcase classname=\"maglev\" name=\"run_levitates_then_lands_on_ctrl_c\"><failure message=\"$esc\"/></testcase>"
		fi
		echo '</testsuite>'
	} >"$OUT"
fi
if [ "$ok" = 1 ]; then
	echo "smoke_run: ./maglev run levitated, landed on Ctrl-C and exited 0 (${secs} s)"
	exit 0
fi
echo "smoke_run: FAILED: $why (log: build/smoke_run.log)"
exit 1

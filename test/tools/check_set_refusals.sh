#!/bin/sh
# The tools refuse, with exit status 2 and the reason, what they cannot apply: an unknown
# key, a key of a table the tool does not apply, a value that is not a finite decimal or
# is out of range, a NaN duration.   check_set_refusals.sh BUILD_DIR
set -u
B=$1
fails=0
expect() { # expect WHY TOOL ARGS... : exit 2 and WHY on stderr
	why=$1; shift
	err=$("$@" 2>&1 >/dev/null); rc=$?
	if [ "$rc" != 2 ] || ! printf '%s' "$err" | grep -q "$why"; then
		echo "FAIL: $* -> exit $rc, '$err' (expected 2 and '$why')"; fails=$((fails + 1))
	else
		echo "ok: $* -> $err"
	fi
}
for tool in maglev_faults maglev_goal_streams; do
	expect "no such parameter" "$B/$tool" --set controller/no_such_key=1
	expect "not a parameter this tool applies" "$B/$tool" --set rig/levitating/turns=5
	expect "not a parameter this tool applies" "$B/$tool" --set can/startup_timeout_s=3
	expect "not a finite decimal" "$B/$tool" --set controller/bandwidth_trans_hz=0x10
	expect "not a finite decimal" "$B/$tool" --set controller/bandwidth_trans_hz=nan
	expect "not a finite decimal" "$B/$tool" --set controller/bandwidth_trans_hz=inf
	expect "not a finite decimal" "$B/$tool" --set controller/bandwidth_trans_hz=
	expect "outside" "$B/$tool" --set controller/bandwidth_trans_hz=1e9
	expect "not KEY=VALUE" "$B/$tool" --set controller/bandwidth_trans_hz
	expect "not applied by this tool" "$B/$tool" --set loop/cpu=1
	expect "not applied by this tool" "$B/$tool" --set loop/rt_priority=5
done
expect "sets the move limits itself" "$B/maglev_goal_streams" --tuning max --set controller/speed_trans_m_s=0.01
expect "not a finite decimal" "$B/maglev_faults" --rate-hz nan
expect "not a finite decimal" "$B/maglev_faults" --late 0x1
expect "not a finite decimal" "$B/maglev_headless" --duration nan
expect "not a finite decimal" "$B/maglev_headless" --duration 1e
expect "no such parameter" "$B/maglev_headless" --set can/no_such_key=1
expect "not a parameter this tool applies" "$B/maglev_headless" --set rig/levitating/turns=5
expect "not a finite decimal" "$B/maglev_rig_emulator" --duration nan
expect "not a finite decimal" "$B/maglev_bench_soak" --rate-hz inf
[ "$fails" = 0 ] && echo "every refusal as expected" || echo "$fails refusals missing"
exit $((fails != 0))

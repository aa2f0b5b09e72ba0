#!/usr/bin/env python3
"""Hardware in the loop over a real kernel CAN stack (vcan0): maglev_headless (the server's
core on the socketcan backend) and maglev_rig_emulator (the rig), two processes.

  hil_test.py CASE HEADLESS EMULATOR SOURCE_DIR

Cases: closed_loop_levitation_for_10_s, watchdog_lands_when_the_server_is_killed,
malformed_frames_from_cansend_change_nothing, candump_capture_decodes_with_the_dbc,
faults_on_the_can_path_end_safely (frames lost, corrupted, duplicated, delayed at 0.1-50 %,
a stuck, noisy or silent sensor, amplifier faults: each holds or lands within the limits;
a Markdown table of the figures for docs/reliability.md), calibrate_a_deviated_rig_over_can
(maglev_calibrate, beside HEADLESS, on the socketcan backend against an emulator whose rig
carries a hidden deviation: docs/calibration.md).
Run as root on a Linux with vcan0 up (CAN FD MTU): ./maglev test runs them in a qemu guest
(tools/can-vm.sh). The guest is emulated in software (about ten times slower than the
host, and translates code the first time it runs: the first second is slow), so the loop
runs at 500 Hz on the paper plant and lifts off 2 s after it starts (the field plant's physics does not keep
real time there; on a real machine hil.launch runs it) with a sensor timeout of 50
exchanges; everything else is as configured in config/.

Hold tolerance in the guest (docs/can-protocol.md): the emulator's true pose within 30 um of
the goal on X, Y, Z and 1 mrad on the angles at every logged instant (100 Hz) of the hold
(the server's own window, from its CLOCK_MONOTONIC), RMS under 3 um and 50 urad. This is
looser than the simulated rig's hold (0.1 um) by what the emulated CPU costs: the guest runs
about 30 times slower than the host, the loop overruns 1-4 % of its cycles, and a stall of
the server alone for tens of milliseconds (the host descheduling a virtual CPU) kicks the
yaw axis, the rig's least stiff, by up to 0.4 mrad (12 runs, 2026-12-13). The emulator's
own stalls pause its physics (--max-catchup-s 0.004) as they pause the server's. Except in
the watchdog case, the emulator runs in lock-step with the server's SYNCs (--lockstep-s:
the same frames on the same bus, the rig's time advanced one exchange period per SYNC), so
a stall of the server alone pauses the rig too; HIL_REALTIME=1 runs every case on the
clock, as on a real machine.

A case that fails after the guest stalled the server's loop (STALL_OVERRUNS deadlines
missed between two of the server's 5 ms polls) or starved it (more than STARVED_PER_S
missed in one second) or the emulator (more than a tenth of its answers reaching the
server a cycle late), or a calibration whose fit's residual says its data were disturbed
(CAL_DISTURBED_RESIDUAL), is inconclusive and runs again, up to ATTEMPTS times; the output
says "INCONCLUSIVE" with the figures. A failure without either fails at once, and so does
the last attempt: a loop the code itself makes too slow fails every attempt. The fault
campaign runs each of its parts again after any failure (up to ATTEMPTS times, printed as
RETRY), since the guest also starves the emulator, which the server's counters do not see.
"""
import csv
import json
import math
import os
import re
import signal
import subprocess
import sys
import tempfile
import time

TOL_TRANS_M, TOL_ROT_RAD = 30e-6, 1e-3
RMS_TRANS_M, RMS_ROT_RAD = 3e-6, 50e-6
GUEST_ARGS = ["--plant", "paper", "--rate-hz", os.environ.get("HIL_RATE_HZ", "500"),
              "--rt-priority", os.environ.get("HIL_RT_PRIORITY", "60"),
              "--set", "can/startup_timeout_s=60", "--set", "can/sensor_timeout_exchanges=50",
              "--set", "can/amp_timeout_s=0.2", "--levitate-after", "2"]
# the emulated guest stalls every process at once now and then (the host deschedules it):
# the rig's physics pauses with the server instead of catching up on stale currents
EMU_PRIORITY = os.environ.get("HIL_EMU_PRIORITY", "70")
EMU_ARGS = ["--plant", "paper", "--tick-hz", "1000", "--sim-rate-hz", "2000",
            "--max-catchup-s", "0.004"]
# and the rig's physics in lock-step with the server's SYNCs (one exchange period per SYNC;
# HIL_REALTIME=1 runs it on the clock): the CAN path is the same, but a stall of the server
# alone cannot let the emulated platform run on stale currents. Not for the watchdog case,
# whose point is the clock.
LOCKSTEP = [] if os.environ.get("HIL_REALTIME") == "1" else [
    "--lockstep-s", str(1.0 / float(os.environ.get("HIL_RATE_HZ", "500")))]
# the guest stalls now and then for tens of milliseconds (the watchdog case keeps the rig's
# 20 ms; the others must not fail on a stall the real rig's machine does not have)
GUEST_WATCHDOG = ["--watchdog-s", "0.1"]

failures = []
# A stall: the server's loop missed at least this many deadlines at once (20 ms at 500 Hz,
# the real rig's amplifier watchdog). The real rig's machine (PREEMPT_RT, an isolated CPU)
# does not do that; the software-emulated guest now and then does (its host deschedules a
# virtual CPU). A case that fails after such a stall says nothing about the code: it is
# run again, up to ATTEMPTS times, and says so. A failure without a stall fails at once.
# Or a starvation: more than a tenth of one second's cycles overran (the guest's loop
# overruns 1-4 % of its cycles when it is not starved).
STALL_OVERRUNS = 10
STARVED_PER_S = 0.1 * int(os.environ.get("HIL_RATE_HZ", "500"))
ATTEMPTS = 3
stall = {"burst": 0, "per_s": 0, "late": 0.0, "residual": 0.0}


def note_stall(text):
    """The largest burst of missed deadlines and the most in one second, as the server's
    status lines ("burst B/S") and summary report them."""
    for m in re.finditer(r"burst (\d+)/(\d+)", text):
        stall["burst"] = max(stall["burst"], int(m.group(1)))
        stall["per_s"] = max(stall["per_s"], int(m.group(2)))
    for m in re.finditer(r"\"overrun_burst\": (\d+), \"overruns_period_max\": (\d+)", text):
        stall["burst"] = max(stall["burst"], int(m.group(1)))
        stall["per_s"] = max(stall["per_s"], int(m.group(2)))


def stalled():
    # or the emulator starved: more than a tenth of its answers missed the next cycle
    # or, calibrating, the fit's own residual says the exchange's timing was disturbed
    return (stall["burst"] >= STALL_OVERRUNS or stall["per_s"] >= STARVED_PER_S or
            stall["late"] > 0.1 or stall["residual"] > CAL_DISTURBED_RESIDUAL)


def note_answers(c):
    """The share of exchanges whose answer did not reach the server by its next cycle."""
    if c["exchanges"]:
        stall["late"] = max(stall["late"], 1.0 - c["gap_groups"] / c["exchanges"])


def check(cond, what):
    print(("ok   " if cond else "FAIL ") + what, flush=True)
    if not cond:
        failures.append(what)


class Emulator:
    def __init__(self, exe, src, tmp, extra=(), priority=EMU_PRIORITY):
        self.log = os.path.join(tmp, "emu.csv")
        self.out = open(os.path.join(tmp, "emu.out"), "w+")
        # real-time priority above the server's loop (60), as the rig's own electronics
        # answer whatever the PC does: below it, the loop starved the emulator in the
        # guest and 7-25 % of its answers came late, in runs (docs/reliability.md)
        self.p = subprocess.Popen(["chrt", "-f", priority, exe, "--dir", src, "--log",
                                   self.log] +
                                  EMU_ARGS + list(extra),
                                  stdout=self.out, stderr=subprocess.STDOUT)
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline:
            time.sleep(0.2)
            self.out.seek(0)
            if "emulator: the rig on" in self.out.read():
                return
            if self.p.poll() is not None:
                break
        raise SystemExit("the emulator did not start:\n" + self.text())

    def text(self):
        self.out.seek(0)
        return self.out.read()

    def stop(self):
        self.p.send_signal(signal.SIGTERM)
        self.p.wait(60)
        t = self.text()
        print(t, end="")
        m = re.search(r"^emulator-json: (.*)$", t, re.M)
        return json.loads(m.group(1)) if m else None

    def rows(self):
        with open(self.log) as f:
            return [{k: float(v) for k, v in r.items()} for r in csv.DictReader(f)]


def headless(exe, src, *args, wait=True):
    cmd = [exe, "--dir", src, "--backend", "socketcan"] + GUEST_ARGS + list(args)
    if not wait:
        return subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=300)
    return r.returncode, r.stdout


def wait_for_start(p):
    """Read the server's output until its loop starts (after the model, the socket and the
    rig's first answer, which take seconds in the guest); the text read so far."""
    text = ""
    for line in p.stdout:
        text += line
        if line.startswith("headless: socketcan backend on"):
            return text
    raise SystemExit("the server's core did not start:\n" + text)


def summary(text):
    note_stall(text)
    m = re.search(r"^headless-json: (.*)$", text, re.M)
    return json.loads(m.group(1)) if m else None


def hold_error(rows, t0, t1):
    """Largest and RMS true-pose error over the emulator's log rows within [t0, t1]."""
    sel = [r for r in rows if t0 <= r["mono_s"] <= t1]
    keys = ["x_m", "y_m", "z_m", "roll_rad", "pitch_rad", "yaw_rad"]
    mx = [max(abs(r[k]) for r in sel) for k in keys] if sel else [math.inf] * 6
    rms = [math.sqrt(sum(r[k] ** 2 for r in sel) / len(sel)) for k in keys] if sel else [math.inf] * 6
    return len(sel), mx, rms


def check_hold(rows, t0, t1, what):
    n, mx, rms = hold_error(rows, t0, t1)
    print("  %s: %d samples over %.1f s; max error %s um / %s urad; RMS %s um / %s urad" % (
        what, n, t1 - t0, " ".join("%.3f" % (1e6 * v) for v in mx[:3]),
        " ".join("%.2f" % (1e6 * v) for v in mx[3:]), " ".join("%.3f" % (1e6 * v) for v in rms[:3]),
        " ".join("%.2f" % (1e6 * v) for v in rms[3:])))
    check(n >= 0.5 * 100 * (t1 - t0), "%s: the emulator logged the hold (%d rows)" % (what, n))
    um = lambda v: " ".join("%.2f" % (1e6 * x) for x in v)
    check(all(v <= TOL_TRANS_M for v in mx[:3]) and all(v <= TOL_ROT_RAD for v in mx[3:]),
          "%s: the true pose stays within 30 um / 1 mrad (max %s um, %s urad)" % (
              what, um(mx[:3]), um(mx[3:])))
    check(all(v <= RMS_TRANS_M for v in rms[:3]) and all(v <= RMS_ROT_RAD for v in rms[3:]),
          "%s: RMS error under 3 um / 50 urad (%s um, %s urad)" % (what, um(rms[:3]), um(rms[3:])))


def case_closed_loop(hl, emu_exe, src, tmp):
    emu = Emulator(emu_exe, src, tmp, GUEST_WATCHDOG + LOCKSTEP)
    rc, out = headless(hl, src, "--duration", "16", "--hold-from", "5")
    t_end = time.monotonic()
    js = emu.stop()
    print(out, end="")
    s = summary(out)
    check(rc == 0 and s is not None, "the server's core ran and exited 0 (rc %d)" % rc)
    if not s:
        return
    check(s["faults"] == 0 and s["hw_faults"] == 0,
          "no fault latched (faults 0x%x, backend 0x%x)" % (s["faults"], s["hw_faults"]))
    check(s["final_mode"] == "idle", "it landed at the end (%s)" % s["final_mode"])
    check(s["hold_s"] >= 10.0 and s["outside_hold"] == 0,
          "held for %.2f s without leaving the hold (at least 10 s; %d samples outside)" % (
              s["hold_s"], s["outside_hold"]))
    c = s["can"]
    note_answers(c)
    check(c["gap_groups"] >= 0.9 * c["exchanges"],
          "gap groups answered %d of %d exchanges" % (c["gap_groups"], c["exchanges"]))
    check(js is not None and js["watchdog_trips"] == 0 or (js and js["first_trip_mono_s"] > t_end - 0.5),
          "the amplifiers' watchdog did not trip while the server ran")
    # the hold as the server saw it (CLOCK_MONOTONIC, the emulator's log clock), less its
    # first second and last half second
    rows = emu.rows()
    check_hold(rows, s["hold_first_mono_s"] + 1.0, s["hold_last_mono_s"] - 0.5, "closed loop")


def case_watchdog(hl, emu_exe, src, tmp):
    # on the clock, the emulator keeps its earlier place below the loop (50): its physics
    # ticks above the loop's cycles failed "levitating before the kill" once in four
    # guest runs at 70 (never at 50 in CI), and the watchdog needs no answers in time
    emu = Emulator(emu_exe, src, tmp, priority="50")
    t_start = time.monotonic()
    p = headless(hl, src, "--duration", "60", wait=False)
    wait_for_start(p)
    time.sleep(6.0)  # lift-off 2 s after the start
    t_kill = time.monotonic()
    p.kill()  # SIGKILL: no landing, no last frame
    note_stall(p.stdout.read())  # its status lines up to the kill
    p.wait()
    time.sleep(2.5)
    js = emu.stop()
    check(js is not None, "the emulator reported")
    if not js:
        return
    rows = emu.rows()
    up = [r for r in rows if t_kill - 1.0 <= r["mono_s"] <= t_kill]
    check(up and all(abs(r["z_m"]) < TOL_TRANS_M for r in up),
          "levitating before the kill (|z| at most %.1f um in its last second)" % (
              1e6 * max(abs(r["z_m"]) for r in up) if up else math.nan))
    check(js["watchdog_trips"] == 1, "the watchdog tripped once (%d)" % js["watchdog_trips"])
    silent = js["first_trip_mono_s"] - js["last_setpoint_at_trip_mono_s"]
    print("  killed at +%.3f s; last setpoint %.1f ms before the kill; tripped %.1f ms after "
          "the last setpoint (watchdog %.0f ms)" % (
              t_kill - t_start, 1e3 * (t_kill - js["last_setpoint_at_trip_mono_s"]),
              1e3 * silent, 1e3 * js["watchdog_s"]))
    check(js["watchdog_s"] <= silent <= js["watchdog_s"] + 0.010,
          "tripped within 10 ms after the watchdog time")
    check(js["first_trip_mono_s"] - t_kill < js["watchdog_s"] + 0.1, "tripped after the kill")
    after = [r for r in rows if r["mono_s"] >= js["first_trip_mono_s"] + 1.0]
    landed_z = js["final_pose"][2]
    check(after and all(r["current_max_a"] < 1e-3 for r in after), "coil currents are zero")
    check(after and all(abs(r["z_m"] - landed_z) < 2e-5 and abs(r["vz_m_s"]) < 1e-3 for r in after),
          "the platform rests on its stops (z %.3f mm)" % (1e3 * landed_z))
    check(landed_z < -1e-3, "the stops are below the levitation height")


# frames a rig could never send, as cansend writes them; what the decoder must call them
MALFORMED = [
    ("190##1" + "00" * 24, "wrong length"),                 # GAP_FD of 24 bytes
    ("190#" + "00" * 8, "wrong format"),                     # GAP_FD's id in a classic frame
    ("180#" + "00" * 8, None),                               # the classic layout's GAP:
                                                             # not in the fd layout's filters
    ("190##1" + "FFFFFF" + "00" * 21 + "00" + "01" + "00" * 6, "out of range"),  # 16.7 mm, valid
    ("701#0000", "bad counter"),                             # a heartbeat out of sequence
    ("00000190#0000000000000000", None),                     # extended id: filtered out
    ("190#R", None),                                         # remote frame: filtered out
    ("555#01", None),                                        # not the rig's: filtered out
]


def case_malformed(hl, emu_exe, src, tmp):
    # one cansend first, so that the injection does not also load it from the host's /usr
    subprocess.run(["cansend", "vcan0", "555#00"], check=True)
    emu = Emulator(emu_exe, src, tmp, GUEST_WATCHDOG + LOCKSTEP)
    # injected while the loop runs and exchanges with the rig, the platform on its pads
    # (starting processes stalls the emulated guest for tens of milliseconds, which a hold
    # there does not survive reliably); then lift-off and a hold show nothing changed
    p = headless(hl, src, "--duration", "17", "--hold-from", "10", "--levitate-after", "6",
                 wait=False)
    head = wait_for_start(p)
    time.sleep(3.0)  # lift-off 6 s after the start
    for frame, _ in MALFORMED:
        r = subprocess.run(["nice", "-n", "19", "cansend", "vcan0", frame], capture_output=True,
                           text=True)
        check(r.returncode == 0, "cansend vcan0 %s" % frame)
    out, _ = p.communicate(timeout=120)
    out = head + out
    emu.stop()
    print(out, end="")
    s = summary(out)
    check(p.returncode == 0 and s is not None, "the server's core ran and exited 0")
    if not s:
        return
    note_answers(s["can"])
    rej = s["can"]["rejected"]
    want = {}
    for _, code in MALFORMED:
        if code:
            want[code] = want.get(code, 0) + 1
    for code in ("wrong length", "wrong format", "out of range"):
        check(rej[code] == want[code], "%s: %d refused (%d sent)" % (code, rej[code], want[code]))
    check(rej["bad counter"] >= want["bad counter"], "bad counter: %d refused" % rej["bad counter"])
    check(rej["unknown id"] == 0, "the kernel filters kept foreign ids away (unknown id %d)"
          % rej["unknown id"])
    check(s["faults"] == 0 and s["hw_faults"] == 0 and s["final_mode"] == "idle",
          "no fault; lifted off, held, then landed as asked")
    check(s["hold_s"] >= 6.0, "held %.1f s after the injection" % s["hold_s"])
    check_hold(emu.rows(), s["hold_first_mono_s"] + 0.5, s["hold_last_mono_s"] - 0.5,
               "after the injection")


def parse_dbc(path):
    msgs, fd_ids = {}, set()
    cur = None
    for line in open(path):
        m = re.match(r"BO_ (\d+) (\w+): (\d+) (\w+)", line)
        if m:
            cur = {"name": m.group(2), "len": int(m.group(3)), "signals": {}}
            msgs[int(m.group(1))] = cur
            continue
        m = re.match(r" SG_ (\w+) : (\d+)\|(\d+)@1([+-]) \(([^,]+),([^)]+)\) \[([^|]+)\|([^\]]+)\]", line)
        if m and cur is not None:
            cur["signals"][m.group(1)] = dict(start=int(m.group(2)), bits=int(m.group(3)),
                                              signed=m.group(4) == "-", scale=float(m.group(5)),
                                              offset=float(m.group(6)), min=float(m.group(7)),
                                              max=float(m.group(8)))
        m = re.match(r'BA_ "VFrameFormat" BO_ (\d+) 14;', line)
        if m:
            fd_ids.add(int(m.group(1)))
    return msgs, fd_ids


def decode(sig, data):
    raw = int.from_bytes(data, "little") >> sig["start"] & ((1 << sig["bits"]) - 1)
    if sig["signed"] and raw >> (sig["bits"] - 1):
        raw -= 1 << sig["bits"]
    return raw * sig["scale"] + sig["offset"]


def case_candump(hl, emu_exe, src, tmp):
    cap = os.path.join(tmp, "capture.log")
    dump = subprocess.Popen(["candump", "-L", "vcan0"], stdout=open(cap, "w"))
    time.sleep(0.5)
    emu = Emulator(emu_exe, src, tmp, GUEST_WATCHDOG + LOCKSTEP)
    rc, out = headless(hl, src, "--duration", "6", "--hold-from", "5")
    emu.stop()
    time.sleep(0.3)
    dump.send_signal(signal.SIGINT)
    dump.wait(10)
    print(out, end="")
    check(rc == 0, "the session ran (rc %d)" % rc)
    msgs, fd_ids = parse_dbc(os.path.join(src, "config", "maglev.dbc"))
    check(len(msgs) >= 20 and fd_ids, "the DBC has %d frames, %d of them CAN FD" % (len(msgs), len(fd_ids)))
    n, seen, bad = 0, {}, []
    last = {}
    for line in open(cap):
        m = re.match(r"\(\d+\.\d+\) vcan0 ([0-9A-F]+)#(#[0-9A-F])?([0-9A-F]*)$", line.strip())
        if not m:
            bad.append("unparsed: " + line.strip())
            continue
        n += 1
        cid, is_fd, data = int(m.group(1), 16), m.group(2) is not None, bytes.fromhex(m.group(3))
        msg = msgs.get(cid)
        if msg is None:
            bad.append("id 0x%X not in the DBC" % cid)
            continue
        if len(data) != msg["len"] or is_fd != (cid in fd_ids):
            bad.append("%s: %d bytes, fd %s (DBC: %d, fd %s)" % (msg["name"], len(data), is_fd,
                                                              msg["len"], cid in fd_ids))
            continue
        seen[msg["name"]] = seen.get(msg["name"], 0) + 1
        vals = {k: decode(s, data) for k, s in msg["signals"].items()}
        for k, v in vals.items():
            s = msg["signals"][k]
            if k.endswith("_gap") and vals.get(k[:-4] + "_valid", 1) < 0.5:
                continue  # an invalid reading may carry anything
            if not s["min"] - 1e-9 <= v <= s["max"] + 1e-9:
                bad.append("%s.%s = %g outside its range" % (msg["name"], k, v))
        if msg["name"] in ("SYNC", "HOST_HB", "AMP_HB"):
            c = int(vals["counter"])
            if msg["name"] in last and c != (last[msg["name"]] + 1) % 256:
                bad.append("%s counter %d after %d" % (msg["name"], c, last[msg["name"]]))
            last[msg["name"]] = c
    print("  %d frames captured: %s" % (n, ", ".join("%s %d" % kv for kv in sorted(seen.items()))))
    for b in bad[:10]:
        print("  " + b)
    check(n > 1000, "a capture of the session (%d frames)" % n)
    check(not bad, "every frame has a DBC id and length, and its signals decode in range (%d bad)" % len(bad))
    for name in ("SYNC", "SETPOINT_FD", "GAP_FD", "AMP_STATUS_FD", "HOST_HB", "AMP_HB"):
        check(seen.get(name, 0) > 0, "%s is in the capture" % name)


# Faults on the CAN path, injected by the emulator from --fault-at (5 s: after the lift-off)
# into the rig's outgoing frames, its sensors and its amplifiers. What each may end in:
HOLD, LAND = 1, 2
# Half the rig's frames lost or late: the bench may hold, or land; it does not meet its
# touchdown limit then (the estimate is stale half the time), so such a landing must only
# be far from a drop: under half the speed of a fall from the hold onto the stops.
HARSH = 4
DROP_M_S = math.sqrt(2 * 9.81 * 1.505e-3)
CAN_FAULTS = [("frames lost %g %%" % (100 * p), ["--drop", str(p)], HOLD)
              for p in (0.001, 0.01, 0.1)] + [
    ("frames lost 50 %", ["--drop", "0.5"], HOLD | LAND | HARSH)] + [
    ("frames corrupted %g %%" % (100 * p), ["--corrupt", str(p)], HOLD)
    for p in (0.001, 0.01, 0.1)] + [
    ("frames corrupted 50 %", ["--corrupt", "0.5"], HOLD | LAND | HARSH)] + [
    ("frames duplicated %g %%" % (100 * p), ["--duplicate", str(p)], HOLD)
    for p in (0.001, 0.01, 0.1, 0.5)] + [
    ("frames delayed 2 ms, %g %%" % (100 * p), ["--delay", str(p)], HOLD)
    for p in (0.001, 0.01, 0.1)] + [
    ("frames delayed 2 ms, 50 %", ["--delay", "0.5"], HOLD | LAND | HARSH),
    ("one sensor stuck (gap_sensor_5)", ["--stuck-sensor", "4"], HOLD),
    ("one sensor's noise x10 (gap_sensor_1)", ["--noisy-sensor", "0"], HOLD),
    ("one sensor silent (gap_sensor_5)", ["--silent-sensor", "4"], HOLD),
    ("amplifier over-temperature (coil 11)", ["--amp-fault", "10:overtemp"], LAND),
    ("amplifier over-current, its coil off (coil 11)", ["--amp-fault", "10:overcurrent"], LAND),
]
TOUCHDOWN_MAX_M_S = 0.005  # config/limits.yaml: touchdown_speed_max_m_s
LIMIT_A = 2.0              # config/limits.yaml: every coil's current limit


FAULT_AT_S = 5.0  # the emulator's time (its log's t_s)


def can_fault_run(hl, emu_exe, src, label, opts, expect):
    """One fault: the emulator with it from 5 s, the server levitating from 2 s to 9 s.
    Returns the checks that failed and a table row."""
    bad = []
    with tempfile.TemporaryDirectory() as tmp:
        emu = Emulator(emu_exe, src, tmp, GUEST_WATCHDOG + LOCKSTEP +
                       ["--fault-at", str(FAULT_AT_S)] + opts)
        rc, out = headless(hl, src, "--duration", "9", "--hold-from", "3")
        js = emu.stop()
        s = summary(out)
        rows = emu.rows()
    if s is None or js is None:
        return ["no summary (rc %d)" % rc], None
    landed = s["faults"] != 0 or s["hw_faults"] != 0
    got = LAND if landed else HOLD
    if not got & expect:
        bad.append("ended in %s" % ("a landing" if landed else "a hold"))
    imax = max(r["current_max_a"] for r in rows) if rows else math.inf
    if not imax <= LIMIT_A + 1e-9:
        bad.append("a current of %.3f A" % imax)
    if not js["finite"]:
        bad.append("a non-finite state")
    touch, err = None, None
    if landed:
        # touchdown: the fastest descent within 50 um of the pads after the fault, at any
        # physics tick (the emulator's log column; its rows are 10 ms apart), as
        # maglev_faults measures it. Before, this took |vz| of the rows over the whole
        # run within 50 um of the rest height: the lift-off's rise and any rebound too.
        z_rest = js["final_pose"][2]
        before = [r for r in rows if r["t_s"] < FAULT_AT_S]
        if not (before and before[-1]["z_m"] > z_rest + 1e-3):
            bad.append("the platform was not up when the fault came (z %.3f mm at %.1f s)" % (
                1e3 * before[-1]["z_m"] if before else math.nan, FAULT_AT_S))
        after = [r["descent_near_pads_m_s"] for r in rows if r["t_s"] >= FAULT_AT_S]
        touch = max(after) if after else math.inf
        limit = 0.5 * DROP_M_S if expect & HARSH else TOUCHDOWN_MAX_M_S
        if not (z_rest < -1e-3 and touch <= limit):
            bad.append("touchdown %.1f mm/s (limit %.1f), at z %.3f mm" % (
                1e3 * touch, 1e3 * limit, 1e3 * z_rest))
    else:
        n, mx, _ = hold_error(rows, s["hold_first_mono_s"] + 0.5, s["hold_last_mono_s"] - 0.3)
        err = mx
        if not (n > 100 and all(v <= TOL_TRANS_M for v in mx[:3]) and
                all(v <= TOL_ROT_RAD for v in mx[3:])):
            bad.append("the hold left 30 um / 1 mrad (%d samples)" % n)
    c = s["can"]
    rej = sum(c["rejected"].values())
    row = "| %s | %s | %s | %s | %s | %.3f | %d | %d | %d |" % (
        label, " or ".join(n for b, n in ((HOLD, "holds"), (LAND, "controlled landing" + (
            " (under half a drop)" if expect & HARSH else ""))) if expect & b),
        ("controlled landing (faults 0x%x, backend 0x%x)" % (s["faults"], s["hw_faults"])
         if landed else "holds"),
        "%.1f" % (1e3 * touch) if touch is not None else "-",
        "%.1f / %.0f" % (1e6 * max(err[:3]), 1e6 * max(err[3:])) if err else "-",
        imax, js["dropped"] + js["corrupted"] + js["duplicated"] + js["delayed"],
        c["gap_missed"], rej)
    return bad, row


def case_can_faults(hl, emu_exe, src, tmp):
    # Each part runs again after any failure, up to ATTEMPTS times, and says so: besides
    # the stalls the server counts, the emulated guest starves the emulator too (its
    # answers then reach the server a cycle late), which nothing here can count. A fault
    # the code mishandles fails every attempt; the table says how many each took.
    rows, retried = [], 0
    for label, opts, expect in CAN_FAULTS:
        for attempt in range(1, ATTEMPTS + 1):
            stall.update(burst=0, per_s=0, late=0.0, residual=0.0)
            bad, row = can_fault_run(hl, emu_exe, src, label, opts, expect)
            if not bad or attempt == ATTEMPTS:
                break
            retried += 1
            print("RETRY %s (attempt %d): %s (the server's loop: %d deadlines missed at "
                  "once, %d in a second)" % (label, attempt, "; ".join(bad), stall["burst"],
                                            stall["per_s"]), flush=True)
        check(not bad, "%s: %s" % (label, "; ".join(bad) if bad else "as expected") +
              (" (attempt %d)" % attempt if attempt > 1 else ""))
        if row:
            rows.append(row.rstrip() + " %d |" % attempt)
    print("| fault (from 5 s) | expected | outcome | touchdown (mm/s) | largest true error in "
          "hold (um / urad) | largest current (A) | frames injected | gap groups missed | "
          "frames refused | attempts |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    print("\n".join(rows))
    print("%d part(s) of %d needed another attempt" % (retried, len(CAN_FAULTS)))


# cases that run their parts again themselves (a whole run again would take too long)
OWN_RETRIES = {"faults_on_the_can_path_end_safely"}

# the emulator's hidden truth for the calibration case: coils, mass, sensors' offsets, a
# stiffness of its own (the paper plant takes no centre-of-mass offset). Uncalibrated, the
# scales are up to 20 % off force / mass, the offsets up to 15 um and the stiffness 30 %.
CAL_COILS = [1.15, 1, 1, 1, 1, 1, 1, 1, 0.88, 1, 1, 1.1, 1, 0.85]
CAL_MASS = 1.06
CAL_OFFSETS = [0, 1.5e-5, 0, 0, 0, 0, 1e-5, -8e-6]
# The fit's residual, m/s^2: 0.00036-0.00052 on a quiet host (with the late readings left
# out of the lock-in). Above this something the fit does not see disturbed the run (0.0048
# once in CI, 0.0037 once in 22 runs in the guest, with no answer late, no SYNC and no
# setpoint group lost; cause not found), and the fit leaves the vertical offsets and the
# centre of mass unidentified, as it should.
CAL_DISTURBED_RESIDUAL = 0.002
CAL_STIFFNESS = float(os.environ.get("CAL_STIFFNESS", "1.3"))  # (another: an experiment)


def case_calibrate(hl, emu_exe, src, tmp):
    import yaml
    truth = ["--set", "sim/deviation/coil_force_scale=[%s]" % ",".join(map(str, CAL_COILS)),
             "--set", "sim/deviation/mass_scale=%g" % CAL_MASS,
             "--set", "sim/deviation/sensor_offset_m=[%s]" % ",".join(map(str, CAL_OFFSETS)),
             "--set", "sim/stiffness_scale=%g" % CAL_STIFFNESS]
    emu = Emulator(emu_exe, src, tmp, GUEST_WATCHDOG + LOCKSTEP + truth)
    out = os.path.join(tmp, "cal.yaml")
    exe = os.path.join(os.path.dirname(hl), "maglev_calibrate")
    cmd = [exe, "--dir", src, "--backend", "socketcan", "--interface", "vcan0",
           "--plant", "paper", "--out", out,
           "--set", "loop/rate_hz=" + os.environ.get("HIL_RATE_HZ", "500"),
           "--set", "loop/rt_priority=" + os.environ.get("HIL_RT_PRIORITY", "60"),
           "--set", "can/startup_timeout_s=60", "--set", "can/sensor_timeout_exchanges=50",
           "--set", "can/amp_timeout_s=0.2"] + os.environ.get("CAL_EXTRA", "").split()
    t0 = time.monotonic()
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                       timeout=900)
    wall = time.monotonic() - t0
    js = emu.stop()
    print(r.stdout, end="")
    note_stall(r.stdout)
    check(r.returncode == 0 and os.path.exists(out),
          "maglev_calibrate over vcan0 exited 0 and wrote its file (rc %d, %.0f s)" % (
              r.returncode, wall))
    rows = emu.rows()
    if rows:
        last = rows[-1]
        check(last["z_m"] < -1e-3, "the rig is landed at the end (z %.3f mm)" % (1e3 * last["z_m"]))
    check(js is not None and js["watchdog_trips"] == 0,
          "the amplifiers' watchdog did not trip (the tool landed and switched off itself)")
    if r.returncode != 0 or not os.path.exists(out):
        return
    text = open(out).read()
    print(text, end="")
    cal = yaml.safe_load(text)["calibration"]
    stall["residual"] = cal["residual_rms_m_s2"] or 0.0
    check(cal.get("backend") == "socketcan", "the file names its backend (%r)" % cal.get("backend"))
    check(cal["rig_time_s"] < 60, "within 60 s of rig time (%.1f s)" % cal["rig_time_s"])
    # Over CAN the lock-in takes the setpoints (AMP_STATUS comes every tenth exchange), and
    # so do the statics (the hold and the pose holds): with the measured currents in the
    # statics the fit's residual was 2-4 times the in-process one and varied from run to
    # run (0.0008-0.0059 m/s^2), the scales' worst error up to 5 % and the vertical
    # offsets up to 7 um. Setpoints throughout: the vertical offsets 0.4-4.7 um off, all
    # four together, in step with the window's cycles whose readings were the exchange
    # before's; with those left out of the readings' lock-in (21 runs of 22): 0.00036-0.00052
    # m/s^2, the vertical offsets within 0.01-1.22 um (their sigma 1.6 um). Bounds: the
    # issue's 2 % for the scales and 2 um for every offset; the vertical ones within 2.5
    # of their own sigmas too.
    a = cal["coil_accel_scale"]
    worst = max(abs(a[j] / (CAL_COILS[j] / CAL_MASS) - 1) if a[j] is not None else math.inf
                for j in range(14))
    check(worst < 0.02,
          "every coil's scale within 2 %% of force / mass over CAN (worst %.2f %%)" % (100 * worst))
    o = cal["sensor_offset_m"]
    errs = [abs(x - t) if x is not None else math.inf for x, t in zip(o, CAL_OFFSETS)]
    print("  offsets' errors: %s um; residual %.2g m/s^2, delay %.0f us" % (
        " ".join("%.2f" % (1e6 * e) for e in errs), cal["residual_rms_m_s2"],
        1e6 * cal["delay_s"]))
    sg = cal["sensor_offset_m_sigma"]
    check(all(sg[k] is not None and errs[k] < 2.5 * sg[k] for k in range(4)),
          "the vertical sensors: offsets within 2.5 sigma (%s um)" % " ".join(
              "%.1f" % (2.5e6 * x) if x is not None else "-" for x in sg[:4]))
    check(max(errs[:4]) < 2e-6, "the vertical sensors: offsets within 2 um (%s um)" % " ".join(
        "%.2f" % (1e6 * e) for e in errs[:4]))
    check(max(errs[4:]) < 2e-6, "the sensors across the platform: offsets within 2 um")
    k = cal["stiffness_scale"]
    check(k is not None and abs(k / CAL_STIFFNESS - 1) < 0.03,
          "the stiffness within 3 %% of the rig's over CAN (%s against %g)" % (k, CAL_STIFFNESS))


CASES = {
    "closed_loop_levitation_for_10_s": case_closed_loop,
    "watchdog_lands_when_the_server_is_killed": case_watchdog,
    "malformed_frames_from_cansend_change_nothing": case_malformed,
    "candump_capture_decodes_with_the_dbc": case_candump,
    "faults_on_the_can_path_end_safely": case_can_faults,
    "calibrate_a_deviated_rig_over_can": case_calibrate,
}


def main():
    if len(sys.argv) != 5 or sys.argv[1] not in CASES:
        sys.exit(__doc__)
    for attempt in range(1, ATTEMPTS + 1):
        failures.clear()
        stall.update(burst=0, per_s=0, late=0.0, residual=0.0)
        with tempfile.TemporaryDirectory() as tmp:
            CASES[sys.argv[1]](sys.argv[2], sys.argv[3], sys.argv[4], tmp)
        print("attempt %d: the loop missed at most %d deadlines at once, %d in one second; "
              "%.0f %% of the answers late" % (attempt, stall["burst"], stall["per_s"],
                                               100 * stall["late"]))
        if not failures or not stalled() or attempt == ATTEMPTS or sys.argv[1] in OWN_RETRIES:
            break
        print("INCONCLUSIVE attempt %d: %d check(s) failed after the guest stalled or starved "
              "the server's loop (%d deadlines missed at once, limit %d; %d in one second, "
              "limit %d) or the emulator (%.0f %% of its answers late, limit 10 %%), or the "
              "calibration's fit says so (residual %.2g m/s^2, limit %g); again\n" % (
                  attempt, len(failures), stall["burst"], STALL_OVERRUNS, stall["per_s"],
                  STARVED_PER_S, 100 * stall["late"], stall["residual"],
                  CAL_DISTURBED_RESIDUAL), flush=True)
    print("%d check(s) failed" % len(failures) if failures else "all checks passed")
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()

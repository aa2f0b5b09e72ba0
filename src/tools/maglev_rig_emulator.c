/* maglev_rig_emulator.c - plays the rig on a CAN interface: the simulated physics of
 * the platform (the field plant of hw_sim, in real time), its 14 coil amplifiers and 8 gap
 * sensors, speaking the protocol of can_proto.h exactly as the rig does, so the server's
 * socketcan backend can be run and tested without the rig (launch/hil.launch; the tests
 * in test/vm/).
 *
 *   maglev_rig_emulator [OPTION]...   (the options: usage() below, or --help)
 *
 * Its own timing, for emulated guests: --max-catchup-s drops the time beyond it that the
 * emulator itself was late, so a machine that stalls every process at once pauses the rig
 * with the server instead of letting it fall; --lockstep-s advances the physics by the
 * server's period on each SYNC instead of on the clock, so a machine that stalls the server
 * alone does not let the rig run on stale currents (the watchdog then counts in that time
 * too: its test runs in real time). Arguments containing ":=" (roslaunch's __name:=, __log:=,
 * remappings) are skipped.
 * The amplifiers' watchdog latches: once tripped, currents stay zero until a setpoint with
 * enable = 0 re-arms it. The AMP_HB state says: bit 0 enabled, bit 1 watchdog tripped.
 * At exit one line "emulator: ..." sums up (ticks, late ticks, frames, watchdog trips).
 */
#define _GNU_SOURCE
#include <errno.h>
#include <math.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "../../bench/bench_common.h"
#include "cli.h"
#include "maglev/proto/can_proto.h"
#include "maglev/cansock.h"
#include "maglev/hw_sim.h"

static volatile sig_atomic_t g_stop;
static void on_signal(int sig)
{
	(void)sig;
	g_stop = 1;
}

struct delayed {
	double due_s;
	struct can_raw f;
};

struct emu {
	int fd, layout;
	struct plant plant;
	struct hw_sim sim; /* around plant */
	const struct rig *rig;
	struct can_host_rx rx;
	double t0, dt_s, watchdog_s;
	double last_setpoint_s;
	double lockstep_s, lock_t; /* --lockstep-s; the rig's own time then */
	uint64_t lock_ticks;
	uint64_t last_setpoint_count;
	int armed, tripped, enable;
	uint64_t trips;
	double first_trip_s, last_setpoint_at_trip_s; /* CLOCK_MONOTONIC */
	double setpoint_a[MAGLEV_MAX_COILS];
	double temperature_c[MAGLEV_MAX_COILS];
	uint8_t amp_faults[MAGLEV_MAX_COILS];
	uint8_t hb_counter;
	uint64_t syncs, status_every;
	/* faults */
	double drop, duplicate, corrupt, delay, delay_s, fault_at_s, noise_factor;
	int stuck_sensor, noisy_sensor, silent_sensor, amp_fault_coil, amp_fault_kind;
	int error_frame_class, error_frame_sent, faults_on;
	double stuck_value_m;
	uint64_t dropped, duplicated, corrupted, delayed_n, tx, tx_fail, rx_frames;
	uint64_t rng;
	struct delayed queue[256];
	int n_queue;
	struct hw_sample sample;
	FILE *log;
	/* touchdowns: the fastest descent at any tick within 50 um above the height the
	 * platform rested at when the emulator started (its pads), since the last log row;
	 * the rows come at 100 Hz, and a platform at 5 mm/s crosses 50 um in 10 ms */
	double z_pads_m, descent_near_pads_m_s;
};

static double now_s(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static double urand(struct emu *e)
{
	e->rng ^= e->rng << 13;
	e->rng ^= e->rng >> 7;
	e->rng ^= e->rng << 17;
	return (double)(e->rng >> 11) * 0x1.0p-53;
}

static double gauss(struct emu *e)
{
	double u = urand(e), v = urand(e);
	return sqrt(-2.0 * log(u > 1e-300 ? u : 1e-300)) * cos(2.0 * M_PI * v);
}

static void raw_send(struct emu *e, const struct can_raw *f)
{
	if (cansock_send(e->fd, f) == 0)
		e->tx++;
	else
		e->tx_fail++;
}

/* The rig's outgoing frames pass the fault injection. */
static void send_rig(struct emu *e, const struct can_raw *f0, double t)
{
	struct can_raw f = *f0;

	if (e->faults_on) {
		if (e->drop > 0 && urand(e) < e->drop) {
			e->dropped++;
			return;
		}
		if (e->corrupt > 0 && urand(e) < e->corrupt) {
			/* what a receiver can detect: a wrong length, a foreign id, a garbled
			 * counter (bit errors in values are the bus CRC's to catch) */
			double r = urand(e);
			if (r < 1.0 / 3)
				f.len = f.len > 1 ? (uint8_t)(f.len - 1) : 2;
			else if (r < 2.0 / 3)
				f.id = 0x555;
			else
				f.data[f.len - 1] ^= 0xA5;
			e->corrupted++;
		}
		if (e->delay > 0 && urand(e) < e->delay && e->n_queue < 256) {
			e->queue[e->n_queue].due_s = t + e->delay_s;
			e->queue[e->n_queue].f = f;
			e->n_queue++;
			e->delayed_n++;
			return;
		}
		if (e->duplicate > 0 && urand(e) < e->duplicate) {
			raw_send(e, &f);
			e->duplicated++;
		}
	}
	raw_send(e, &f);
}

static void flush_delayed(struct emu *e, double t)
{
	int k = 0;
	for (int i = 0; i < e->n_queue; i++) {
		if (e->queue[i].due_s <= t)
			raw_send(e, &e->queue[i].f);
		else
			e->queue[k++] = e->queue[i];
	}
	e->n_queue = k;
}

/* SYNC: the sensors sample now and answer with its counter. */
static void answer_sync(struct emu *e, double t)
{
	struct can_raw f[CAN_MAX_FRAMES];
	double gap[CAN_GAPS] = {0};
	uint32_t valid = 0;

	hw_read(&e->sim.hw, &e->sample);
	for (int k = 0; k < CAN_GAPS && k < e->sample.n_sensors; k++) {
		gap[k] = e->sample.gap_m[k];
		if (e->sample.gap_valid_mask & (1u << k))
			valid |= 1u << k;
	}
	if (e->faults_on) {
		if (e->stuck_sensor >= 0)
			gap[e->stuck_sensor] = e->stuck_value_m;
		if (e->noisy_sensor >= 0)
			gap[e->noisy_sensor] += sqrt(e->noise_factor * e->noise_factor - 1.0) *
						e->rig->params.sensor_noise_m * gauss(e);
		if (e->silent_sensor >= 0)
			valid &= ~(1u << e->silent_sensor);
	} else if (e->stuck_sensor >= 0) {
		e->stuck_value_m = gap[e->stuck_sensor];
	}
	int n = can_encode_gaps(e->layout, gap, valid, e->rx.sync_counter, f);
	for (int i = 0; i < n; i++)
		send_rig(e, &f[i], t);
	if (++e->syncs % e->status_every == 0) {
		double cur[MAGLEV_MAX_COILS];
		hw_sim_currents(&e->sim, cur);
		n = can_encode_amp_status(e->layout, cur, e->temperature_c, e->amp_faults, f);
		for (int i = 0; i < n; i++)
			send_rig(e, &f[i], t);
	}
}

static void tick(struct emu *e, double t);

static void take_frames(struct emu *e, double t)
{
	struct can_raw f;
	int msg;

	for (int k = 0; k < 256; k++) {
		int rc = cansock_recv(e->fd, &f);
		if (rc <= 0)
			return;
		e->rx_frames++;
		if (can_decode_host(&f, &e->rx, &msg) != CAN_OK)
			continue;
		if (msg == CANM_SYNC) {
			if (e->lockstep_s > 0.0) { /* the server's period passes, then it samples */
				const long n = lround(e->lockstep_s / e->dt_s);
				for (long i = 0; i < (n > 0 ? n : 1); i++) {
					tick(e, e->lock_t);
					e->lock_t += e->dt_s;
					e->lock_ticks++;
				}
			}
			answer_sync(e, t);
		} else if (e->rx.setpoint_complete_count != e->last_setpoint_count) {
			e->last_setpoint_count = e->rx.setpoint_complete_count;
			e->last_setpoint_s = e->lockstep_s > 0.0 ? e->lock_t : t;
			for (int j = 0; j < e->rig->n_coils; j++)
				e->setpoint_a[j] = e->rx.setpoint_complete_a[j];
			e->enable = e->rx.setpoint_complete_enable;
			if (!e->enable)
				e->tripped = 0; /* re-armed */
			if (e->enable)
				e->armed = 1;
		}
	}
}

/* One physics tick: the watchdog, the amplifiers' command, the plant. */
static void tick(struct emu *e, double t)
{
	struct hw_command cmd;

	if (e->armed && !e->tripped && t - e->last_setpoint_s > e->watchdog_s) {
		e->tripped = 1;
		if (!e->trips++) {
			e->first_trip_s = t;
			e->last_setpoint_at_trip_s = e->last_setpoint_s;
		}
		fprintf(stderr, "emulator: t=%.3f s: no setpoint for %.1f ms: amplifiers off\n",
			t - e->t0, 1e3 * (t - e->last_setpoint_s));
	}
	cmd.n_coils = e->rig->n_coils;
	cmd.enable = e->enable && !e->tripped;
	for (int j = 0; j < e->rig->n_coils; j++) {
		cmd.current_a[j] = e->setpoint_a[j];
		if (e->amp_faults[j] & CAN_AMP_OVERCURRENT)
			cmd.current_a[j] = 0.0;
		e->amp_faults[j] = (uint8_t)((e->amp_faults[j] & ~CAN_AMP_WATCHDOG) |
					     (e->tripped ? CAN_AMP_WATCHDOG : 0));
	}
	hw_write(&e->sim.hw, &cmd);
	double q[AX_COUNT], v[AX_COUNT];
	plant_state(&e->plant, q, v);
	if (q[AX_Z] <= e->z_pads_m + 50e-6 && -v[AX_Z] > e->descent_near_pads_m_s)
		e->descent_near_pads_m_s = -v[AX_Z];
}

/* The error frame classes --error-frame takes, in cansock's class order. */
static const char *const error_frame_names[CANSOCK_ERR_CLASSES] = {
	"txtimeout", "lostarb", "crtl", "prot", "trx", "ack", "busoff", "buserror", "restarted"};

static int parse_class(const char *s)
{
	for (int c = 0; c < CANSOCK_ERR_CLASSES; c++)
		if (!strcmp(s, error_frame_names[c]))
			return c;
	return -1;
}

/* JSON has no NaN: a non-finite value (a platform thrown off its pads) is reported as 1e300 */
static double fin(double x)
{
	return isfinite(x) ? x : 1e300;
}

static void usage(FILE *f)
{
	fprintf(f,
		"usage: maglev_rig_emulator [OPTION]...\n"
		"\n"
		"Plays the rig on a CAN interface: the simulated rig's physics in real time, its 14\n"
		"coil amplifiers (with their watchdog) and 8 gap sensors, speaking the rig's protocol\n"
		"(docs/can-protocol.md). At exit one line \"emulator: ...\" and \"emulator-json: {...}\".\n"
		"\n"
		"  --dir DIR             the package: urdf/ and config/ (default: %s)\n"
		"  --interface IF        CAN interface (default: vcan0)\n"
		"  --layout fd|classic   CAN frame layout (default: fd)\n"
		"  --duration S          stop after S seconds, s; 0: at SIGINT or SIGTERM (default: 0)\n"
		"  --tick-hz HZ          physics ticks per second, 500 to 50000, Hz (default: 5000)\n"
		"  --sim-rate-hz HZ      RK4 substeps per second, Hz (default: sim/rate_hz of\n"
		"                        config/sim.yaml)\n"
		"  --watchdog-s S        setpoints older than this switch the amplifiers off, > 0, s\n"
		"                        (default: 0.020)\n"
		"  --max-catchup-s S     physics run at once after the emulator itself was late, s,\n"
		"                        above 0 to 1; time beyond it is dropped (counted as late\n"
		"                        ticks), so a machine that stalls every process at once pauses\n"
		"                        the rig with the server (default: 0.010)\n"
		"  --lockstep-s P        lock-step, s: no physics on the clock; each SYNC first\n"
		"                        advances it by P (the server's exchange period), then is\n"
		"                        answered; the watchdog counts in that time too; 0: real time\n"
		"                        (default: 0)\n"
		"  --plant field|paper   the simulated plant (default: field)\n"
		"  --seed N              the noise's and the fault injection's seed, 0 to 2147483647\n"
		"                        (default: 1)\n"
		"  --log FILE            CSV at 100 Hz: the true pose, currents, state, and the fastest\n"
		"                        descent within 50 um of the pads since the row before\n"
		"                        (default: none)\n"
		"  --set KEY=VALUE       a sim/ parameter of the rig's hidden truth, e.g.\n"
		"                        sim/deviation/coil_force_scale=[1.1,1,...] (docs/calibration.md;\n"
		"                        lists as flow lists); up to 32 (default: none, the\n"
		"                        description's rig)\n"
		"\n"
		"Fault injection, from --fault-at on (rates: fractions of the rig's outgoing frames,\n"
		"0 to 1; sensors K 0 to %d, coils J 0 to %d):\n"
		"  --fault-at T          when the faults start, s after the start (default: 0)\n"
		"  --drop P              frames dropped (default: 0)\n"
		"  --duplicate P         frames sent twice (default: 0)\n"
		"  --corrupt P           frames corrupted: length, id or counter (default: 0)\n"
		"  --delay P             frames delayed by --delay-s (default: 0)\n"
		"  --delay-s S           the delay, s (default: 0.002)\n"
		"  --stuck-sensor K      sensor K's reading freezes, still marked valid (default: none)\n"
		"  --noisy-sensor K      sensor K's noise times --noise-factor (default: none)\n"
		"  --noise-factor F      at least 1 (default: 10)\n"
		"  --silent-sensor K     sensor K stops answering, marked invalid (default: none)\n"
		"  --amp-fault J:overtemp|J:overcurrent\n"
		"                        coil J's amplifier reports it; over-current also switches\n"
		"                        that amplifier off (default: none)\n"
		"  --error-frame CLASS   one error frame at --fault-at, CLASS one of:\n"
		"                        ",
		MAGLEV_SOURCE_DIR, CAN_GAPS - 1, CAN_COILS - 1);
	for (int c = 0; c < CANSOCK_ERR_CLASSES; c++)
		fprintf(f, "%s%s", c ? " " : "", error_frame_names[c]);
	fprintf(f,
		"\n"
		"                        (default: none)\n"
		"\n"
		"  -h, --help            print this text and exit\n"
		"  --version             print the version and exit\n"
		"\n"
		"Arguments containing \":=\" (roslaunch's __name:=, __log:=, remappings) are skipped.\n"
		"Exit status: 0 stopped; 1 the rig, the CAN interface or the log cannot be opened; 2 a\n"
		"usage error.\n");
}

int main(int argc, char **argv)
{
	static struct emu e;
	static struct bench_config b;
	const char *dir = MAGLEV_SOURCE_DIR, *iface = "vcan0", *log_path = NULL;
	double duration = 0, tick_hz = 5000, seed = 1, sim_rate = 0, max_catchup_s = 0.010;
	int plant = PLANT_FIELD, n_set = 0;
	const char *sets[32];
	char err[512];

	e.layout = CAN_LAYOUT_FD;
	e.watchdog_s = 0.020;
	e.delay_s = 0.002;
	e.noise_factor = 10;
	e.stuck_sensor = e.noisy_sensor = e.silent_sensor = e.amp_fault_coil = -1;
	e.error_frame_class = -1;
	enum {
		OPT_DIR = CLI_OPT, OPT_INTERFACE, OPT_LAYOUT, OPT_DURATION, OPT_TICK_HZ,
		OPT_SIM_RATE_HZ, OPT_WATCHDOG_S, OPT_MAX_CATCHUP_S, OPT_LOCKSTEP_S, OPT_PLANT,
		OPT_SEED, OPT_LOG, OPT_DROP, OPT_DUPLICATE, OPT_CORRUPT, OPT_DELAY, OPT_DELAY_S,
		OPT_FAULT_AT, OPT_STUCK_SENSOR, OPT_NOISY_SENSOR, OPT_NOISE_FACTOR,
		OPT_SILENT_SENSOR, OPT_AMP_FAULT, OPT_ERROR_FRAME, OPT_SET,
	};
	static const struct option options[] = {
		{"dir", required_argument, NULL, OPT_DIR},
		{"interface", required_argument, NULL, OPT_INTERFACE},
		{"layout", required_argument, NULL, OPT_LAYOUT},
		{"duration", required_argument, NULL, OPT_DURATION},
		{"tick-hz", required_argument, NULL, OPT_TICK_HZ},
		{"sim-rate-hz", required_argument, NULL, OPT_SIM_RATE_HZ},
		{"watchdog-s", required_argument, NULL, OPT_WATCHDOG_S},
		{"max-catchup-s", required_argument, NULL, OPT_MAX_CATCHUP_S},
		{"lockstep-s", required_argument, NULL, OPT_LOCKSTEP_S},
		{"plant", required_argument, NULL, OPT_PLANT},
		{"seed", required_argument, NULL, OPT_SEED},
		{"log", required_argument, NULL, OPT_LOG},
		{"drop", required_argument, NULL, OPT_DROP},
		{"duplicate", required_argument, NULL, OPT_DUPLICATE},
		{"corrupt", required_argument, NULL, OPT_CORRUPT},
		{"delay", required_argument, NULL, OPT_DELAY},
		{"delay-s", required_argument, NULL, OPT_DELAY_S},
		{"fault-at", required_argument, NULL, OPT_FAULT_AT},
		{"stuck-sensor", required_argument, NULL, OPT_STUCK_SENSOR},
		{"noisy-sensor", required_argument, NULL, OPT_NOISY_SENSOR},
		{"noise-factor", required_argument, NULL, OPT_NOISE_FACTOR},
		{"silent-sensor", required_argument, NULL, OPT_SILENT_SENSOR},
		{"amp-fault", required_argument, NULL, OPT_AMP_FAULT},
		{"error-frame", required_argument, NULL, OPT_ERROR_FRAME},
		{"set", required_argument, NULL, OPT_SET},
		CLI_STD_OPTIONS,
		{0},
	};
	struct cli cli = {.prog = "maglev_rig_emulator", .usage = usage, .options = options,
			  .skip_ros_args = true};

	for (int o; (o = cli_next(&cli, argc, argv)) != -1;) {
		const char *v = optarg;
		char kind[32] = "";
		switch (o) {
		case OPT_DIR: dir = v; break;
		case OPT_INTERFACE: iface = v; break;
		case OPT_LAYOUT:
			if (!strcmp(v, "fd"))
				e.layout = CAN_LAYOUT_FD;
			else if (!strcmp(v, "classic"))
				e.layout = CAN_LAYOUT_CLASSIC;
			else
				cli_usage_error(&cli, "--layout: '%.32s' is not fd or classic", v);
			break;
		case OPT_DURATION: duration = bench_number("--duration", v); break;
		case OPT_TICK_HZ: tick_hz = bench_number("--tick-hz", v); break;
		case OPT_SIM_RATE_HZ: sim_rate = bench_number("--sim-rate-hz", v); break;
		case OPT_WATCHDOG_S: e.watchdog_s = bench_number("--watchdog-s", v); break;
		case OPT_MAX_CATCHUP_S: max_catchup_s = bench_number("--max-catchup-s", v); break;
		case OPT_LOCKSTEP_S: e.lockstep_s = bench_number("--lockstep-s", v); break;
		case OPT_PLANT:
			if (!strcmp(v, "field"))
				plant = PLANT_FIELD;
			else if (!strcmp(v, "paper"))
				plant = PLANT_PAPER;
			else
				cli_usage_error(&cli, "--plant: '%.32s' is not a plant (field or paper)", v);
			break;
		case OPT_SEED: seed = bench_number("--seed", v); break;
		case OPT_LOG: log_path = v; break;
		case OPT_SET:
			if (n_set == 32)
				cli_usage_error(&cli, "--set: at most 32");
			if (strncmp(v, "sim/", 4))
				cli_usage_error(&cli, "--set: the emulator takes sim/ keys (the rig's truth), "
						      "not '%.64s'", v);
			sets[n_set++] = v;
			break;
		case OPT_DROP: e.drop = bench_number("--drop", v); break;
		case OPT_DUPLICATE: e.duplicate = bench_number("--duplicate", v); break;
		case OPT_CORRUPT: e.corrupt = bench_number("--corrupt", v); break;
		case OPT_DELAY: e.delay = bench_number("--delay", v); break;
		case OPT_DELAY_S: e.delay_s = bench_number("--delay-s", v); break;
		case OPT_FAULT_AT: e.fault_at_s = bench_number("--fault-at", v); break;
		case OPT_STUCK_SENSOR:
			e.stuck_sensor = (int)cli_count("--stuck-sensor", v, 0, CAN_GAPS - 1);
			break;
		case OPT_NOISY_SENSOR:
			e.noisy_sensor = (int)cli_count("--noisy-sensor", v, 0, CAN_GAPS - 1);
			break;
		case OPT_NOISE_FACTOR: e.noise_factor = bench_number("--noise-factor", v); break;
		case OPT_SILENT_SENSOR:
			e.silent_sensor = (int)cli_count("--silent-sensor", v, 0, CAN_GAPS - 1);
			break;
		case OPT_AMP_FAULT:
			if (sscanf(v, "%d:%31s", &e.amp_fault_coil, kind) != 2 || e.amp_fault_coil < 0 ||
			    e.amp_fault_coil >= CAN_COILS)
				cli_usage_error(&cli, "--amp-fault: '%.32s' is not J:KIND, J 0 to %d", v,
						CAN_COILS - 1);
			if (!strcmp(kind, "overtemp"))
				e.amp_fault_kind = CAN_AMP_OVERTEMP;
			else if (!strcmp(kind, "overcurrent"))
				e.amp_fault_kind = CAN_AMP_OVERCURRENT;
			else
				cli_usage_error(&cli, "--amp-fault: '%.32s' is not overtemp or overcurrent",
						kind);
			break;
		case OPT_ERROR_FRAME:
			if ((e.error_frame_class = parse_class(v)) < 0)
				cli_usage_error(&cli, "--error-frame: '%.32s' is not an error frame class", v);
			break;
		default: cli_usage_error(&cli, "no positional arguments ('%s' is one)", v);
		}
	}
	/* the values' ranges, each named */
	const struct {
		bool ok;
		const char *what;
	} ranges[] = {
		{tick_hz >= 500 && tick_hz <= 50000, "--tick-hz: 500 to 50000 Hz"},
		{e.watchdog_s > 0, "--watchdog-s: above 0 s"},
		{duration >= 0, "--duration: 0 s or more"},
		{seed >= 0 && seed <= 2147483647 && seed == floor(seed),
		 "--seed: a whole number, 0 to 2147483647"},
		{max_catchup_s > 0 && max_catchup_s <= 1, "--max-catchup-s: above 0 to 1 s"},
		{e.noise_factor >= 1, "--noise-factor: 1 or more"},
		{e.drop >= 0 && e.drop <= 1, "--drop: 0 to 1"},
		{e.corrupt >= 0 && e.corrupt <= 1, "--corrupt: 0 to 1"},
		{e.delay >= 0 && e.delay <= 1, "--delay: 0 to 1"},
		{e.duplicate >= 0 && e.duplicate <= 1, "--duplicate: 0 to 1"},
	};
	for (size_t k = 0; k < MAGLEV_ARRAY_SIZE(ranges); k++)
		if (!ranges[k].ok)
			cli_usage_error(&cli, "%s", ranges[k].what);

	bench_load(dir, &b);
	bench_set_plant(&b, plant == PLANT_PAPER ? "paper" : "field"); /* with what it needs */
	for (int k = 0; k < n_set; k++)
		bench_set_assignment(&b, sets[k]);
	b.sim.seed = (int)seed;
	if (sim_rate > 0)
		b.sim.rate_hz = sim_rate;
	e.rig = &b.rig;
	e.dt_s = 1.0 / tick_hz;
	const int max_catchup_ticks = (int)fmax(1.0, round(max_catchup_s / e.dt_s));
	e.rng = 0x9E3779B97F4A7C15ull ^ (uint64_t)seed;
	if (plant_open(&e.plant, &b.rig, &b.plant, err, sizeof(err)) ||
	    hw_sim_open(&e.sim, &e.plant, &b.sim, e.dt_s, err, sizeof(err)))
		bench_die("sim", err);
	{ /* it opens resting on its pads */
		double q[AX_COUNT], v[AX_COUNT];
		plant_state(&e.plant, q, v);
		e.z_pads_m = q[AX_Z];
	}
	uint32_t ids[8];
	int n_ids = 0;
	for (int m = 0; m < CANM_COUNT; m++) {
		const struct can_message *msg = &can_messages[m];
		if (msg->sender != CAN_FROM_HOST || !(msg->layouts & (1u << e.layout)))
			continue;
		for (int f = 0; f < msg->n_frames && n_ids < 8; f++)
			ids[n_ids++] = msg->id + (uint32_t)f;
	}
	struct cansock_open_args oa = {iface, e.layout == CAN_LAYOUT_FD, ids, n_ids, 0};
	e.fd = cansock_open(&oa, err, sizeof(err));
	if (e.fd < 0)
		bench_die("maglev_rig_emulator", err);
	can_host_rx_init(&e.rx, e.layout);
	e.status_every = 10;
	for (int j = 0; j < CAN_COILS; j++)
		e.temperature_c[j] = 25.0;
	if (log_path) {
		e.log = fopen(log_path, "w");
		if (!e.log)
			bench_die(log_path, strerror(errno));
		fprintf(e.log, "t_s,mono_s,x_m,y_m,z_m,roll_rad,pitch_rad,yaw_rad,vz_m_s,current_max_a,"
			       "enable,tripped,setpoints,syncs,descent_near_pads_m_s\n");
	}
	signal(SIGINT, on_signal);
	signal(SIGTERM, on_signal);
	printf("emulator: the rig on %s, %s layout, physics at %.0f Hz%s, watchdog %.0f ms\n",
	       iface, can_layout_name(e.layout), tick_hz,
	       e.lockstep_s > 0.0 ? " in lock-step with the server's SYNCs" : "",
	       1e3 * e.watchdog_s);
	fflush(stdout);

	e.t0 = now_s();
	e.lock_t = e.t0;
	double next_tick = e.t0, next_hb = e.t0, next_log = e.t0;
	uint64_t ticks = 0, late = 0;
	while (!g_stop) {
		double t = now_s();
		if (duration > 0 && t - e.t0 >= duration)
			break;
		if (!e.faults_on && t - e.t0 >= e.fault_at_s &&
		    (e.drop > 0 || e.corrupt > 0 || e.delay > 0 || e.duplicate > 0 ||
		     e.stuck_sensor >= 0 || e.noisy_sensor >= 0 || e.silent_sensor >= 0 ||
		     e.amp_fault_coil >= 0 || e.error_frame_class >= 0)) {
			e.faults_on = 1;
			fprintf(stderr, "emulator: t=%.3f s: faults injected\n", t - e.t0);
			if (e.amp_fault_coil >= 0) {
				e.amp_faults[e.amp_fault_coil] |= (uint8_t)e.amp_fault_kind;
				if (e.amp_fault_kind == CAN_AMP_OVERTEMP)
					e.temperature_c[e.amp_fault_coil] = 127.5;
			}
			if (e.error_frame_class >= 0) {
				struct can_raw ef = {0};
				uint32_t cls = 0;
				for (uint32_t bit = 1; bit; bit <<= 1)
					if (cansock_classify_error(bit, NULL) == 1u << e.error_frame_class)
						cls = bit;
				ef.id = cansock_err_flag() | cls;
				ef.len = 8;
				raw_send(&e, &ef);
			}
		}
		take_frames(&e, t);
		flush_delayed(&e, t);
		int n = 0;
		if (e.lockstep_s > 0.0) /* ticks come with the SYNCs; wake for frames */
			next_tick = t + 0.002;
		while (e.lockstep_s <= 0.0 && t >= next_tick && n < max_catchup_ticks) {
			tick(&e, next_tick);
			next_tick += e.dt_s;
			ticks++;
			n++;
			take_frames(&e, now_s()); /* a SYNC is answered between ticks */
		}
		if (e.lockstep_s <= 0.0 && t - next_tick > max_catchup_s) { /* too far behind */
			late += (uint64_t)((t - next_tick) / e.dt_s);
			next_tick = t;
		}
		if (t >= next_hb) {
			struct can_raw hb;
			can_encode_heartbeat(CANM_AMP_HB, e.hb_counter++,
					     (uint8_t)((e.enable && !e.tripped) | (e.tripped << 1)), &hb);
			send_rig(&e, &hb, t);
			next_hb += 0.01;
		}
		if (e.log && t >= next_log) {
			double q[AX_COUNT], v[AX_COUNT], cur[MAGLEV_MAX_COILS], imax = 0;
			plant_state(&e.plant, q, v);
			hw_sim_currents(&e.sim, cur);
			for (int j = 0; j < b.rig.n_coils; j++)
				imax = fmax(imax, fabs(cur[j]));
			fprintf(e.log,
				"%.4f,%.6f,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.6g,%.5f,%d,%d,%llu,%llu,%.6g\n",
				t - e.t0, t, q[0], q[1], q[2], q[3], q[4], q[5], v[2], imax, e.enable,
				e.tripped, (unsigned long long)e.rx.setpoint_complete_count,
				(unsigned long long)e.rx.sync_count, e.descent_near_pads_m_s);
			e.descent_near_pads_m_s = 0.0;
			fflush(e.log);
			next_log += 0.01;
		}
		/* sleep until the next tick or a frame */
		double wait = next_tick - now_s();
		if (wait > 0) {
			struct pollfd p = {e.fd, POLLIN, 0};
			struct timespec ts = {0, (long)(wait * 1e9)};
			ppoll(&p, 1, &ts, NULL);
		}
	}
	double q[AX_COUNT], v[AX_COUNT];
	plant_state(&e.plant, q, v);
	printf("emulator: ran %.2f s, %llu ticks (%llu late), frames rx %llu tx %llu "
	       "(failed %llu), refused %llu, setpoint groups %llu, syncs %llu, watchdog trips "
	       "%llu, injected: dropped %llu duplicated %llu corrupted %llu delayed %llu; "
	       "final z %.6f mm\n",
	       now_s() - e.t0, (unsigned long long)(ticks + e.lock_ticks), (unsigned long long)late,
	       (unsigned long long)e.rx_frames, (unsigned long long)e.tx,
	       (unsigned long long)e.tx_fail,
	       (unsigned long long)(e.rx_frames - e.rx.accepted),
	       (unsigned long long)e.rx.setpoint_complete_count,
	       (unsigned long long)e.rx.sync_count, (unsigned long long)e.trips,
	       (unsigned long long)e.dropped, (unsigned long long)e.duplicated,
	       (unsigned long long)e.corrupted, (unsigned long long)e.delayed_n, 1e3 * q[2]);
	printf("emulator-json: {\"ticks\": %llu, \"late\": %llu, \"frames_rx\": %llu, "
	       "\"frames_tx\": %llu, \"refused\": %llu, \"setpoint_groups\": %llu, "
	       "\"syncs\": %llu, \"watchdog_trips\": %llu, \"first_trip_mono_s\": %.6f, "
	       "\"last_setpoint_at_trip_mono_s\": %.6f, \"watchdog_s\": %g, \"dropped\": %llu, "
	       "\"duplicated\": %llu, \"corrupted\": %llu, \"delayed\": %llu, "
	       "\"final_pose\": [%.9g, %.9g, %.9g, %.9g, %.9g, %.9g], \"final_vz\": %.6g, "
	       "\"finite\": %s}\n",
	       (unsigned long long)(ticks + e.lock_ticks), (unsigned long long)late,
	       (unsigned long long)e.rx_frames, (unsigned long long)e.tx,
	       (unsigned long long)(e.rx_frames - e.rx.accepted),
	       (unsigned long long)e.rx.setpoint_complete_count,
	       (unsigned long long)e.rx.sync_count, (unsigned long long)e.trips, e.first_trip_s,
	       e.last_setpoint_at_trip_s, e.watchdog_s, (unsigned long long)e.dropped,
	       (unsigned long long)e.duplicated, (unsigned long long)e.corrupted,
	       (unsigned long long)e.delayed_n, fin(q[0]), fin(q[1]), fin(q[2]), fin(q[3]), fin(q[4]),
	       fin(q[5]), fin(v[2]), isfinite(q[2]) && isfinite(v[2]) ? "true" : "false");
	fflush(stdout);
	if (e.log)
		fclose(e.log);
	cansock_close(e.fd);
	hw_close(&e.sim.hw);
	plant_close(&e.plant);
	return 0;
}

/* maglev_rig_emulator.c - plays the rig on a CAN interface: the simulated physics of
 * the platform (the field plant of hw_sim, in real time), its 14 coil amplifiers and 8 gap
 * sensors, speaking the protocol of can_proto.h exactly as the rig does, so the server's
 * socketcan backend can be run and tested without the rig (launch/hil.launch; the tests
 * in test/vm/).
 *
 *   maglev_rig_emulator [options]
 *     --dir DIR            the package (urdf/, config/); default: the source tree
 *     --interface IF       CAN interface (vcan0)      --layout fd|classic (fd)
 *     --duration S         stop after S s (0: at SIGINT/SIGTERM)
 *     --tick-hz HZ         physics ticks per second (5000)
 *     --sim-rate-hz HZ     RK4 substeps per second (sim/rate_hz, 10000)
 *     --watchdog-s S       setpoints older than this switch the amplifiers off (0.020)
 *     --max-catchup-s S    physics run at once after the emulator itself was late (0.010);
 *                          time beyond it is dropped (counted as late ticks): a machine
 *                          that stalls every process at once, such as an emulated guest,
 *                          pauses the rig with the server instead of letting it fall
 *     --lockstep-s P       lock-step: no physics on the clock; each SYNC first advances
 *                          it by P s (the server's exchange period), then is answered.
 *                          The CAN path is the same; the rig's time is the server's, so a
 *                          machine that stalls the server alone (an emulated guest) does
 *                          not let the rig run on stale currents. Setpoint age for the
 *                          watchdog is counted in that time too, so a server that stops
 *                          stops the rig: the watchdog is tested in real time (default 0)
 *     --plant field|paper  (field)          --seed N
 *     --log FILE           CSV at 100 Hz: the platform's true pose, currents, state, and
 *                          the fastest descent within 50 um of the pads since the row before
 *   fault injection (rates are fractions of the rig's outgoing frames):
 *     --drop P  --duplicate P  --corrupt P  --delay P [--delay-s S (0.002)]
 *     --fault-at T         when the faults below start (s after the start; 0)
 *     --stuck-sensor K     sensor K's reading freezes (still marked valid)
 *     --noisy-sensor K     sensor K's noise x --noise-factor (10)
 *     --silent-sensor K    sensor K stops answering (marked invalid)
 *     --amp-fault J:overtemp|overcurrent   coil J's amplifier reports it (over-current:
 *                          that amplifier also switches off)
 *     --error-frame busoff|restarted|txtimeout|lostarb|prot|trx   sent once at --fault-at
 *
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
	struct hw_sim sim;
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
	hw_sim_truth(&e->sim, q, v);
	if (q[AX_Z] <= e->z_pads_m + 50e-6 && -v[AX_Z] > e->descent_near_pads_m_s)
		e->descent_near_pads_m_s = -v[AX_Z];
}

static int parse_class(const char *s)
{
	const char *names[] = {"txtimeout", "lostarb", "crtl", "prot", "trx",
			       "ack", "busoff", "buserror", "restarted"};
	for (int c = 0; c < CANSOCK_ERR_CLASSES; c++)
		if (!strcmp(s, names[c]))
			return c;
	return -1;
}

/* JSON has no NaN: a non-finite value (a platform thrown off its pads) is reported as 1e300 */
static double fin(double x)
{
	return isfinite(x) ? x : 1e300;
}

static void usage(void)
{
	fprintf(stderr, "usage: maglev_rig_emulator [--interface IF] [--layout fd|classic] "
			"[--duration S] [--log FILE] ... (see the source's header)\n");
	exit(2);
}

int main(int argc, char **argv)
{
	static struct emu e;
	static struct bench_config b;
	const char *dir = MAGLEV_SOURCE_DIR, *iface = "vcan0", *log_path = NULL;
	double duration = 0, tick_hz = 5000, seed = 1, sim_rate = 0, max_catchup_s = 0.010;
	int plant = SIM_PLANT_FIELD;
	char err[512];

	e.layout = CAN_LAYOUT_FD;
	e.watchdog_s = 0.020;
	e.delay_s = 0.002;
	e.noise_factor = 10;
	e.stuck_sensor = e.noisy_sensor = e.silent_sensor = e.amp_fault_coil = -1;
	e.error_frame_class = -1;
	for (int i = 1; i < argc; i++) {
		const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
		if (strstr(a, ":=")) /* roslaunch's __name:= and __log:=, remappings */
			continue;
#define OPT(name) (!strcmp(a, name) && v && (i++, 1))
		if (OPT("--dir")) dir = v;
		else if (OPT("--interface")) iface = v;
		else if (OPT("--layout")) {
			if (!strcmp(v, "fd")) e.layout = CAN_LAYOUT_FD;
			else if (!strcmp(v, "classic")) e.layout = CAN_LAYOUT_CLASSIC;
			else usage();
		} else if (OPT("--duration")) duration = bench_number("--duration", v);
		else if (OPT("--tick-hz")) tick_hz = bench_number("--tick-hz", v);
		else if (OPT("--sim-rate-hz")) sim_rate = bench_number("--sim-rate-hz", v);
		else if (OPT("--watchdog-s")) e.watchdog_s = bench_number("--watchdog-s", v);
		else if (OPT("--max-catchup-s")) max_catchup_s = bench_number("--max-catchup-s", v);
		else if (OPT("--lockstep-s")) e.lockstep_s = bench_number("--lockstep-s", v);
		else if (OPT("--plant")) {
			if (!strcmp(v, "field")) plant = SIM_PLANT_FIELD;
			else if (!strcmp(v, "paper")) plant = SIM_PLANT_PAPER;
			else usage();
		} else if (OPT("--seed")) seed = bench_number("--seed", v);
		else if (OPT("--log")) log_path = v;
		else if (OPT("--drop")) e.drop = bench_number("--drop", v);
		else if (OPT("--duplicate")) e.duplicate = bench_number("--duplicate", v);
		else if (OPT("--corrupt")) e.corrupt = bench_number("--corrupt", v);
		else if (OPT("--delay")) e.delay = bench_number("--delay", v);
		else if (OPT("--delay-s")) e.delay_s = bench_number("--delay-s", v);
		else if (OPT("--fault-at")) e.fault_at_s = bench_number("--fault-at", v);
		else if (OPT("--stuck-sensor")) e.stuck_sensor = (int)bench_number("--stuck-sensor", v);
		else if (OPT("--noisy-sensor")) e.noisy_sensor = (int)bench_number("--noisy-sensor", v);
		else if (OPT("--noise-factor")) e.noise_factor = bench_number("--noise-factor", v);
		else if (OPT("--silent-sensor")) e.silent_sensor = (int)bench_number("--silent-sensor", v);
		else if (OPT("--amp-fault")) {
			char kind[32] = "";
			if (sscanf(v, "%d:%31s", &e.amp_fault_coil, kind) != 2) usage();
			if (!strcmp(kind, "overtemp")) e.amp_fault_kind = CAN_AMP_OVERTEMP;
			else if (!strcmp(kind, "overcurrent")) e.amp_fault_kind = CAN_AMP_OVERCURRENT;
			else usage();
		} else if (OPT("--error-frame")) {
			if ((e.error_frame_class = parse_class(v)) < 0) usage();
		} else usage();
#undef OPT
	}
	if (!(tick_hz >= 500 && tick_hz <= 50000) || !(e.watchdog_s > 0) || duration < 0 ||
	    !(max_catchup_s > 0 && max_catchup_s <= 1) ||
	    e.stuck_sensor >= CAN_GAPS || e.noisy_sensor >= CAN_GAPS ||
	    e.silent_sensor >= CAN_GAPS || e.amp_fault_coil >= CAN_COILS || !(e.noise_factor >= 1) ||
	    !(e.drop >= 0 && e.drop <= 1) || !(e.corrupt >= 0 && e.corrupt <= 1) ||
	    !(e.delay >= 0 && e.delay <= 1) || !(e.duplicate >= 0 && e.duplicate <= 1))
		usage();

	bench_load(dir, &b);
	b.sim.plant = plant;
	b.sim.seed = seed;
	if (sim_rate > 0)
		b.sim.rate_hz = sim_rate;
	e.rig = &b.rig;
	e.dt_s = 1.0 / tick_hz;
	const int max_catchup_ticks = (int)fmax(1.0, round(max_catchup_s / e.dt_s));
	e.rng = 0x9E3779B97F4A7C15ull ^ (uint64_t)seed;
	if (hw_sim_open(&e.sim, &b.rig, &b.sim, e.dt_s, err, sizeof(err)))
		bench_die("sim", err);
	{ /* it opens resting on its pads */
		double q[AX_COUNT], v[AX_COUNT];
		hw_sim_truth(&e.sim, q, v);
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
		fprintf(e.log, "t_s,mono_s,x_m,y_m,z_m,phi_rad,theta_rad,psi_rad,vz_m_s,current_max_a,"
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
			hw_sim_truth(&e.sim, q, v);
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
	hw_sim_truth(&e.sim, q, v);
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
	return 0;
}

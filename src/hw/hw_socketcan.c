/* hw_socketcan.c - the rig's backend over SocketCAN (see hw_socketcan.h). */
#define _POSIX_C_SOURCE 200809L /* nanosleep, clock_gettime */
#include "maglev/hw_socketcan.h"
#include "maglev/mbox.h"

#include <errno.h>
#include <math.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

struct hw_socketcan {
	struct hw hw;
	struct hw_socketcan_config cfg;
	struct cansock_open_args open_args;
	uint32_t rx_ids[32];
	int layout;
	int fd;
	_Atomic int pending_fd, retired_fd;  /* hw_socketcan_recover() <-> the cycle */
	double period_s, t_s;
	uint64_t cycle;
	struct can_rx rx;
	uint8_t sync_counter, hb_counter;
	double next_hb_s;
	uint64_t last_gap_count, last_hb_count;
	double last_hb_s;
	int exchanges_without_gaps, tx_fail_run;
	bool have_status;
	uint64_t seq;
	struct hw_sample last;
	double setpoint_a[MAGLEV_MAX_COILS];
	struct hw_socketcan_stats st;
	struct mbox stats_box;
};

#define CAN(key, field, def, min, max, unit) \
	PARAM_ENTRY("can/" key, struct hw_socketcan_config, field, def, min, max, unit)
static const char *const layout_names[] = {"classic", "fd", NULL}; /* enum can_layout */
static const struct param_desc can_desc[] = {
	PARAM_ENUM_ENTRY("can/layout", struct hw_socketcan_config, layout, CAN_LAYOUT_FD,
			 layout_names, "a layout"),
	CAN("nominal_bitrate_bps", nominal_bitrate_bps, 1e6, 1e4, 1e6, "bit/s"),
	CAN("data_bitrate_bps", data_bitrate_bps, 5e6, 1e5, 1.2e7, "bit/s"),
	CAN("exchange_divider", exchange_divider, 1, 1, 100, "cycles"),
	CAN("max_bus_load", max_bus_load, 0.70, 0.05, 1.0, ""),
	CAN("sensor_timeout_exchanges", sensor_timeout_exchanges, 20, 1, 1000, "exchanges"),
	CAN("amp_timeout_s", amp_timeout_s, 0.05, 0.015, 5.0, "s"),
	CAN("startup_timeout_s", startup_timeout_s, 2.0, 0.05, 60.0, "s"),
	CAN("status_every", status_every, 10, 1, 1000, "exchanges"),
};
const struct param_table hw_socketcan_param_table = {"can", can_desc, MAGLEV_ARRAY_SIZE(can_desc)};

int hw_socketcan_load_config(struct hw_socketcan_config *cfg, const struct param_source *src,
			     char *err, size_t errlen)
{
	int rc;

	memset(cfg, 0, sizeof(*cfg));
	rc = params_load(&hw_socketcan_param_table, cfg, src, err, errlen);
	if (rc)
		return rc;
	memcpy(cfg->interface, "vcan0", sizeof("vcan0"));
	if (src->get_str) {
		char name[64] = "";
		rc = src->get_str(src->ctx, "can/interface", name, sizeof(name));
		if (rc == 0) {
			if (!name[0] || strlen(name) >= sizeof(cfg->interface)) {
				snprintf(err, errlen, "can/interface: '%s' is not an interface name",
					 name);
				return MAGLEV_EINVAL;
			}
			memcpy(cfg->interface, name, strlen(name) + 1); /* fits: checked above */
		} else if (rc != MAGLEV_ENOENT) {
			snprintf(err, errlen, "can/interface: must be a string");
			return MAGLEV_EINVAL;
		}
	}
	return 0;
}

static double mono_s(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static struct hw_socketcan *of(struct hw *hw)
{
	return maglev_container_of(hw, struct hw_socketcan, hw);
}

/* A send in the cycle; failures are counted, and a run of them is a bus fault. RT. */
static void send_frame(struct hw_socketcan *b, const struct can_raw *f)
{
	int rc = cansock_send(b->fd, f);

	if (rc == 0) {
		b->st.frames_tx++;
		b->tx_fail_run = 0;
		return;
	}
	b->st.tx_dropped++;
	if (rc == -ENETDOWN || rc == -ENXIO || rc == -ENODEV)
		b->st.faults |= HW_FAULT_LINK;
	else if (++b->tx_fail_run >= 50)
		b->st.faults |= HW_FAULT_BUS; /* nothing gets out: bus-off or no ACK */
}

/* Drain the socket: decode rig frames, classify error frames. RT. */
static void drain(struct hw_socketcan *b)
{
	struct can_raw f;
	const uint32_t errflag = cansock_err_flag();

	for (int k = 0; k < 512; k++) { /* bounded: a flood cannot hold the cycle */
		int rc = cansock_recv(b->fd, &f);
		if (rc == 0)
			return;
		if (rc < 0) {
			if (rc == -ENETDOWN || rc == -ENXIO || rc == -ENODEV)
				b->st.faults |= HW_FAULT_LINK;
			return;
		}
		b->st.frames_rx++;
		if (f.id & errflag) {
			int fatal = 0;
			uint32_t cls = cansock_classify_error(f.id, &fatal);
			for (int c = 0; c < CANSOCK_ERR_CLASSES; c++)
				if (cls & (1u << c))
					b->st.error_frames[c]++;
			if (fatal)
				b->st.faults |= HW_FAULT_BUS;
			continue;
		}
		can_decode_rx(&f, &b->rx);
	}
}

/* Take a re-opened socket from hw_socketcan_recover(), clear the latched faults. RT. */
static void take_recovery(struct hw_socketcan *b)
{
	int nfd = atomic_exchange(&b->pending_fd, -1);

	if (nfd < 0)
		return;
	atomic_store(&b->retired_fd, b->fd);
	b->fd = nfd;
	int layout = b->rx.layout;
	uint64_t groups = b->rx.gap_complete_count, hbs = b->rx.amp_hb_count;
	can_rx_init(&b->rx, layout);
	b->rx.sync_counter = b->sync_counter;
	b->rx.gap_complete_count = groups;
	b->rx.amp_hb_count = hbs;
	b->last_gap_count = groups;
	b->last_hb_count = hbs;
	b->last_hb_s = b->t_s;
	b->exchanges_without_gaps = 0;
	b->tx_fail_run = 0;
	b->st.faults = 0;
	b->st.recoveries++;
}

/* RT: every cycle. */
static int sc_read(struct hw *hw, struct hw_sample *out)
{
	struct hw_socketcan *b = of(hw);
	const bool exchange = b->cycle % (uint64_t)b->cfg.exchange_divider == 0;

	take_recovery(b);
	drain(b);
	if (b->rx.gap_complete_count != b->last_gap_count) {
		b->last_gap_count = b->rx.gap_complete_count;
		b->exchanges_without_gaps = 0;
		b->st.gap_groups++;
		b->last.seq = ++b->seq;
		b->last.t_s = b->t_s;
		memcpy(b->last.gap_m, b->rx.gap_complete_m, sizeof(b->last.gap_m));
		b->last.gap_valid_mask = b->rx.gap_complete_valid_mask;
		/* (the last SYNC sent is b->sync_counter; the group answers its own) */
		b->last.late_exchanges = (uint8_t)(b->sync_counter - b->rx.gap_complete_counter);
	} else if (exchange && b->cycle > 0) {
		b->st.gap_missed++;
		b->exchanges_without_gaps++;
	}
	/* Too long without readings: a latched fault (the controller lands), and the old
	 * readings are invalid for as long as no new group comes, so no stale pose is passed
	 * off as fresh; when groups come again the landing uses them. */
	if (b->exchanges_without_gaps >= b->cfg.sensor_timeout_exchanges) {
		b->st.faults |= HW_FAULT_SENSOR_TIMEOUT;
		b->last.gap_valid_mask = 0;
	}
	if (b->rx.amp_hb_count != b->last_hb_count) {
		b->last_hb_count = b->rx.amp_hb_count;
		b->last_hb_s = b->t_s;
	} else if (b->t_s - b->last_hb_s > b->cfg.amp_timeout_s) {
		b->st.faults |= HW_FAULT_AMP_TIMEOUT;
	}
	for (int j = 0; j < b->hw.n_coils; j++) {
		if (b->rx.amp_faults[j])
			b->st.faults |= HW_FAULT_AMP;
		b->st.amp_faults[j] = b->rx.amp_faults[j];
		b->st.temperature_c[j] = b->rx.temperature_c[j];
	}
	for (int k = 0; k < CAN_E_COUNT; k++)
		b->st.rejected[k] = b->rx.rejected[k];
	/* measured currents once the amplifiers have reported, the setpoints until then */
	if (b->rx.accepted && !b->have_status)
		for (int j = 0; j < b->hw.n_coils; j++)
			b->have_status |= b->rx.current_meas_a[j] != 0.0;
	for (int j = 0; j < b->hw.n_coils; j++)
		b->last.current_a[j] = b->have_status ? b->rx.current_meas_a[j] : b->setpoint_a[j];
	b->last.faults = b->st.faults;
	*out = b->last;
	mbox_write(&b->stats_box, &b->st);
	return 0;
}

/* RT: every cycle. The setpoints (already clamped by hw_write) go out with the exchange's
 * SYNC; the heartbeat at 100 Hz. */
static int sc_write(struct hw *hw, const struct hw_command *cmd)
{
	struct hw_socketcan *b = of(hw);
	struct can_raw f[CAN_MAX_FRAMES];

	for (int j = 0; j < b->hw.n_coils; j++)
		b->setpoint_a[j] = cmd->enable ? cmd->current_a[j] : 0.0;
	if (b->cycle % (uint64_t)b->cfg.exchange_divider == 0) {
		b->sync_counter++;
		b->rx.sync_counter = b->sync_counter;
		can_encode_sync(b->sync_counter, &f[0]);
		send_frame(b, &f[0]);
		int n = can_encode_setpoints(b->layout, b->setpoint_a, b->hw.n_coils,
					     b->sync_counter, cmd->enable, f);
		for (int k = 0; k < n; k++)
			send_frame(b, &f[k]);
		b->st.exchanges++;
	}
	if (b->t_s >= b->next_hb_s) {
		can_encode_heartbeat(CANM_HOST_HB, b->hb_counter++, cmd->enable ? 1 : 0, &f[0]);
		send_frame(b, &f[0]);
		b->next_hb_s += 0.01;
	}
	b->cycle++;
	b->t_s = (double)b->cycle * b->period_s;
	return 0;
}

/* RT: zero currents, amplifiers disabled (best effort: the bus may be gone). */
static void sc_safe_stop(struct hw *hw)
{
	struct hw_socketcan *b = of(hw);
	struct can_raw f[CAN_MAX_FRAMES];
	const double zero[MAGLEV_MAX_COILS] = {0};

	memset(b->setpoint_a, 0, sizeof(b->setpoint_a));
	b->sync_counter++;
	int n = can_encode_setpoints(b->layout, zero, b->hw.n_coils, b->sync_counter, 0, f);
	for (int k = 0; k < n; k++)
		send_frame(b, &f[k]);
}

static void sc_close(struct hw *hw)
{
	struct hw_socketcan *b = of(hw);

	if (b->fd >= 0) {
		sc_safe_stop(hw);
		cansock_close(b->fd);
		b->fd = -1;
	}
	int p = atomic_exchange(&b->pending_fd, -1);
	cansock_close(p);
	int r = atomic_exchange(&b->retired_fd, -1);
	cansock_close(r);
}

static const struct hw_ops socketcan_ops = {"socketcan", sc_read, sc_write, sc_safe_stop,
					    sc_close};

static int open_socket(struct hw_socketcan *b, char *err, size_t errlen)
{
	return cansock_open(&b->open_args, err, errlen);
}

static int open_backend(struct hw_socketcan *b, const struct hw_socketcan_config *cfg,
			int n_coils, const double limit_a[], double loop_period_s, char *err,
			size_t errlen)
{
	memset(b, 0, sizeof(*b));
	b->fd = -1;
	atomic_init(&b->pending_fd, -1);
	atomic_init(&b->retired_fd, -1);
	if (n_coils > CAN_COILS) {
		snprintf(err, errlen, "the CAN protocol carries %d coils, the rig has %d", CAN_COILS,
			 n_coils);
		return MAGLEV_EINVAL;
	}
	for (int j = 0; j < n_coils; j++) {
		const struct can_signal *s = &can_messages[CANM_SETPOINT].signals[0];
		if (limit_a[j] > s->max || -limit_a[j] < s->min) {
			snprintf(err, errlen,
				 "coil %d's limit %g A does not fit the protocol's setpoints (%g A)", j,
				 limit_a[j], s->max);
			return MAGLEV_ERANGE;
		}
	}
	b->cfg = *cfg;
	b->layout = cfg->layout;
	b->period_s = loop_period_s;
	const double exchange_hz = 1.0 / (loop_period_s * cfg->exchange_divider);
	b->st.bus_load = can_bus_load(b->layout, exchange_hz, cfg->nominal_bitrate_bps,
				      cfg->data_bitrate_bps);
	if (b->st.bus_load > cfg->max_bus_load) {
		snprintf(err, errlen,
			 "the %s layout at %.0f exchanges/s takes %.0f %% of a %.0f/%.0f kbit/s "
			 "bus (can/max_bus_load %.0f %%): raise can/exchange_divider, lower "
			 "loop/rate_hz or use can/layout: fd",
			 can_layout_name(b->layout), exchange_hz, 100 * b->st.bus_load,
			 cfg->nominal_bitrate_bps / 1e3, cfg->data_bitrate_bps / 1e3,
			 100 * cfg->max_bus_load);
		return MAGLEV_ERANGE;
	}
	int n = 0;
	for (int m = 0; m < CANM_COUNT; m++) {
		const struct can_message *msg = &can_messages[m];
		if (msg->sender != CAN_FROM_RIG || !(msg->layouts & (1u << b->layout)))
			continue;
		for (int f = 0; f < msg->n_frames && n < (int)MAGLEV_ARRAY_SIZE(b->rx_ids); f++)
			b->rx_ids[n++] = msg->id + (uint32_t)f;
	}
	b->open_args.interface = b->cfg.interface;
	b->open_args.fd_frames = b->layout == CAN_LAYOUT_FD;
	b->open_args.rx_ids = b->rx_ids;
	b->open_args.n_rx_ids = n;
	b->open_args.error_frames = 1;
	int fd = open_socket(b, err, errlen);
	if (fd < 0)
		return fd;
	b->fd = fd;
	hw_init(&b->hw, &socketcan_ops, n_coils, limit_a);
	can_rx_init(&b->rx, b->layout);
	mbox_init(&b->stats_box, sizeof(b->st));
	b->last.n_sensors = CAN_GAPS;
	b->last.n_coils = n_coils;

	/* The rig must answer before anything goes on: amplifiers off, one SYNC, and wait
	 * for an amplifier heartbeat and a GAP group. */
	struct can_raw f[CAN_MAX_FRAMES];
	const double zero[MAGLEV_MAX_COILS] = {0};
	double t0 = mono_s(), next_sync = t0;
	while (mono_s() - t0 < cfg->startup_timeout_s &&
	       (b->rx.amp_hb_count == 0 || b->rx.gap_complete_count == 0)) {
		if (mono_s() >= next_sync) {
			b->sync_counter++;
			b->rx.sync_counter = b->sync_counter;
			can_encode_sync(b->sync_counter, &f[0]);
			send_frame(b, &f[0]);
			int k = can_encode_setpoints(b->layout, zero, n_coils, b->sync_counter, 0, f);
			for (int i = 0; i < k; i++)
				send_frame(b, &f[i]);
			next_sync += 0.02;
		}
		drain(b);
		struct timespec ts = {0, 1000000};
		nanosleep(&ts, NULL);
	}
	if (b->rx.amp_hb_count == 0 || b->rx.gap_complete_count == 0) {
		snprintf(err, errlen,
			 "no rig answers on %s in %.1f s (%s; %llu frames received, %llu "
			 "refused): is the rig powered and on this bus, with the %s layout?",
			 cfg->interface, cfg->startup_timeout_s,
			 b->rx.amp_hb_count == 0 ? "no amplifier heartbeat" : "no gap readings",
			 (unsigned long long)b->st.frames_rx,
			 (unsigned long long)(b->st.frames_rx - b->rx.accepted),
			 can_layout_name(b->layout));
		cansock_close(b->fd);
		b->fd = -1;
		return MAGLEV_EIO;
	}
	b->last_gap_count = b->rx.gap_complete_count;
	b->last_hb_count = b->rx.amp_hb_count;
	memcpy(b->last.gap_m, b->rx.gap_complete_m, sizeof(b->last.gap_m));
	b->last.gap_valid_mask = b->rx.gap_complete_valid_mask;
	b->last.seq = ++b->seq;
	b->st.faults = 0;
	b->tx_fail_run = 0;
	return 0;
}

int hw_socketcan_open(struct hw_socketcan **out, const struct hw_socketcan_config *cfg,
		      int n_coils, const double limit_a[], double loop_period_s, char *err,
		      size_t errlen)
{
	struct hw_socketcan *b = calloc(1, sizeof(*b));

	*out = NULL;
	if (!b) {
		snprintf(err, errlen, "socketcan backend: out of memory");
		return MAGLEV_ESYS;
	}
	int rc = open_backend(b, cfg, n_coils, limit_a, loop_period_s, err, errlen);
	if (rc) {
		free(b);
		return rc;
	}
	*out = b;
	return 0;
}

struct hw *hw_socketcan_hw(struct hw_socketcan *b)
{
	return &b->hw;
}

double hw_socketcan_bus_load(const struct hw_socketcan *b)
{
	return b->st.bus_load;
}

void hw_socketcan_destroy(struct hw_socketcan *b)
{
	if (!b)
		return;
	hw_close(&b->hw);
	free(b);
}

int hw_socketcan_recover(struct hw_socketcan *b, double timeout_s, char *err, size_t errlen)
{
	int fd = open_socket(b, err, errlen);

	if (fd < 0)
		return fd;
	int old = atomic_exchange(&b->pending_fd, fd);
	cansock_close(old); /* an earlier recovery the loop never took */
	double t0 = mono_s();
	for (;;) {
		int r = atomic_exchange(&b->retired_fd, -1);
		if (r >= 0) {
			cansock_close(r);
			return 0;
		}
		if (mono_s() - t0 > timeout_s) {
			snprintf(err, errlen, "the loop did not take the re-opened socket in %.1f s",
				 timeout_s);
			return MAGLEV_EBUSY;
		}
		struct timespec ts = {0, 2000000};
		nanosleep(&ts, NULL);
	}
}

bool hw_socketcan_stats(struct hw_socketcan *b, struct hw_socketcan_stats *out)
{
	return mbox_try_read(&b->stats_box, out);
}

/* test_socketcan.c - the CAN path on a real kernel CAN stack (vcan): the codec through
 * real sockets and kernel filters, CAN FD frames, the start-up checks, and the socketcan
 * backend against a small rig played by a thread of this test (timeouts, error frames,
 * amplifier faults, malformed frames, recovery). Needs root (it creates vcan interfaces)
 * and vcan0 up with the CAN FD MTU; ./maglev test runs it in a qemu guest
 * (tools/can-vm.sh), a Linux with vcan runs it directly. CTest label: vcan.
 */
#define _GNU_SOURCE
#include <errno.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "maglev/cansock.h"
#include "maglev/hw_socketcan.h"
#include "testlib.h"

static void sleep_ms(double ms)
{
	struct timespec ts = {(time_t)(ms / 1000), (long)(((long)(ms * 1e6)) % 1000000000L)};
	nanosleep(&ts, NULL);
}

static int open_on(const char *ifname, int fd_frames, const uint32_t *ids, int n, char *err,
		   size_t errlen)
{
	struct cansock_open_args a = {ifname, fd_frames, ids, n, 1};
	return cansock_open(&a, err, errlen);
}

/* every id of one side of a layout */
static int ids_of(int layout, int sender, uint32_t *ids)
{
	int n = 0;
	for (int m = 0; m < CANM_COUNT; m++) {
		const struct can_message *msg = &can_messages[m];
		if (msg->sender == sender && (msg->layouts & (1u << layout)))
			for (int f = 0; f < msg->n_frames; f++)
				ids[n++] = msg->id + (uint32_t)f;
	}
	return n;
}

/* receive within timeout_ms; 1 when a frame came */
static int recv_wait(int fd, struct can_raw *f, double timeout_ms)
{
	for (double t = 0; t < timeout_ms; t += 0.2) {
		int rc = cansock_recv(fd, f);
		if (rc != 0)
			return rc;
		sleep_ms(0.2);
	}
	return 0;
}

/* the backend's default configuration (the parameter table's defaults) and 2 A limits */
static void default_config(struct hw_socketcan_config *cfg, double lim[CAN_COILS])
{
	char err[256];
	struct params_store st;
	params_store_init(&st);
	struct param_source src = params_store_source(&st);
	for (int j = 0; j < CAN_COILS; j++)
		lim[j] = 2.0;
	CHECK(hw_socketcan_load_config(cfg, &src, err, sizeof(err)) == 0);
}

TEST(codec_round_trips_through_real_sockets_in_both_layouts)
{
	char err[256];
	for (int layout = CAN_LAYOUT_CLASSIC; layout <= CAN_LAYOUT_FD; layout++) {
		uint32_t host_ids[32], rig_ids[32];
		int nh = ids_of(layout, CAN_FROM_RIG, host_ids); /* what the host receives */
		int nr = ids_of(layout, CAN_FROM_HOST, rig_ids);
		int host = open_on("vcan0", 1, host_ids, nh, err, sizeof(err));
		int rig = open_on("vcan0", 1, rig_ids, nr, err, sizeof(err));
		CHECK(host >= 0 && rig >= 0);
		struct can_raw f[CAN_MAX_FRAMES], got;
		struct can_host_rx hrx;
		struct can_rx rx;
		double cur[CAN_COILS], gap[CAN_GAPS];
		int msg;
		can_host_rx_init(&hrx, layout);
		can_rx_init(&rx, layout);
		for (int j = 0; j < CAN_COILS; j++)
			cur[j] = 0.137 * j - 0.9;
		/* host -> rig: SYNC and setpoints */
		can_encode_sync(9, &f[0]);
		CHECK(cansock_send(host, &f[0]) == 0);
		int n = can_encode_setpoints(layout, cur, CAN_COILS, 9, 1, f);
		for (int k = 0; k < n; k++)
			CHECK(cansock_send(host, &f[k]) == 0);
		for (int k = 0; k < n + 1; k++) {
			CHECK(recv_wait(rig, &got, 500) == 1);
			CHECK(got.fd == (k > 0 && layout == CAN_LAYOUT_FD));
			CHECK(can_decode_host(&got, &hrx, &msg) == CAN_OK);
		}
		CHECK(hrx.sync_counter == 9 && hrx.setpoint_complete_count == 1);
		for (int j = 0; j < CAN_COILS; j++)
			CHECK_NEAR(hrx.setpoint_complete_a[j], cur[j], 0.5e-3 + 1e-12);
		/* rig -> host: gaps */
		for (int k = 0; k < CAN_GAPS; k++)
			gap[k] = 0.0015 + 1e-7 * k;
		rx.sync_counter = 9;
		n = can_encode_gaps(layout, gap, 0xFF, 9, f);
		for (int k = 0; k < n; k++)
			CHECK(cansock_send(rig, &f[k]) == 0);
		for (int k = 0; k < n; k++) {
			CHECK(recv_wait(host, &got, 500) == 1);
			CHECK(can_decode_rx(&got, &rx) == CAN_OK);
		}
		CHECK(rx.gap_complete_count == 1);
		for (int k = 0; k < CAN_GAPS; k++)
			CHECK_NEAR(rx.gap_complete_m[k], gap[k], 0.5e-9 + 1e-15);
		/* nothing else arrived: neither side hears its own frames */
		CHECK(cansock_recv(host, &got) == 0 && cansock_recv(rig, &got) == 0);
		cansock_close(host);
		cansock_close(rig);
	}
}

TEST(kernel_filters_pass_only_the_rigs_ids)
{
	char err[256];
	uint32_t ids[32];
	int n = ids_of(CAN_LAYOUT_FD, CAN_FROM_RIG, ids);
	int host = open_on("vcan0", 1, ids, n, err, sizeof(err));
	int other = open_on("vcan0", 1, NULL, 0, err, sizeof(err));
	CHECK(host >= 0 && other >= 0);
	struct can_raw f = {0}, got;
	const uint32_t foreign[] = {0x555, 0x100, 0x110, 0x010, 0x700, 0x191,
				    0x190 | 0x80000000u /* extended id 0x190 */};
	for (size_t k = 0; k < MAGLEV_ARRAY_SIZE(foreign); k++) {
		f.id = foreign[k];
		f.len = 8;
		CHECK(cansock_send(other, &f) == 0);
	}
	f.id = 0x701; /* the amplifiers' heartbeat: passes */
	f.len = 2;
	CHECK(cansock_send(other, &f) == 0);
	CHECK(recv_wait(host, &got, 500) == 1);
	CHECK(got.id == 0x701 && got.len == 2 && !got.fd);
	CHECK(recv_wait(host, &got, 50) == 0); /* and nothing else */
	cansock_close(host);
	cansock_close(other);
}

/* Start-up refuses a bad interface with a clear reason, and sends nothing. */
TEST(start_up_checks_name_the_problem_and_send_nothing)
{
	char err[256];
	CHECK(system("ip link add dev vcan7 type vcan && ip link set vcan7 mtu 16 && "
		     "ip link set vcan7 up && ip link add dev vcan8 type vcan") == 0);
	int mon = open_on("vcan0", 1, NULL, 0, err, sizeof(err));
	CHECK(mon >= 0);
	struct {
		const char *ifname;
		int fd;
		const char *says;
	} bad[] = {
		{"nosuchcan", 1, "no such interface"},
		{"vcan8", 1, "is down"},
		{"vcan7", 1, "has no CAN FD"},
		{"lo", 0, "not a CAN interface"},
		{"averyveryverylongname0", 0, "longer than"},
		{"", 0, "empty"},
	};
	for (size_t k = 0; k < MAGLEV_ARRAY_SIZE(bad); k++) {
		err[0] = 0;
		int fd = open_on(bad[k].ifname, bad[k].fd, NULL, 0, err, sizeof(err));
		printf("  %s: %s\n", bad[k].ifname, err);
		CHECK(fd < 0 && strstr(err, bad[k].says));
	}
	/* the backend refuses them the same way, and a configuration the bus cannot carry */
	struct hw_socketcan *b = NULL;
	struct hw_socketcan_config cfg;
	double lim[CAN_COILS];
	default_config(&cfg, lim);
	snprintf(cfg.interface, sizeof(cfg.interface), "vcan7");
	CHECK(hw_socketcan_open(&b, &cfg, CAN_COILS, lim, 1.0 / 2000, err, sizeof(err)) < 0);
	CHECK(strstr(err, "has no CAN FD") != NULL);
	snprintf(cfg.interface, sizeof(cfg.interface), "vcan0");
	cfg.layout = CAN_LAYOUT_CLASSIC;
	CHECK(hw_socketcan_open(&b, &cfg, CAN_COILS, lim, 1.0 / 2000, err, sizeof(err)) ==
	      MAGLEV_ERANGE);
	printf("  classic at 2 kHz: %s\n", err);
	CHECK(strstr(err, "of a 1000/5000 kbit/s bus") != NULL);
	struct can_raw got;
	CHECK(recv_wait(mon, &got, 50) == 0); /* nothing went out */
	/* a wrong layout name does not load */
	struct params_store st;
	params_store_init(&st);
	struct param_source src = params_store_source(&st);
	CHECK(params_store_set(&st, "can/layout", "flexray") == 0);
	CHECK(hw_socketcan_load_config(&cfg, &src, err, sizeof(err)) == MAGLEV_EINVAL);
	CHECK(strstr(err, "can/layout") != NULL);
	cansock_close(mon);
	CHECK(system("ip link del vcan7 && ip link del vcan8") == 0);
}

/* ---- the backend against a rig played by a thread ----------------------------------- */

struct mini_rig {
	pthread_t th;
	int fd, layout;
	atomic_int stop, send_gaps, send_hb, amp_fault;
	atomic_int answer_lag; /* the GAPs answer the SYNC this many before the last */
	atomic_int syncs, enabled_setpoints;
	struct can_host_rx rx;
};

static void *mini_rig_run(void *arg)
{
	struct mini_rig *r = arg;
	struct can_raw f, out[CAN_MAX_FRAMES];
	double gap[CAN_GAPS], cur[CAN_COILS] = {0}, temp[CAN_COILS];
	uint8_t faults[CAN_COILS] = {0};
	uint8_t hb = 0;
	int msg, ticks = 0;

	for (int k = 0; k < CAN_GAPS; k++)
		gap[k] = 0.0015;
	for (int j = 0; j < CAN_COILS; j++)
		temp[j] = 30;
	while (!atomic_load(&r->stop)) {
		while (cansock_recv(r->fd, &f) == 1) {
			if (can_decode_host(&f, &r->rx, &msg) != CAN_OK)
				continue;
			if (msg == CANM_SYNC) {
				atomic_fetch_add(&r->syncs, 1);
				if (atomic_load(&r->send_gaps)) {
					const uint8_t c = (uint8_t)(r->rx.sync_counter -
								    atomic_load(&r->answer_lag));
					int n = can_encode_gaps(r->layout, gap, 0xFF, c, out);
					for (int k = 0; k < n; k++)
						cansock_send(r->fd, &out[k]);
				}
				faults[3] = (uint8_t)atomic_load(&r->amp_fault);
				int n = can_encode_amp_status(r->layout, cur, temp, faults, out);
				for (int k = 0; k < n; k++)
					cansock_send(r->fd, &out[k]);
			} else if (msg != CANM_HOST_HB && r->rx.setpoint_complete_enable) {
				atomic_fetch_add(&r->enabled_setpoints, 1);
			}
		}
		if (++ticks % 20 == 0 && atomic_load(&r->send_hb)) { /* 100 Hz */
			can_encode_heartbeat(CANM_AMP_HB, hb++, 1, &f);
			cansock_send(r->fd, &f);
		}
		sleep_ms(0.5);
	}
	return NULL;
}

static void mini_rig_start(struct mini_rig *r, int layout)
{
	char err[256];
	uint32_t ids[32];
	memset(r, 0, sizeof(*r));
	r->layout = layout;
	int n = ids_of(layout, CAN_FROM_HOST, ids);
	r->fd = open_on("vcan0", layout == CAN_LAYOUT_FD, ids, n, err, sizeof(err));
	CHECK(r->fd >= 0);
	can_host_rx_init(&r->rx, layout);
	atomic_store(&r->send_gaps, 1);
	atomic_store(&r->send_hb, 1);
	CHECK(pthread_create(&r->th, NULL, mini_rig_run, r) == 0);
}

static void mini_rig_stop(struct mini_rig *r)
{
	atomic_store(&r->stop, 1);
	pthread_join(r->th, NULL);
	cansock_close(r->fd);
}

static void open_backend_div(struct hw_socketcan **b, int layout, double rate_hz, int divider)
{
	char err[256];
	struct hw_socketcan_config cfg;
	double lim[CAN_COILS];
	default_config(&cfg, lim);
	cfg.layout = layout;
	cfg.exchange_divider = divider;
	int rc = hw_socketcan_open(b, &cfg, CAN_COILS, lim, 1.0 / rate_hz, err, sizeof(err));
	if (rc)
		printf("  open: %s\n", err);
	CHECK(rc == 0);
}

static void open_backend(struct hw_socketcan **b, int layout, double rate_hz)
{
	open_backend_div(b, layout, rate_hz, 1);
}

/* cycles of the backend in real time (the loop's part, without a controller) */
static struct hw_socketcan_stats g_st; /* the counters after the last cycles() */

static void cycles(struct hw_socketcan *b, int n, double period_ms, struct hw_sample *s)
{
	struct hw_command cmd = {.n_coils = CAN_COILS, .enable = false};
	for (int k = 0; k < n; k++) {
		CHECK(hw_read(hw_socketcan_hw(b), s) == 0);
		CHECK(hw_write(hw_socketcan_hw(b), &cmd) == 0);
		sleep_ms(period_ms);
	}
	CHECK(hw_socketcan_stats(b, &g_st));
}

TEST(backend_exchanges_with_a_rig_and_latches_timeouts)
{
	for (int layout = CAN_LAYOUT_CLASSIC; layout <= CAN_LAYOUT_FD; layout++) {
		struct mini_rig r;
		struct hw_socketcan *b = NULL;
		struct hw_sample s;
		mini_rig_start(&r, layout);
		open_backend(&b, layout, 500.0);
		cycles(b, 100, 2.0, &s);
		CHECK(s.faults == 0 && s.gap_valid_mask == 0xFF);
		CHECK_NEAR(s.gap_m[5], 0.0015, 1e-9);
		CHECK(g_st.gap_groups > 80);          /* nearly every exchange answered */
		CHECK(atomic_load(&r.enabled_setpoints) == 0); /* nothing energised */
		/* the sensors stop: a fault after the timeout, the readings invalid */
		atomic_store(&r.send_gaps, 0);
		cycles(b, 40, 2.0, &s);
		CHECK((s.faults & HW_FAULT_SENSOR_TIMEOUT) && s.gap_valid_mask == 0);
		/* they answer again: the readings are valid, the fault stays latched */
		atomic_store(&r.send_gaps, 1);
		cycles(b, 20, 2.0, &s);
		CHECK((s.faults & HW_FAULT_SENSOR_TIMEOUT) && s.gap_valid_mask == 0xFF);
		/* the amplifiers' heartbeat stops */
		atomic_store(&r.send_hb, 0);
		cycles(b, 60, 2.0, &s);
		CHECK(s.faults & HW_FAULT_AMP_TIMEOUT);
		/* an amplifier reports over-temperature */
		atomic_store(&r.send_hb, 1);
		atomic_store(&r.amp_fault, CAN_AMP_OVERTEMP);
		cycles(b, 30, 2.0, &s);
		CHECK(s.faults & HW_FAULT_AMP);
		struct hw_socketcan_stats st;
		CHECK(hw_socketcan_stats(b, &st) && st.amp_faults[3] == CAN_AMP_OVERTEMP);
		CHECK_NEAR(st.temperature_c[3], 30.0, 0.5);
		hw_socketcan_destroy(b);
		mini_rig_stop(&r);
	}
}

/* A group answering an earlier SYNC than the last one sent is marked late by as many
 * exchanges (the loop takes such readings as not the cycle's own: gap_stale), one
 * answering the last one not at all. */
TEST(an_answer_to_an_earlier_sync_is_marked_late)
{
	struct mini_rig r;
	struct hw_socketcan *b = NULL;
	struct hw_sample s;
	struct hw_command cmd = {.n_coils = CAN_COILS, .enable = false};
	mini_rig_start(&r, CAN_LAYOUT_FD);
	open_backend(&b, CAN_LAYOUT_FD, 500.0);
	for (int lag = 0; lag <= 2; lag++) {
		atomic_store(&r.answer_lag, lag);
		cycles(b, 10, 2.0, &s); /* (the groups of the lag before) */
		int fresh = 0, as_lagged = 0, other = 0;
		uint64_t seq = s.seq;
		for (int k = 0; k < 100; k++) {
			CHECK(hw_read(hw_socketcan_hw(b), &s) == 0);
			if (s.seq != seq) { /* a new group */
				fresh++;
				if (s.late_exchanges == (uint32_t)lag)
					as_lagged++;
				else if (s.late_exchanges < (uint32_t)lag)
					other++; /* never: it cannot be newer than it was sent */
			}
			seq = s.seq;
			CHECK(hw_write(hw_socketcan_hw(b), &cmd) == 0);
			sleep_ms(2.0);
		}
		printf("  answers %d SYNC(s) late: %d new groups, %d of them marked so, %d newer\n",
		       lag, fresh, as_lagged, other);
		CHECK(fresh > 80 && as_lagged > 80 && other == 0);
	}
	hw_socketcan_destroy(b);
	mini_rig_stop(&r);
}

/* A loop faster than the bus carries exchanges every Nth cycle; the readings hold between. */
TEST(backend_exchanges_every_nth_cycle)
{
	struct mini_rig r;
	struct hw_socketcan *b = NULL;
	struct hw_sample s;
	mini_rig_start(&r, CAN_LAYOUT_FD);
	open_backend_div(&b, CAN_LAYOUT_FD, 1500.0, 3);
	int syncs0 = atomic_load(&r.syncs);
	cycles(b, 300, 0.667, &s);
	CHECK(g_st.exchanges == 100);
	printf("  300 cycles: %llu exchanges, %llu gap groups, %llu missed\n",
	       (unsigned long long)g_st.exchanges, (unsigned long long)g_st.gap_groups,
	       (unsigned long long)g_st.gap_missed);
	CHECK(g_st.gap_groups >= 90 && s.faults == 0 && s.gap_valid_mask == 0xFF);
	sleep_ms(20);
	CHECK(atomic_load(&r.syncs) - syncs0 == 100);
	hw_socketcan_destroy(b);
	mini_rig_stop(&r);
}

struct recover_arg {
	struct hw_socketcan *b;
	int rc;
};
static void *recover_thread(void *p)
{
	struct recover_arg *a = p;
	char err[256];
	a->rc = hw_socketcan_recover(a->b, 2.0, err, sizeof(err));
	return NULL;
}

TEST(error_frames_are_classified_and_recovery_clears_the_fault)
{
	char err[256];
	struct mini_rig r;
	struct hw_socketcan *b = NULL;
	struct hw_sample s;
	mini_rig_start(&r, CAN_LAYOUT_FD);
	open_backend(&b, CAN_LAYOUT_FD, 500.0);
	int inj = open_on("vcan0", 1, NULL, 0, err, sizeof(err));
	CHECK(inj >= 0);
	struct can_raw ef = {0};
	ef.len = 8;
	/* counted, not fatal: lost arbitration, protocol, transceiver */
	const uint32_t minor[] = {0x2, 0x8, 0x10};
	for (size_t k = 0; k < MAGLEV_ARRAY_SIZE(minor); k++) {
		ef.id = cansock_err_flag() | minor[k];
		CHECK(cansock_send(inj, &ef) == 0);
	}
	cycles(b, 20, 2.0, &s);
	CHECK(s.faults == 0);
	CHECK(g_st.error_frames[CANSOCK_ERR_LOSTARB] == 1 && g_st.error_frames[CANSOCK_ERR_PROT] == 1 &&
	      g_st.error_frames[CANSOCK_ERR_TRX] == 1);
	/* bus-off is fatal */
	ef.id = cansock_err_flag() | 0x40;
	CHECK(cansock_send(inj, &ef) == 0);
	cycles(b, 10, 2.0, &s);
	CHECK(s.faults & HW_FAULT_BUS);
	CHECK(g_st.error_frames[CANSOCK_ERR_BUSOFF] == 1);
	/* recovery from another thread while the cycle runs: a new socket, the fault gone */
	struct recover_arg a = {b, -99};
	pthread_t th;
	CHECK(pthread_create(&th, NULL, recover_thread, &a) == 0);
	cycles(b, 200, 2.0, &s);
	pthread_join(th, NULL);
	CHECK(a.rc == 0 && g_st.recoveries == 1);
	CHECK(s.faults == 0 && s.gap_valid_mask == 0xFF);
	/* a malformed frame from the bus is refused and counted; nothing changes */
	struct can_raw bad = {0};
	bad.id = 0x190; /* GAP_FD of the wrong length */
	bad.fd = 1;
	bad.len = 24;
	uint64_t before = g_st.rejected[CAN_E_LENGTH];
	CHECK(cansock_send(inj, &bad) == 0);
	cycles(b, 10, 2.0, &s);
	CHECK(g_st.rejected[CAN_E_LENGTH] == before + 1 && s.faults == 0);
	/* the classifier itself: restarted and TX timeout are fatal too */
	int fatal = 0;
	CHECK(cansock_classify_error(cansock_err_flag() | 0x100, &fatal) ==
		      1u << CANSOCK_ERR_RESTARTED && fatal);
	CHECK(cansock_classify_error(cansock_err_flag() | 0x1, &fatal) ==
		      1u << CANSOCK_ERR_TX_TIMEOUT && fatal);
	cansock_classify_error(cansock_err_flag() | 0x4, &fatal);
	CHECK(!fatal);
	cansock_close(inj);
	hw_socketcan_destroy(b);
	mini_rig_stop(&r);
}

TEST(backend_without_a_rig_is_a_start_up_error)
{
	char err[256];
	struct hw_socketcan_config cfg;
	struct hw_socketcan *b = NULL;
	double lim[CAN_COILS];
	default_config(&cfg, lim);
	int mon = open_on("vcan0", 1, NULL, 0, err, sizeof(err));
	cfg.startup_timeout_s = 0.2;
	CHECK(hw_socketcan_open(&b, &cfg, CAN_COILS, lim, 1.0 / 2000, err, sizeof(err)) ==
	      MAGLEV_EIO);
	printf("  %s\n", err);
	CHECK(strstr(err, "no rig answers on vcan0") != NULL);
	/* what it sent while it waited: SYNCs and setpoints with enable = 0 only */
	struct can_raw f;
	struct can_host_rx hrx;
	int msg, n = 0;
	can_host_rx_init(&hrx, CAN_LAYOUT_FD);
	while (cansock_recv(mon, &f) == 1) {
		n++;
		CHECK(can_decode_host(&f, &hrx, &msg) == CAN_OK);
		if (msg == CANM_SETPOINT_FD)
			CHECK(hrx.setpoint_complete_enable == 0);
	}
	CHECK(n > 0 && hrx.setpoint_complete_count > 0);
	cansock_close(mon);
}

static const struct test_case cases[] = {
	{"codec_round_trips_through_real_sockets_in_both_layouts",
	 test_codec_round_trips_through_real_sockets_in_both_layouts},
	{"kernel_filters_pass_only_the_rigs_ids", test_kernel_filters_pass_only_the_rigs_ids},
	{"start_up_checks_name_the_problem_and_send_nothing",
	 test_start_up_checks_name_the_problem_and_send_nothing},
	{"backend_exchanges_with_a_rig_and_latches_timeouts",
	 test_backend_exchanges_with_a_rig_and_latches_timeouts},
	{"an_answer_to_an_earlier_sync_is_marked_late",
	 test_an_answer_to_an_earlier_sync_is_marked_late},
	{"backend_exchanges_every_nth_cycle", test_backend_exchanges_every_nth_cycle},
	{"error_frames_are_classified_and_recovery_clears_the_fault",
	 test_error_frames_are_classified_and_recovery_clears_the_fault},
	{"backend_without_a_rig_is_a_start_up_error", test_backend_without_a_rig_is_a_start_up_error},
};
TEST_MAIN(cases)

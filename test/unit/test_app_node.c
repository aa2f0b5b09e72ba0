/* test_app_node.c - what the ROS node asks of the application layer besides the bench's
 * supervision (test_app.c): a pose goal's checks around tf2 (pose_goal.h), the recorder's
 * names and answers (recording.h), a fault injection in words (inject.h), the log rate
 * limit (ratelimit.h), the status line and the service names' rules and bookkeeping
 * (health.h), the
 * record directory (node_params.h), the axes' ROS names (request.h), the tf stamps
 * (stamp.h), dynamic_reconfigure's untunable values (tuning.h). Each expectation is the
 * contract stated in the header, written out by hand. */
#define _POSIX_C_SOURCE 200809L /* setenv, tzset */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "maglev/app/bench.h"
#include "maglev/app/health.h"
#include "maglev/app/inject.h"
#include "maglev/app/node_params.h"
#include "maglev/app/pose_goal.h"
#include "maglev/app/view.h"
#include "maglev/app/ratelimit.h"
#include "maglev/app/recording.h"
#include "maglev/app/request.h"
#include "maglev/app/stamp.h"
#include "maglev/app/tuning.h"
#include "testlib.h"

static struct bench tb;

static void open_bench(void)
{
	char err[256];

	CHECK(test_paper_bench(&tb, 0.0, 1.0, NULL, -1, err, sizeof(err)) == 0);
}

/* ---- pose goals ---- */

TEST(pose_goal_checks_the_frame_before_and_the_pads_after_the_transform)
{
	const double p[3] = {0, 0, 0}, unit[4] = {0, 0, 0, 1}, twice[4] = {0, 0, 0, 2};
	char why[POSE_GOAL_WHY_MAX];
	double q[AX_COUNT];

	double u[4];
	const char *big = "maglev_base";
	char longest[POSE_GOAL_FRAME_MAX + 50];
	memset(longest, 'f', sizeof(longest));
	CHECK(pose_goal_check(p, unit, 0.01, big, 11, u, why, sizeof(why)) == 0);
	CHECK(pose_goal_check(p, unit, 0.01, longest, POSE_GOAL_FRAME_MAX, u, why, sizeof(why)) == 0);
	CHECK(pose_goal_check(p, unit, 0.01, "", 0, u, why, sizeof(why)) == MAGLEV_EINVAL);
	CHECK(strcmp(why, "the goal has no frame_id") == 0);
	CHECK(pose_goal_check(p, unit, 0.01, longest, 300, u, why, sizeof(why)) == MAGLEV_ERANGE);
	CHECK(strcmp(why, "frame_id of 300 characters: longer than 256") == 0);
	/* a NUL inside: C would read "maglev_base", the base frame */
	CHECK(pose_goal_check(p, unit, 0.01, "maglev_base\0evil", 16, u, why, sizeof(why)) ==
	      MAGLEV_EINVAL);
	CHECK(strcmp(why, "frame_id holds a NUL character") == 0);
	/* the pose's own checks come first: a quaternion of length 2, whatever the frame */
	CHECK(pose_goal_check(p, twice, 0.01, "", 0, u, why, sizeof(why)) != 0);
	CHECK(strstr(why, "frame_id") == NULL);
	/* a quaternion within the tolerance, normalised: (0.6, 0, 0, 0.8) scaled by 1.005 */
	const double near1[4] = {0.603, 0, 0, 0.804};
	CHECK(pose_goal_check(p, near1, 0.01, big, 11, u, why, sizeof(why)) == 0);
	CHECK_NEAR(u[0], 0.6, 1e-15);
	CHECK_NEAR(u[3], 0.8, 1e-15);
	CHECK(u[1] == 0.0 && u[2] == 0.0);
	/* the frame: a leading '/' is not part of a tf2 name; the base frame needs no lookup */
	const char *name;
	CHECK(pose_goal_frame("/maglev_base", "maglev_base", &name) && strcmp(name, "maglev_base") == 0);
	CHECK(pose_goal_frame("maglev_base", "maglev_base", &name));
	CHECK(!pose_goal_frame("/world", "maglev_base", &name) && strcmp(name, "world") == 0);
	CHECK(!pose_goal_frame("//maglev_base", "maglev_base", &name) &&
	      strcmp(name, "/maglev_base") == 0);

	open_bench();
	/* the nominal pose: the goal q is the pose */
	CHECK(pose_goal_to_q(&tb, p, unit, q, why, sizeof(why)) == 0);
	for (int a = 0; a < AX_COUNT; a++)
		CHECK(q[a] == 0.0);
	const double up[3] = {0, 0, 5e-4};
	CHECK(pose_goal_to_q(&tb, up, unit, q, why, sizeof(why)) == 0);
	CHECK_NEAR(q[AX_Z], 5e-4, 1e-15);
	/* outside the workspace box */
	const double far[3] = {1.5e-3, 0, 0};
	CHECK(pose_goal_to_q(&tb, far, unit, q, why, sizeof(why)) != 0);
	CHECK(strstr(why, "outside the workspace: x") != NULL);
	/* inside it, 1 mm low and tilted by 0.95 degree about x and y: a corner on the pads
	 * (the rostest's case, test_bad_goals.py) */
	const double h = 0.475 * MAGLEV_PI / 180.0, low[3] = {0, 0, -1e-3};
	const double tilt[4] = {sin(h) * cos(h), cos(h) * sin(h), -sin(h) * sin(h),
				cos(h) * cos(h)};
	CHECK(pose_goal_to_q(&tb, low, tilt, q, why, sizeof(why)) == MAGLEV_ERANGE);
	CHECK(strstr(why, "landing foot ") == why);
	CHECK(strstr(why, "closer than pad_clearance_m (0.100 mm): low and tilted, a corner of "
			  "the platform reaches the pads") != NULL);
	/* the same tilt at the nominal height is clear of them */
	CHECK(pose_goal_to_q(&tb, p, tilt, q, why, sizeof(why)) == 0);
	bench_close(&tb);
}

/* ---- the recorder's names and answers ---- */

TEST(recording_names_are_bounded_and_default_to_the_date_and_time)
{
	char name[RECORDING_NAME_MAX + 1], why[128], longname[300];

	CHECK(recording_name("run1.rec", 8, 0, name, sizeof(name), why, sizeof(why)) == 0);
	CHECK(strcmp(name, "run1.rec") == 0);
	memset(longname, 'a', sizeof(longname));
	longname[RECORDING_NAME_MAX] = '\0';
	CHECK(recording_name(longname, RECORDING_NAME_MAX, 0, name, sizeof(name), why,
			     sizeof(why)) == 0);
	CHECK(strlen(name) == RECORDING_NAME_MAX);
	longname[RECORDING_NAME_MAX] = 'a';
	longname[256] = '\0';
	CHECK(recording_name(longname, 256, 0, name, sizeof(name), why, sizeof(why)) ==
	      MAGLEV_ERANGE);
	CHECK(strcmp(why, "not recording: a name of 256 characters (at most 255)") == 0);
	/* a NUL inside the client's string would cut the name there: refused */
	CHECK(recording_name("a.rec\0junk", 10, 0, name, sizeof(name), why, sizeof(why)) ==
	      MAGLEV_EINVAL);
	CHECK(strcmp(why, "not recording: the name holds a NUL character") == 0);
	/* none: maglev-YYYYmmdd-HHMMSS.rec, local time (UTC here: no daylight-saving day);
	 * a day later another */
	setenv("TZ", "UTC", 1);
	tzset();
	char later[RECORDING_NAME_MAX + 1];
	const time_t t = 1790000000;
	CHECK(recording_name("", 0, t, name, sizeof(name), why, sizeof(why)) == 0);
	CHECK(recording_name("", 0, t + 86400, later, sizeof(later), why, sizeof(why)) == 0);
	CHECK(strlen(name) == strlen("maglev-20260918-123456.rec"));
	CHECK(strncmp(name, "maglev-20", 9) == 0 && name[15] == '-');
	CHECK(strcmp(name + strlen(name) - 4, ".rec") == 0);
	CHECK(strcmp(name, later) != 0 && strcmp(name + 15, later + 15) == 0);
	CHECK(strcmp(name, "maglev-20260921-141320.rec") == 0); /* 1790000000 s UTC (Python datetime) */
}

TEST(recording_answers_say_where_how_much_and_what_was_lost)
{
	char msg[RECORDING_MESSAGE_MAX];
	struct recorder_stats st;

	recording_started("/r/maglev/records/a.rec", 5000.7, 4000.9, msg, sizeof(msg));
	CHECK(strcmp(msg, "recording every cycle (5000 Hz) to /r/maglev/records/a.rec (at most "
			  "4000 MB)") == 0);
	memset(&st, 0, sizeof(st));
	snprintf(st.path, sizeof(st.path), "/r/a.rec");
	st.written = 10000;
	st.first_cycle = 7;
	st.last_cycle = 10006;
	CHECK(!recording_stopped(&st, 0, msg, sizeof(msg)));
	CHECK(strcmp(msg, "/r/a.rec: 10000 samples in the file, cycles 7 .. 10006, 0 dropped, 0 "
			  "lost to write errors (a full disk), 0 past the size limit") == 0);
	/* each loss, or a failed close, is worth a warning */
	st.dropped = 3;
	CHECK(recording_stopped(&st, 0, msg, sizeof(msg)));
	CHECK(strstr(msg, ", 3 dropped,") != NULL);
	st.dropped = 0;
	st.write_errors = 1;
	CHECK(recording_stopped(&st, 0, msg, sizeof(msg)));
	st.write_errors = 0;
	st.over_limit = 2;
	CHECK(recording_stopped(&st, 0, msg, sizeof(msg)));
	CHECK(strstr(msg, ", 2 past the size limit") != NULL);
	st.over_limit = 0;
	CHECK(recording_stopped(&st, MAGLEV_ESYS, msg, sizeof(msg)));
	CHECK(strcmp(msg + strlen(msg) - strlen(" (closing the file failed)"),
		     " (closing the file failed)") == 0);
}

/* ---- fault injection in words ---- */

TEST(an_injection_names_every_sensor_and_amplifier_it_affects)
{
	open_bench();
	const struct rig *r = &tb.cfg.rig;
	struct sim_faults f;
	char msg[INJECT_MESSAGE_MAX], want[INJECT_MESSAGE_MAX];

	memset(&f, 0, sizeof(f));
	f.noise_factor = 1.0;
	CHECK(!inject_describe(&f, r, msg, sizeof(msg)));
	CHECK(strcmp(msg, "no fault injected: every sensor answers") == 0);
	f.sample_loss = 0.1;
	CHECK(inject_describe(&f, r, msg, sizeof(msg)));
	CHECK(strcmp(msg, "sensor samples lost: 10.000000 %") == 0);
	f.silent_mask = 0x5;
	f.noisy_mask = 0x2;
	f.noise_factor = 3.0;
	f.offset_mask = 0x1;
	f.offset_m = 2e-5;
	f.sample_loss = 0.25;
	f.amp_overtemp_mask = 0x1;
	f.amp_overcurrent_mask = 0x6;
	CHECK(inject_describe(&f, r, msg, sizeof(msg)));
	snprintf(want, sizeof(want),
		 "silent sensors: %s, %s; noisy sensors (x3.000000): %s; sensors offset by "
		 "20.000000 um: %s; sensor samples lost: 25.000000 %%; amplifiers "
		 "over-temperature: %s; amplifiers over-current (off): %s, %s",
		 r->sensor[0].name, r->sensor[2].name, r->sensor[1].name, r->sensor[0].name,
		 r->coil[0].name, r->coil[1].name, r->coil[2].name);
	CHECK(strcmp(msg, want) == 0);
	/* stuck sensors, and a bit beyond the rig's sensors names nothing */
	memset(&f, 0, sizeof(f));
	f.stuck_mask = (1u << (r->n_sensors - 1)) | (1u << r->n_sensors);
	CHECK(inject_describe(&f, r, msg, sizeof(msg)));
	snprintf(want, sizeof(want), "stuck sensors: %s", r->sensor[r->n_sensors - 1].name);
	CHECK(strcmp(msg, want) == 0);
	/* a buffer too small is cut, and terminated */
	f.silent_mask = 0xff;
	inject_describe(&f, r, msg, 20);
	CHECK(strlen(msg) == 19);
	bench_close(&tb);
	/* the largest rig (16 sensors, 16 coils, names of 31 characters), every fault on:
	 * INJECT_MESSAGE_MAX holds it all, the last coil's name at the end */
	static struct rig big;
	memset(&big, 0, sizeof(big));
	big.n_sensors = MAGLEV_MAX_SENSORS;
	big.n_coils = MAGLEV_MAX_COILS;
	for (int k = 0; k < MAGLEV_MAX_SENSORS; k++)
		snprintf(big.sensor[k].name, MAGLEV_NAME_LEN, "sensor_%024d", k);
	for (int k = 0; k < MAGLEV_MAX_COILS; k++)
		snprintf(big.coil[k].name, MAGLEV_NAME_LEN, "coil_%026d", k);
	CHECK(strlen(big.coil[15].name) == MAGLEV_NAME_LEN - 1);
	f.silent_mask = f.stuck_mask = f.noisy_mask = f.offset_mask = 0xffff;
	f.amp_overtemp_mask = f.amp_overcurrent_mask = 0xffff;
	f.noise_factor = 1000.0;
	f.offset_m = -1e-3;
	f.sample_loss = 1.0;
	CHECK(inject_describe(&f, &big, msg, sizeof(msg)));
	/* 6 lists of 16 names of 31 characters with ", " between, and the words */
	CHECK(strlen(msg) > 6 * (16 * 31 + 15 * 2));
	CHECK(strlen(msg) < sizeof(msg) - 1);
	CHECK(strcmp(msg + strlen(msg) - strlen(big.coil[15].name), big.coil[15].name) == 0);
}

/* A posted injection reaches the simulated rig's sensors (the loop's next snapshot shows a
 * silent sensor's reading invalid) and is said as inject_describe says it; a noise factor
 * without noisy sensors is not one; another backend, or a sensor beyond the rig, is refused
 * with its reason and nothing is posted. */
TEST(an_injection_is_posted_to_the_simulated_rig_only_and_said)
{
	struct sim_faults f = {0}, described;
	struct maglev_snapshot s;
	char msg[INJECT_MESSAGE_MAX], want[INJECT_MESSAGE_MAX];
	bool any = true;

	open_bench();
	f.noise_factor = -5.0; /* no sensor noisy: not a factor */
	CHECK(inject_post(&tb, &f, &any, msg, sizeof(msg)) == 0 && !any && f.noise_factor == 1.0);
	CHECK(strcmp(msg, "no fault injected: every sensor answers") == 0);
	f.silent_mask = 1u << 2;
	CHECK(inject_post(&tb, &f, &any, msg, sizeof(msg)) == 0 && any);
	described = f;
	inject_describe(&described, &tb.cfg.rig, want, sizeof(want));
	CHECK(strcmp(msg, want) == 0);
	for (int i = 0; i < 20; i++)
		loop_cycle(tb.loop);
	CHECK(loop_snapshot(tb.loop, &s) && !(s.gap_valid_mask & (1u << 2)) &&
	      (s.gap_valid_mask & 1u));
	/* beyond the rig's sensors: refused, the silent one stays the only one */
	struct sim_faults beyond = {.silent_mask = 1u << tb.cfg.rig.n_sensors, .noise_factor = 1};
	CHECK(inject_post(&tb, &beyond, &any, msg, sizeof(msg)) < 0 && !any && msg[0]);
	for (int i = 0; i < 20; i++)
		loop_cycle(tb.loop);
	CHECK(loop_snapshot(tb.loop, &s) && !(s.gap_valid_mask & (1u << 2)) &&
	      (s.gap_valid_mask & 1u) && (s.gap_valid_mask & 2u));
	/* another backend */
	struct bench can = tb;
	can.sim_open = false;
	CHECK(inject_post(&can, &f, &any, msg, sizeof(msg)) == MAGLEV_EINVAL && !any);
	CHECK(strcmp(msg, "fault injection is the simulated rig's (~backend: sim); on the CAN "
			  "backend, use maglev_rig_emulator's fault options") == 0);
	bench_close(&tb);
}

/* ---- the log rate limit ---- */

TEST(at_most_twenty_logs_a_second_and_the_next_says_how_many_were_not)
{
	struct ratelimit r = {0};
	uint64_t more = 99;

	for (int k = 0; k < RATELIMIT_BURST; k++) {
		CHECK(ratelimit_allow(&r, 1000.0 + 0.01 * k, &more));
		CHECK(more == 0);
	}
	for (int k = 0; k < 5; k++)
		CHECK(!ratelimit_allow(&r, 1000.5, &more));
	CHECK(!ratelimit_allow(&r, 1000.999, &more));
	/* a second after the window opened: a new one, and the six refused are said */
	CHECK(ratelimit_allow(&r, 1001.0, &more));
	CHECK(more == 6);
	CHECK(ratelimit_allow(&r, 1001.1, &more));
	CHECK(more == 0);
	/* a wall clock set back an hour: a new window at once, not a mute hour */
	for (int k = 0; k < 2 * RATELIMIT_BURST; k++)
		ratelimit_allow(&r, 1001.2, &more);
	CHECK(!ratelimit_allow(&r, 1001.3, &more));
	CHECK(ratelimit_allow(&r, 1001.3 - 3600.0, &more));
	/* in 1001.0's window 2 were allowed, so 18 of the 40 at 1001.2; 22 refused, and 1001.3 */
	CHECK(more == 23);
}

/* ---- the status line, the service names ---- */

TEST(the_status_line_has_the_errors_height_current_rate_and_faults)
{
	struct maglev_snapshot s;
	char line[HEALTH_STATUS_LINE_MAX];

	memset(&s, 0, sizeof(s));
	s.t_s = 12.34;
	s.mode = CTL_HOLD;
	s.err[AX_X] = 3e-6;
	s.err[AX_Y] = -4e-6;
	s.err[AX_THETA] = 1e-6;
	s.pose[AX_Z] = 1e-3;
	s.current_max_abs_a = 0.5;
	s.loop_rate_hz = 5000.0;
	s.overruns = 2;
	health_status_line(&s, "maglev", line, sizeof(line));
	CHECK(strcmp(line, "maglev t=   12.3s mode=hold     err=   5.00 um    1.00 urad  "
			   "z= +1.0000 mm  imax=0.500 A  loop=5000.0 Hz overruns=2 faults=none") == 0);
	s.faults = CTL_FAULT_SENSOR;
	s.hw_faults = 1u << 3;
	health_status_line(&s, "bench_a", line, sizeof(line));
	CHECK(strstr(line, " faults=sensor (backend: bus fault)") != NULL);
	CHECK(strncmp(line, "bench_a t=   12.3s mode=", 24) == 0);
}

TEST(a_taken_service_name_is_taken_back_and_reported_for_30_s)
{
	/* nobody has it: at once, every time */
	CHECK(health_names_should_retake(false, 0.0, 100.0));
	CHECK(health_names_should_retake(false, 99.0, 100.0));
	/* another node has it: once, then not again within the hold */
	CHECK(health_names_should_retake(true, 0.0, 100.0));
	CHECK(!health_names_should_retake(true, 100.0, 100.0 + HEALTH_NAMES_HOLD_S - 0.1));
	CHECK(health_names_should_retake(true, 100.0, 100.0 + HEALTH_NAMES_HOLD_S));
	CHECK(HEALTH_NAMES_HOLD_S == 30.0);
	CHECK(!health_names_in_error(0, 0.0, 100.0));
	CHECK(health_names_in_error(1, 100.0, 100.0));
	CHECK(health_names_in_error(3, 100.0, 129.9));
	CHECK(!health_names_in_error(3, 100.0, 130.0));
}

/* A check of the master's map, name by name: the bench's own is nothing; one another node
 * took is retaken once and then not for 30 s, one nobody has at once every time; the part
 * is ERROR from the check that found them, naming each, for 30 s, then OK, and counts them. */
TEST(the_service_names_checks_retake_log_and_report_what_they_found)
{
	struct health_names g = {0};
	struct health_status h;
	char log[400];

	struct health_names_round r = {0};
	CHECK(!health_names_seen(&g, &r, 0, "/maglev/levitate", "/maglev_node", "/maglev_node",
				 100.0, log, sizeof(log)) && log[0] == '\0');
	CHECK(health_names_seen(&g, &r, 1, "/maglev/land", "/intruder", "/maglev_node", 100.0, log,
				sizeof(log)));
	CHECK(strcmp(log, "the service /maglev/land is registered by /intruder: registering it "
			  "again") == 0);
	CHECK(health_names_seen(&g, &r, 2, "/maglev/estop", "", "/maglev_node", 100.0, log,
				sizeof(log)));
	CHECK(strcmp(log, "the service /maglev/estop is no longer registered: registering it "
			  "again") == 0);
	health_names_status(&g, 100.0, &h); /* not yet committed: nothing seen */
	CHECK(h.level == HEALTH_OK && strcmp(h.message, "every service of the bench is its own") == 0);
	health_names_commit(&g, &r, 100.0);
	health_names_status(&g, 100.0, &h);
	CHECK(h.level == HEALTH_ERROR);
	CHECK(strcmp(h.message, "another node registered the bench's service /maglev/land (taken "
				"by /intruder), /maglev/estop (unregistered); registered again") == 0);
	CHECK(h.n == 1 && strcmp(h.values[0].key, "services taken and registered again") == 0 &&
	      strcmp(h.values[0].value, "2") == 0);
	/* 10 s on the intruder still has it: reported, not retaken; the unregistered one is */
	struct health_names_round r2 = {0};
	CHECK(!health_names_seen(&g, &r2, 1, "/maglev/land", "/intruder", "/maglev_node", 110.0, log,
				 sizeof(log)) && log[0] == '\0');
	CHECK(health_names_seen(&g, &r2, 2, "/maglev/estop", "", "/maglev_node", 110.0, log,
				sizeof(log)));
	health_names_commit(&g, &r2, 110.0);
	CHECK(g.count == 4);
	/* a round that finds nothing changes nothing: ERROR until 30 s after the last find */
	struct health_names_round clean = {0};
	CHECK(!health_names_seen(&g, &clean, 1, "/maglev/land", "/maglev_node", "/maglev_node",
				 120.0, log, sizeof(log)));
	health_names_commit(&g, &clean, 120.0);
	health_names_status(&g, 139.9, &h);
	CHECK(h.level == HEALTH_ERROR && strstr(h.message, "/maglev/land (taken by /intruder)"));
	health_names_status(&g, 140.0, &h);
	CHECK(h.level == HEALTH_OK && strcmp(h.values[0].value, "4") == 0);
	/* 30 s after its retake, the intruder's name is retaken again */
	CHECK(health_names_seen(&g, &clean, 1, "/maglev/land", "/intruder", "/maglev_node", 130.0,
				log, sizeof(log)));
	/* a node name of 4 kB: the message stays bounded */
	char huge[4096];
	memset(huge, 'n', sizeof(huge) - 1);
	huge[0] = '/';
	huge[sizeof(huge) - 1] = '\0';
	struct health_names_round big = {0};
	CHECK(health_names_seen(&g, &big, 3, "/maglev/reset", huge, "/maglev_node", 200.0, log,
				sizeof(log)));
	CHECK(strlen(log) == sizeof(log) - 1);
	/* every service taken by a node of 66 characters: each named (the owner quoted to 64
	 * characters), the message cut with "..." if it must be, its end kept */
	char thief[67];
	memset(thief, 't', sizeof(thief) - 1);
	thief[0] = '/';
	thief[sizeof(thief) - 1] = '\0';
	const char *names[8] = {"/maglev/levitate", "/maglev/land", "/maglev/estop",
				"/maglev/reset", "/maglev/release", "/maglev/sim/inject_fault",
				"/maglev/record/start", "/maglev/record/stop"};
	for (int id = 0; id < 8; id++)
		health_names_seen(&g, &big, id, names[id], id == 0 ? huge : thief, "/maglev_node",
				  200.0, log, sizeof(log));
	health_names_commit(&g, &big, 200.0);
	health_names_status(&g, 200.0, &h);
	CHECK(strlen(h.message) < HEALTH_MESSAGE_MAX);
	const char *post = "; registered again";
	CHECK(strcmp(h.message + strlen(h.message) - strlen(post), post) == 0);
	CHECK(strstr(h.message, "/maglev/reset (taken by /ttt") != NULL);
	CHECK(strstr(h.message, "(taken by /nnnn") && strstr(h.message, "nnn...)"));
	char last[120];
	snprintf(last, sizeof(last), "/maglev/record/stop (taken by %.64s...)", thief);
	CHECK(strstr(h.message, last) != NULL);
	/* an id beyond the table is not one of the bench's */
	CHECK(!health_names_seen(&g, &big, HEALTH_NAMES_MAX, "/x", "/y", "/maglev_node", 300.0, log,
				 sizeof(log)));
}

/* The period: the first has no before; each next one's before is the last; a bench whose
 * loop shows nothing leaves it as it was. The inputs take the simulated rig's injected
 * faults, no CAN counters, on backend sim. */
TEST(a_diagnostic_period_pairs_each_snapshot_with_the_one_before)
{
	struct health_period p = {0};
	struct health_input in;
	struct sim_faults f = {.silent_mask = 1};

	open_bench();
	for (int i = 0; i < 10; i++)
		loop_cycle(tb.loop);
	CHECK(health_period_take(&p, &tb) && !p.have_prev && p.s.cycle == 9); /* (0-based) */
	health_input_of(&in, &p, &tb, NULL, &f, 7);
	CHECK(in.prev == NULL && in.s == &p.s && in.can == NULL && in.can_prev == NULL);
	CHECK(in.injected == &f && in.node_goals_rejected == 7 && in.bench == &tb && !in.rec);
	for (int i = 0; i < 5; i++)
		loop_cycle(tb.loop);
	CHECK(health_period_take(&p, &tb) && p.have_prev && p.prev.cycle == 9 && p.s.cycle == 14);
	health_input_of(&in, &p, &tb, NULL, &f, 7);
	CHECK(in.prev == &p.prev);
	struct bench none = tb;
	none.loop = NULL;
	none.sim_open = false; /* as on another backend: no injected faults to report */
	CHECK(!health_period_take(&p, &none) && p.s.cycle == 14 && p.prev.cycle == 9);
	health_input_of(&in, &p, &none, NULL, &f, 0);
	CHECK(in.injected == NULL);
	bench_close(&tb);
}

/* ---- a recording's life ---- */

/* A recording starts in the record directory under the client's name and says where; a
 * name the recorder refuses writes nothing; closing says what was written, once. */
TEST(a_recording_begins_in_the_record_directory_and_closes_saying_what_it_wrote)
{
	char dir[] = "/tmp/maglev-rec-XXXXXX", msg[RECORDING_MESSAGE_MAX], path[400];
	struct recorder *rec = NULL;

	open_bench();
	CHECK(mkdtemp(dir) != NULL);
	CHECK(recording_open(&rec, 0.5, 1000.0, msg, sizeof(msg)) == 0 && rec);
	CHECK(recording_begin(rec, &tb.cfg.rig, 1000.0, dir, "../escape.rec", 13, 0, 1.7e9, 10.0,
			      msg, sizeof(msg)) < 0);
	CHECK(strncmp(msg, "not recording: ", 15) == 0);
	snprintf(path, sizeof(path), "%s/../escape.rec", dir);
	CHECK(access(path, F_OK) != 0);
	CHECK(recording_begin(rec, &tb.cfg.rig, 1000.0, dir, "a\0b", 3, 0, 1.7e9, 10.0, msg,
			      sizeof(msg)) == MAGLEV_EINVAL);
	CHECK(recording_begin(rec, &tb.cfg.rig, 1000.0, dir, "run1.rec", 8, 0, 1.7e9, 10.0, msg,
			      sizeof(msg)) == 0);
	snprintf(path, sizeof(path), "recording every cycle (1000 Hz) to %s/run1.rec (at most 10 MB)",
		 dir);
	CHECK(strcmp(msg, path) == 0);
	snprintf(path, sizeof(path), "%s/run1.rec", dir);
	CHECK(access(path, F_OK) == 0);
	CHECK(recording_close(rec, msg, sizeof(msg)));
	char want[480];
	snprintf(want, sizeof(want), "recording closed: %s, 0 samples, 0 dropped", path);
	CHECK(strcmp(msg, want) == 0);
	CHECK(!recording_close(NULL, msg, sizeof(msg)) && msg[0] == '\0');
	/* a ring that was never recorded into closes without a word */
	CHECK(recording_open(&rec, 0.5, 1000.0, msg, sizeof(msg)) == 0);
	CHECK(!recording_close(rec, msg, sizeof(msg)) && msg[0] == '\0');
	unlink(path);
	rmdir(dir);
	bench_close(&tb);
}

/* ---- the record directory, the axes' names ---- */

TEST(a_frame_prefix_is_a_tf_name_ending_in_a_slash)
{
	char err[200];
	const char *good[] = {"", "bench_a/", "lab/bench_A9/"};
	for (size_t k = 0; k < MAGLEV_ARRAY_SIZE(good); k++)
		CHECK(node_params_frame_prefix_check(good[k], strlen(good[k]), err, sizeof(err)) == 0);
	const char *bad[] = {"bench_b", "/bench_c/", "a//b/", "bench a/", "b\xc3\xa9/", "/"};
	for (size_t k = 0; k < MAGLEV_ARRAY_SIZE(bad); k++) {
		CHECK(node_params_frame_prefix_check(bad[k], strlen(bad[k]), err, sizeof(err)) ==
		      MAGLEV_EINVAL);
		CHECK(strncmp(err, "frame_prefix: ", 14) == 0);
	}
	CHECK(node_params_frame_prefix_check("a\0b/", 4, err, sizeof(err)) == MAGLEV_EINVAL);
	char long_one[80];
	memset(long_one, 'a', sizeof(long_one));
	long_one[79] = '/';
	CHECK(node_params_frame_prefix_check(long_one, sizeof(long_one), err, sizeof(err)) ==
	      MAGLEV_EINVAL && strstr(err, "64 at most"));
}

TEST(the_record_directory_is_absolute_and_defaults_under_ros_home)
{
	char dir[NODE_RECORD_DIR_MAX + 2], err[128], path[260];

	CHECK(node_params_record_dir("/data/rec", "/rh", "/home/u", dir, sizeof(dir), err,
				     sizeof(err)) == 0);
	CHECK(strcmp(dir, "/data/rec") == 0);
	CHECK(node_params_record_dir(NULL, "/rh", "/home/u", dir, sizeof(dir), err,
				     sizeof(err)) == 0);
	CHECK(strcmp(dir, "/rh/maglev/records") == 0);
	CHECK(node_params_record_dir(NULL, "", "/home/u", dir, sizeof(dir), err, sizeof(err)) == 0);
	CHECK(strcmp(dir, "/home/u/.ros/maglev/records") == 0);
	CHECK(node_params_record_dir(NULL, NULL, NULL, dir, sizeof(dir), err, sizeof(err)) == 0);
	CHECK(strcmp(dir, "/tmp/.ros/maglev/records") == 0);
	/* relative, empty, or longer than 200 characters: refused */
	CHECK(node_params_record_dir("rec", NULL, NULL, dir, sizeof(dir), err, sizeof(err)) ==
	      MAGLEV_EINVAL);
	CHECK(strcmp(err, "record_dir: must be an absolute path (of at most 200 characters)") == 0);
	CHECK(node_params_record_dir("", NULL, NULL, dir, sizeof(dir), err, sizeof(err)) ==
	      MAGLEV_EINVAL);
	memset(path, 'd', sizeof(path));
	path[0] = '/';
	path[NODE_RECORD_DIR_MAX] = '\0';
	CHECK(node_params_record_dir(path, NULL, NULL, dir, sizeof(dir), err, sizeof(err)) == 0);
	path[NODE_RECORD_DIR_MAX] = 'd';
	path[NODE_RECORD_DIR_MAX + 1] = '\0';
	CHECK(node_params_record_dir(path, NULL, NULL, dir, sizeof(dir), err, sizeof(err)) ==
	      MAGLEV_EINVAL);
	/* a default that is too long is refused too */
	path[190] = '\0';
	CHECK(node_params_record_dir(NULL, path, NULL, dir, sizeof(dir), err, sizeof(err)) ==
	      MAGLEV_EINVAL);
}

TEST(axis_names_are_rep_103s_and_nothing_else)
{
	for (int a = 0; a < AX_COUNT; a++)
		CHECK(req_ros_axis_of(req_ros_axis_name(a), strlen(req_ros_axis_name(a))) == a);
	CHECK(req_ros_axis_of("roll", 4) == AX_PSI && req_ros_axis_of("yaw", 3) == AX_THETA);
	CHECK(req_ros_axis_of("X", 1) == -1);
	CHECK(req_ros_axis_of("x\0y", 3) == -1 && req_ros_axis_of("x\0", 2) == -1); /* a NUL */
	CHECK(req_ros_axis_of("xy", 1) == AX_X); /* its length, not the terminator */
	CHECK(req_ros_axis_of("psi", 3) == -1);
	CHECK(req_ros_axis_of("", 0) == -1);
}

/* ---- tf stamps, dynamic_reconfigure ---- */

TEST(tf_stamps_never_repeat_and_follow_a_clock_that_jumped_back)
{
	struct stamp_guard g = {0};
	uint64_t back = 99;

	CHECK(stamp_next(&g, 5000000000ull, &back) == 5000000000ull && back == 0);
	CHECK(stamp_next(&g, 5000000000ull, &back) == 5000001000ull && back == 0);
	CHECK(stamp_next(&g, 4500000000ull, &back) == 5000002000ull && back == 0);
	CHECK(stamp_next(&g, 6000000000ull, &back) == 6000000000ull && back == 0);
	/* exactly a second back: not yet a jump */
	CHECK(stamp_next(&g, 5000000000ull, &back) == 6000001000ull && back == 0);
	/* more than that: the stamps follow the clock, and say by how much it went back */
	CHECK(stamp_next(&g, 2000000000ull, &back) == 2000000000ull);
	CHECK(back == 4000001000ull);
	CHECK(stamp_next(&g, 2000000000ull, &back) == 2000001000ull && back == 0);
	/* a clock at 0 (use_sim_time, no /clock yet): still increasing */
	struct stamp_guard z = {0};
	CHECK(stamp_next(&z, 0, &back) == 1000 && stamp_next(&z, 0, &back) == 2000);
	/* at the top of ros::Time (2^32 - 1 s and 999999999 ns): saturated, never wrapped */
	const uint64_t top = 4294967295ull * 1000000000ull + 999999999ull;
	struct stamp_guard t = {0};
	CHECK(stamp_next(&t, top, &back) == top);
	CHECK(stamp_next(&t, top, &back) == top);
	CHECK(stamp_next(&t, top - 500, &back) == top);
	/* and a clock back from there is followed again */
	CHECK(stamp_next(&t, 1003000000000ull, &back) == 1003000000000ull && back > 0);
}

TEST(values_configured_outside_the_tunable_ranges_stay_as_configured)
{
	struct ctl_config cfg;
	struct ctl_tuning configured, shown, t;
	double rate_hz;

	test_load_ctl(&cfg, &rate_hz);
	ctl_tuning_from_config(&cfg, &configured);
	CHECK(ctl_tuning_check(&configured, 1.0 / rate_hz, NULL, 0) == 0);
	shown = configured;
	CHECK(tuning_untunable(&shown, &configured) == 0);
	shown.value[CTL_TUNE_SPEED_ROT] *= 0.5; /* clamped by the server */
	shown.value[CTL_TUNE_JERK_TRANS] *= 2.0;
	const uint32_t u = tuning_untunable(&shown, &configured);
	CHECK(u == (1u << CTL_TUNE_SPEED_ROT | 1u << CTL_TUNE_JERK_TRANS));
	/* a client's tuning keeps those two as configured, and takes the rest */
	t = shown;
	t.value[CTL_TUNE_BANDWIDTH_TRANS] *= 0.9;
	CHECK(tuning_request(&t, &configured, u, 1.0 / rate_hz) == 0);
	CHECK(t.value[CTL_TUNE_SPEED_ROT] == configured.value[CTL_TUNE_SPEED_ROT]);
	CHECK(t.value[CTL_TUNE_JERK_TRANS] == configured.value[CTL_TUNE_JERK_TRANS]);
	CHECK(t.value[CTL_TUNE_BANDWIDTH_TRANS] == 0.9 * configured.value[CTL_TUNE_BANDWIDTH_TRANS]);
	/* a configured value beyond the safe bounds makes every tuning a refusal, not a
	 * retune of the others around it */
	configured.value[CTL_TUNE_SPEED_ROT] = 1e6;
	t = shown;
	CHECK(tuning_request(&t, &configured, u, 1.0 / rate_hz) == MAGLEV_ERANGE);
	/* with no untunable key nothing is checked here (the loop checks) */
	t = shown;
	t.value[CTL_TUNE_SPEED_ROT] = 1e6;
	CHECK(tuning_request(&t, &configured, 0, 1.0 / rate_hz) == 0);
	CHECK(t.value[CTL_TUNE_SPEED_ROT] == 1e6);
}

/* R = Rz(theta) Ry(phi) Rx(psi), as common.h says, multiplied out here. */
static void rot_of(const double q[AX_COUNT], double R[3][3])
{
	const double a = q[AX_PSI], b = q[AX_PHI], c = q[AX_THETA];
	const double Rx[3][3] = {{1, 0, 0}, {0, cos(a), -sin(a)}, {0, sin(a), cos(a)}};
	const double Ry[3][3] = {{cos(b), 0, sin(b)}, {0, 1, 0}, {-sin(b), 0, cos(b)}};
	const double Rz[3][3] = {{cos(c), -sin(c), 0}, {sin(c), cos(c), 0}, {0, 0, 1}};
	double T[3][3] = {{0}};
	for (int i = 0; i < 3; i++)
		for (int j = 0; j < 3; j++)
			for (int k = 0; k < 3; k++)
				T[i][j] += Ry[i][k] * Rx[k][j];
	for (int i = 0; i < 3; i++)
		for (int j = 0; j < 3; j++) {
			R[i][j] = 0.0;
			for (int k = 0; k < 3; k++)
				R[i][j] += Rz[i][k] * T[k][j];
		}
}

/* The twist's angular part is the angular velocity: against dR/dt R^T (a skew matrix
 * whose entries are omega), by central differences, at random poses and rates (angles up
 * to 0.5 rad, far beyond the rig's, where Euler rates and omega differ plainly). */
TEST(the_angular_velocity_is_dR_dt_R_transposed)
{
	srand(3);
	double worst = 0.0, euler_off = 0.0;
	for (int n = 0; n < 200; n++) {
		double q[AX_COUNT] = {0}, v[AX_COUNT] = {0}, qp[AX_COUNT], qm[AX_COUNT], w[3];
		for (int a = AX_PSI; a < AX_COUNT; a++) {
			q[a] = 0.5 * (2.0 * rand() / RAND_MAX - 1.0);
			v[a] = 2.0 * rand() / RAND_MAX - 1.0;
		}
		const double h = 1e-6;
		for (int a = 0; a < AX_COUNT; a++) {
			qp[a] = q[a] + h * v[a];
			qm[a] = q[a] - h * v[a];
		}
		double R[3][3], Rp[3][3], Rm[3][3], S[3][3];
		rot_of(q, R), rot_of(qp, Rp), rot_of(qm, Rm);
		for (int i = 0; i < 3; i++)
			for (int j = 0; j < 3; j++) {
				S[i][j] = 0.0;
				for (int k = 0; k < 3; k++)
					S[i][j] += (Rp[i][k] - Rm[i][k]) / (2.0 * h) * R[j][k];
			}
		const double truth[3] = {S[2][1], S[0][2], S[1][0]};
		view_angular_velocity(q, v, w);
		for (int i = 0; i < 3; i++) {
			worst = fmax(worst, fabs(w[i] - truth[i]));
			euler_off = fmax(euler_off, fabs(v[AX_PSI + i] - truth[i]));
		}
		CHECK(fabs(S[0][1] + S[1][0]) < 1e-8); /* (skew, as it must be) */
	}
	CHECK(worst < 1e-8);
	CHECK(euler_off > 0.1); /* the Euler rates are not it */
}

static const struct test_case cases[] = {
	{"the_angular_velocity_is_dR_dt_R_transposed", test_the_angular_velocity_is_dR_dt_R_transposed},
	{"pose_goal_checks_the_frame_before_and_the_pads_after_the_transform",
	 test_pose_goal_checks_the_frame_before_and_the_pads_after_the_transform},
	{"recording_names_are_bounded_and_default_to_the_date_and_time",
	 test_recording_names_are_bounded_and_default_to_the_date_and_time},
	{"recording_answers_say_where_how_much_and_what_was_lost",
	 test_recording_answers_say_where_how_much_and_what_was_lost},
	{"an_injection_names_every_sensor_and_amplifier_it_affects",
	 test_an_injection_names_every_sensor_and_amplifier_it_affects},
	{"an_injection_is_posted_to_the_simulated_rig_only_and_said",
	 test_an_injection_is_posted_to_the_simulated_rig_only_and_said},
	{"at_most_twenty_logs_a_second_and_the_next_says_how_many_were_not",
	 test_at_most_twenty_logs_a_second_and_the_next_says_how_many_were_not},
	{"the_status_line_has_the_errors_height_current_rate_and_faults",
	 test_the_status_line_has_the_errors_height_current_rate_and_faults},
	{"a_taken_service_name_is_taken_back_and_reported_for_30_s",
	 test_a_taken_service_name_is_taken_back_and_reported_for_30_s},
	{"the_service_names_checks_retake_log_and_report_what_they_found",
	 test_the_service_names_checks_retake_log_and_report_what_they_found},
	{"a_diagnostic_period_pairs_each_snapshot_with_the_one_before",
	 test_a_diagnostic_period_pairs_each_snapshot_with_the_one_before},
	{"a_recording_begins_in_the_record_directory_and_closes_saying_what_it_wrote",
	 test_a_recording_begins_in_the_record_directory_and_closes_saying_what_it_wrote},
	{"a_frame_prefix_is_a_tf_name_ending_in_a_slash", test_a_frame_prefix_is_a_tf_name_ending_in_a_slash},
	{"the_record_directory_is_absolute_and_defaults_under_ros_home",
	 test_the_record_directory_is_absolute_and_defaults_under_ros_home},
	{"axis_names_are_rep_103s_and_nothing_else", test_axis_names_are_rep_103s_and_nothing_else},
	{"tf_stamps_never_repeat_and_follow_a_clock_that_jumped_back",
	 test_tf_stamps_never_repeat_and_follow_a_clock_that_jumped_back},
	{"values_configured_outside_the_tunable_ranges_stay_as_configured",
	 test_values_configured_outside_the_tunable_ranges_stay_as_configured},
};

TEST_MAIN(cases)

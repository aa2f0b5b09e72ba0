/* test_traj.c - moves: end points, speed, acceleration and jerk limits, preemption
 * without a jump; the jerk-limited brake against its closed form; and the property that
 * no sequence of goals, however timed, takes the reference out of its box or beyond its
 * limits (random sequences, asserted every cycle). */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "maglev/traj.h"
#include "testlib.h"

static struct traj_limits limits(void)
{
	struct traj_limits l;

	for (int a = 0; a < AX_COUNT; a++) {
		l.speed[a] = a < 3 ? 0.01 : 0.2;
		l.accel[a] = a < 3 ? 0.5 : 10.0;
		l.jerk[a] = a < 3 ? 5.0 : 400.0;
		l.pos_min[a] = a < 3 ? -1e-3 : -0.0175;
		l.pos_max[a] = -l.pos_min[a];
	}
	l.min_duration_s = 0.05;
	return l;
}

TEST(rest_to_rest_within_limits)
{
	struct traj tr;
	struct traj_limits l = limits();
	double p0[AX_COUNT] = {0}, z[AX_COUNT] = {0};
	double g[AX_COUNT] = {1e-3, -1e-3, 0.5e-3, 0.0175, 0, -0.0175};
	double p[AX_COUNT], v[AX_COUNT], a[AX_COUNT];
	double vmax[AX_COUNT] = {0}, amax[AX_COUNT] = {0}, jmax[AX_COUNT] = {0};
	double a_prev[AX_COUNT] = {0};

	traj_hold(&tr, 1.0, p0);
	traj_start(&tr, 1.0, p0, z, z, g, &l);
	for (double t = 1.0; t <= 1.0 + tr.duration_s + 0.01; t += 1e-4) {
		traj_sample(&tr, t, p, v, a);
		for (int k = 0; k < AX_COUNT; k++) {
			if (fabs(v[k]) > vmax[k])
				vmax[k] = fabs(v[k]);
			if (fabs(a[k]) > amax[k])
				amax[k] = fabs(a[k]);
			if (t > 1.0 && fabs(a[k] - a_prev[k]) / 1e-4 > jmax[k])
				jmax[k] = fabs(a[k] - a_prev[k]) / 1e-4;
			a_prev[k] = a[k];
		}
	}
	traj_sample(&tr, 1.0 + tr.duration_s, p, v, a);
	for (int k = 0; k < AX_COUNT; k++) {
		CHECK_NEAR(p[k], g[k], 1e-15);
		CHECK_NEAR(v[k], 0.0, 0.0);
		CHECK(vmax[k] <= l.speed[k] * (1 + 1e-6));
		CHECK(amax[k] <= l.accel[k] * (1 + 1e-3));
		CHECK(jmax[k] <= l.jerk[k] * (1 + 1e-3));
	}
	/* the 1 mm axes are jerk-limited here: the duration is cbrt(60 d / j) */
	CHECK_NEAR(tr.duration_s, cbrt(60.0 * 1e-3 / 5.0), 1e-12);
	traj_sample(&tr, 1.0, p, v, a);
	CHECK_NEAR(p[AX_X], 0.0, 1e-18);
	CHECK(traj_done(&tr, 1.0 + tr.duration_s));
}

TEST(preemption_is_continuous)
{
	struct traj tr;
	struct traj_limits l = limits();
	double z[AX_COUNT] = {0}, g1[AX_COUNT] = {1e-3, 0, 0, 0, 0, 0};
	double g2[AX_COUNT] = {-1e-3, 0.5e-3, 0, 0, 0, 0.01};
	double p[AX_COUNT], v[AX_COUNT], a[AX_COUNT];
	double p2[AX_COUNT], v2[AX_COUNT], a2[AX_COUNT];

	traj_hold(&tr, 0.0, z);
	traj_start(&tr, 0.0, z, z, z, g1, &l);
	double tc = 0.4 * tr.duration_s;
	traj_sample(&tr, tc, p, v, a);
	CHECK(fabs(v[AX_X]) > 1e-3); /* preempted while moving fast */
	traj_start(&tr, tc, p, v, a, g2, &l);
	traj_sample(&tr, tc, p2, v2, a2);
	for (int k = 0; k < AX_COUNT; k++) {
		CHECK_NEAR(p2[k], p[k], 1e-15);
		CHECK_NEAR(v2[k], v[k], 1e-15);
		CHECK_NEAR(a2[k], a[k], 1e-12);
	}
	traj_sample(&tr, tc + tr.duration_s, p2, v2, a2);
	for (int k = 0; k < AX_COUNT; k++)
		CHECK_NEAR(p2[k], g2[k], 1e-15);
	/* the braking never runs past the old goal, and the limits hold throughout */
	double a_prev[AX_COUNT];
	memcpy(a_prev, a, sizeof(a_prev));
	for (double t = tc + 1e-4; t <= tc + tr.duration_s; t += 1e-4) {
		traj_sample(&tr, t, p2, v2, a2);
		CHECK(p2[AX_X] <= g1[AX_X] + 1e-12);
		for (int k = 0; k < AX_COUNT; k++) {
			CHECK(fabs(v2[k]) <= l.speed[k] * 1.01);
			CHECK(fabs(a2[k]) <= l.accel[k] * 1.01);
			CHECK(fabs(a2[k] - a_prev[k]) / 1e-4 <= l.jerk[k] * 1.01);
			a_prev[k] = a2[k];
		}
	}
}


/* The brake from (v0, 0) with its acceleration limit binding, against the closed form of
 * the trapezoidal-acceleration stop: distance v0 (v0 / A + A / J) / 2, duration v0 / A +
 * A / J; and from (v0, a0 > 0): the speed first rises by a0^2 / 2J. */
TEST(brake_matches_the_closed_form)
{
	struct traj_brake b;
	double lo, hi, vmax;
	double V0 = 0.02, A = 1.0, J = 100.0;

	traj_brake_plan(&b, 1e-4, V0, 0.0, A, J); /* V0 > A^2 / J: the limit binds */
	CHECK(b.n_phases == 3);
	CHECK_NEAR(b.stop - 1e-4, 0.5 * V0 * (V0 / A + A / J), 1e-15);
	CHECK_NEAR(b.t_end_s[2], V0 / A + A / J, 1e-12);
	traj_brake_extent(&b, &lo, &hi, &vmax);
	CHECK_NEAR(lo, 1e-4, 1e-18);
	CHECK_NEAR(hi, b.stop, 1e-18);
	CHECK_NEAR(vmax, V0, 1e-15);
	/* short of the limit: a triangle, a_p = sqrt(J v0), distance v0 sqrt(v0 / J) */
	double v1 = 0.004;
	traj_brake_plan(&b, 0.0, -v1, 0.0, A, J);
	CHECK(b.n_phases == 2);
	CHECK_NEAR(b.stop, -v1 * sqrt(v1 / J), 1e-16);
	/* accelerating at the start: the speed peaks at v0 + a0^2 / 2J */
	traj_brake_plan(&b, 0.0, 0.01, 0.5, A, J);
	traj_brake_extent(&b, &lo, &hi, &vmax);
	CHECK_NEAR(vmax, 0.01 + 0.25 / 200.0, 1e-15);
	CHECK(lo >= 0.0);
}

/* xorshift64* (the test's own: independent of the code under test) */
static uint64_t rng = 0x9e3779b97f4a7c15ull;
static double urand(void)
{
	rng ^= rng >> 12, rng ^= rng << 25, rng ^= rng >> 27;
	return (double)((rng * 2685821657736338717ull) >> 11) * (1.0 / 9007199254740992.0);
}

/* Limits within the safe tuning bounds (controller.c's ctl_tuning_bounds), at their ends
 * or anywhere between, log-uniform. */
static void random_limits(struct traj_limits *l)
{
	int kind = (int)(urand() * 4.0);
	static const double tmin[3] = {1e-4, 0.01, 1.0}, tmax[3] = {0.05, 2.0, 200.0};
	static const double rmin[3] = {1e-3, 0.1, 10.0}, rmax[3] = {1.0, 40.0, 4000.0};
	static const double tdef[3] = {0.025, 1.0, 100.0}, rdef[3] = {0.5, 20.0, 2000.0};
	for (int a = 0; a < AX_COUNT; a++) {
		double x[3];
		for (int k = 0; k < 3; k++) {
			double lo = a < 3 ? tmin[k] : rmin[k], hi = a < 3 ? tmax[k] : rmax[k];
			double def = a < 3 ? tdef[k] : rdef[k];
			x[k] = kind == 0 ? def : kind == 1 ? hi : lo * pow(hi / lo, urand());
		}
		l->speed[a] = x[0], l->accel[a] = x[1], l->jerk[a] = x[2];
		l->pos_min[a] = a < 3 ? -1e-3 : -0.017453292519943295;
		l->pos_max[a] = -l->pos_min[a];
	}
	l->min_duration_s = 0.05;
}

/* A goal coordinate: an extreme, zero, the last goal again, anywhere, or beyond the box
 * (which the module clamps). */
static double random_coord(const struct traj_limits *l, int a, double last)
{
	double u = urand(), w = l->pos_max[a];
	if (u < 0.3)
		return urand() < 0.5 ? -w : w;
	if (u < 0.4)
		return 0.0;
	if (u < 0.6)
		return last;
	if (u < 0.65)
		return (urand() < 0.5 ? -1.0 : 1.0) * w * (1.0 + 3.0 * urand());
	return w * (2.0 * urand() - 1.0);
}

struct prop_stats {
	long sequences, goals, cycles, preempted_braking;
	double worst_box, worst_v, worst_a, worst_j; /* beyond, relative to the limit */
};

/* One random sequence of goals; every cycle asserts the box and the limits (the larger
 * of the two sets when they change mid-sequence), continuity at each goal, and that a
 * brake stays between where it starts and where it stops. */
static void one_sequence(struct prop_stats *st)
{
	static const double dts[] = {1e-4, 2e-4, 5e-4, 5e-4, 5e-4, 1e-3, 2e-3};
	struct traj tr;
	struct traj_limits l, l2, eff;
	double dt = dts[(int)(urand() * 7.0)];
	double p[AX_COUNT], v[AX_COUNT], acc[AX_COUNT], a_prev[AX_COUNT], goal[AX_COUNT];
	double b_from[AX_COUNT], b_to[AX_COUNT], b_end[AX_COUNT];
	int n_goals = 1 + (int)(urand() * 12.0);
	long k = 0;

	random_limits(&l);
	l2 = l;
	if (urand() < 0.2)
		random_limits(&l2); /* a reconfigure during the sequence */
	eff = l;
	for (int a = 0; a < AX_COUNT; a++) {
		eff.speed[a] = fmax(l.speed[a], l2.speed[a]);
		eff.accel[a] = fmax(l.accel[a], l2.accel[a]);
		eff.jerk[a] = fmax(l.jerk[a], l2.jerk[a]);
		p[a] = l.pos_max[a] * (2.0 * urand() - 1.0);
		goal[a] = p[a];
		b_from[a] = b_to[a] = p[a];
		b_end[a] = -1.0;
	}
	traj_hold(&tr, 0.0, p);
	memset(a_prev, 0, sizeof(a_prev));
	double t_next = 0.0, t_end = 1e9;
	int sent = 0;
	for (;; k++) {
		double t = k * dt;
		while (sent < n_goals && t_next <= t) { /* several goals in one cycle */
			const struct traj_limits *lk = sent > n_goals / 2 ? &l2 : &l;
			double p0[AX_COUNT], v0[AX_COUNT], a0[AX_COUNT];
			traj_sample(&tr, t, p0, v0, a0);
			bool braking = t - tr.t0_s < tr.brake_s;
			for (int a = 0; a < AX_COUNT; a++)
				goal[a] = random_coord(lk, a, goal[a]);
			traj_start(&tr, t, p0, v0, a0, goal, lk);
			traj_sample(&tr, t, p, v, acc);
			for (int a = 0; a < AX_COUNT; a++) {
				double sc = a < 3 ? 1e-3 : 0.0175;
				CHECK_NEAR(p[a], p0[a], 1e-13 * sc);
				CHECK_NEAR(v[a], v0[a], 1e-9 * eff.speed[a]);
				CHECK_NEAR(acc[a], a0[a], 1e-9 * eff.accel[a]);
				const struct traj_brake *b = &tr.brake[a];
				b_from[a] = p0[a];
				b_to[a] = b->stop;
				b_end[a] = b->n_phases ? t + b->t_end_s[b->n_phases - 1] : -1.0;
			}
			st->preempted_braking += braking;
			st->goals++;
			sent++;
			double u = urand();
			t_next = t + (u < 0.15 ? 0.0 : u < 0.4 ? 0.005 * urand() : 0.1 * urand());
			if (sent == n_goals)
				t_end = tr.t0_s + tr.duration_s;
		}
		traj_sample(&tr, t, p, v, acc);
		for (int a = 0; a < AX_COUNT; a++) {
			double out = fmax(p[a] - eff.pos_max[a], eff.pos_min[a] - p[a]);
			st->worst_box = fmax(st->worst_box, out);
			st->worst_v = fmax(st->worst_v, fabs(v[a]) / eff.speed[a] - 1.0);
			st->worst_a = fmax(st->worst_a, fabs(acc[a]) / eff.accel[a] - 1.0);
			if (k > 0)
				st->worst_j = fmax(st->worst_j,
						   fabs(acc[a] - a_prev[a]) / dt / eff.jerk[a] - 1.0);
			a_prev[a] = acc[a];
			if (t < b_end[a]) { /* braking: one way, never past its stop */
				double lo = fmin(b_from[a], b_to[a]), hi = fmax(b_from[a], b_to[a]);
				double sc = a < 3 ? 1e-3 : 0.0175;
				if (!(p[a] >= lo - 1e-13 * sc && p[a] <= hi + 1e-13 * sc)) {
					fprintf(stderr, "axis %d: brake at %.9g outside [%.9g, %.9g]\n",
						a, p[a], lo, hi);
					test_failures++;
				}
			}
		}
		/* until at rest, or 0.3 s after the last goal (slow limits take seconds) */
		if (t > t_end + dt || (sent == n_goals && t > tr.t0_s + 0.3))
			break;
	}
	st->cycles += k;
	if (t_end < k * dt)
		for (int a = 0; a < AX_COUNT; a++) /* at rest on the last goal */
			CHECK(p[a] == tr.goal[a] && v[a] == 0.0 && acc[a] == 0.0);
	CHECK(tr.normalised == 0); /* no state of a plan was ever inadmissible */
	st->sequences++;
}

/* At least 1e5 random sequences (MAGLEV_PROPERTY_SEQUENCES sets how many: the long form). */
TEST(property_random_goal_sequences_keep_the_box_and_the_limits)
{
	const char *n_env = getenv("MAGLEV_PROPERTY_SEQUENCES");
	long n = n_env ? strtol(n_env, NULL, 10) : 100000;
	struct prop_stats st = {0};
	int failures_before = test_failures;

	for (long i = 0; i < n && test_failures - failures_before < 20; i++)
		one_sequence(&st);
	printf("%ld sequences, %ld goals (%ld preempting a brake), %ld cycles\n", st.sequences,
	       st.goals, st.preempted_braking, st.cycles);
	printf("worst: %.3g m or rad outside the box; speed %+.3g, acceleration %+.3g, jerk %+.3g "
	       "of the limit\n", st.worst_box, st.worst_v, st.worst_a, st.worst_j);
	CHECK(st.sequences == n);
	CHECK(st.worst_box <= 1e-15);
	CHECK(st.worst_v <= 1e-9);
	CHECK(st.worst_a <= 1e-9);
	CHECK(st.worst_j <= 1e-6);
	CHECK(st.preempted_braking > n / 10); /* the sequences did reach the hard case */
}

/* The sequences of issue 13 that took the old module past its box: a stream timed to
 * preempt brakes, at the defaults and at the tuning's largest limits. */
TEST(the_reported_goal_streams_stay_in_the_box)
{
	static const double seq_mm[8][2] = {{-0.992, 16}, {-0.627, 20}, {0.773, 34}, {1.000, 50},
					    {0.951, 50}, {0.000, 2},   {0.697, 14}, {1.000, 46}};
	for (int kind = 0; kind < 2; kind++) {
		struct traj_limits l;
		struct traj tr;
		double z[AX_COUNT] = {0}, p[AX_COUNT], v[AX_COUNT], a[AX_COUNT], g[AX_COUNT] = {0};
		double worst = 0.0, t = 0.0, dt = 5e-4;
		for (int ax = 0; ax < AX_COUNT; ax++) {
			l.speed[ax] = ax < 3 ? (kind ? 0.05 : 0.025) : (kind ? 1.0 : 0.5);
			l.accel[ax] = ax < 3 ? (kind ? 2.0 : 1.0) : (kind ? 40.0 : 20.0);
			l.jerk[ax] = ax < 3 ? (kind ? 200.0 : 100.0) : (kind ? 4000.0 : 2000.0);
			l.pos_min[ax] = ax < 3 ? -1e-3 : -0.017453292519943295;
			l.pos_max[ax] = -l.pos_min[ax];
		}
		l.min_duration_s = 0.05;
		traj_hold(&tr, 0.0, z);
		for (int rep = 0; rep < 10; rep++) {
			for (int i = 0; i <= 8; i++) {
				double wait_s = i < 8 ? seq_mm[i][1] * 1e-3 : 0.35;
				g[AX_X] = i < 8 ? seq_mm[i][0] * 1e-3 : 0.0;
				traj_sample(&tr, t, p, v, a);
				traj_start(&tr, t, p, v, a, g, &l);
				for (double te = t + wait_s; t < te; t += dt) {
					traj_sample(&tr, t, p, v, a);
					worst = fmax(worst, fabs(p[AX_X]));
				}
			}
		}
		/* and the short one: -1 mm, 0 after 50 ms, -1 mm 2 ms later */
		const double g3[3] = {-1e-3, 0.0, -1e-3}, w3[3] = {0.05, 0.002, 0.5};
		for (int i = 0; i < 3; i++) {
			g[AX_X] = g3[i];
			traj_sample(&tr, t, p, v, a);
			traj_start(&tr, t, p, v, a, g, &l);
			for (double te = t + w3[i]; t < te; t += dt) {
				traj_sample(&tr, t, p, v, a);
				worst = fmax(worst, fabs(p[AX_X]));
			}
		}
		printf("limits %s: largest |x| %.6f mm\n", kind ? "at the tuning's maximum" : "default",
		       worst * 1e3);
		CHECK(worst <= 1e-3 + 1e-15);
	}
}

/* A state from outside that no brake can stop inside the box (an axis re-engaged near
 * the edge at speed) is made admissible: the reference stays inside, counted. */
TEST(an_inadmissible_start_is_made_admissible)
{
	struct traj tr;
	struct traj_limits l = limits();
	double p0[AX_COUNT] = {0.99e-3}, v0[AX_COUNT] = {0.01}, z[AX_COUNT] = {0};
	double p[AX_COUNT], v[AX_COUNT], a[AX_COUNT];

	traj_hold(&tr, 0.0, z);
	traj_start(&tr, 0.0, p0, v0, z, z, &l);
	CHECK(tr.normalised == 1);
	for (double t = 0.0; t < tr.duration_s + 0.01; t += 1e-4) {
		traj_sample(&tr, t, p, v, a);
		CHECK(p[AX_X] <= 1e-3 + 1e-15);
		CHECK(fabs(v[AX_X]) <= l.speed[AX_X] * (1 + 1e-9));
	}
	CHECK(p[AX_X] == 0.0);

	/* a state that cannot stop without turning back (found by review: accepted, it made
	 * a later preemption under larger limits jump): made admissible too, and from then on
	 * continuous under any limits */
	struct traj_limits l1 = l, l2 = l;
	l1.speed[AX_X] = l2.speed[AX_X] = 0.05;
	l1.accel[AX_X] = l2.accel[AX_X] = 2.0;
	l1.jerk[AX_X] = 35.0;
	l2.jerk[AX_X] = 200.0;
	double p1[AX_COUNT] = {0.00097}, v1[AX_COUNT] = {0.0095}, a1[AX_COUNT] = {-1.6};
	traj_hold(&tr, 0.0, z);
	traj_start(&tr, 0.0, p1, v1, a1, z, &l1);
	CHECK(tr.normalised == 1);
	double ps[AX_COUNT], vs[AX_COUNT], as[AX_COUNT];
	traj_sample(&tr, 0.01, ps, vs, as);
	traj_start(&tr, 0.01, ps, vs, as, z, &l2);
	traj_sample(&tr, 0.01, p, v, a);
	CHECK(tr.normalised == 1); /* the second start was from a state of a plan */
	CHECK_NEAR(v[AX_X], vs[AX_X], 1e-12);
	CHECK_NEAR(a[AX_X], as[AX_X], 1e-9);
}

static const struct test_case cases[] = {
	{"rest_to_rest_within_limits", test_rest_to_rest_within_limits},
	{"preemption_is_continuous", test_preemption_is_continuous},
	{"brake_matches_the_closed_form", test_brake_matches_the_closed_form},
	{"property_random_goal_sequences_keep_the_box_and_the_limits",
	 test_property_random_goal_sequences_keep_the_box_and_the_limits},
	{"the_reported_goal_streams_stay_in_the_box", test_the_reported_goal_streams_stay_in_the_box},
	{"an_inadmissible_start_is_made_admissible", test_an_inadmissible_start_is_made_admissible},
};
TEST_MAIN(cases)

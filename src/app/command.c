/* command.c - the clients' commands to the loop (see command.h). */
#include "maglev/app/command.h"

#include <string.h>

int bench_cmd_init(struct bench_cmd *c, struct maglev_loop *loop)
{
	memset(&c->cmd, 0, sizeof(c->cmd));
	c->loop = loop;
	return pthread_mutex_init(&c->mu, NULL) ? MAGLEV_ESYS : 0;
}

void bench_cmd_attach(struct bench_cmd *c, struct maglev_loop *loop)
{
	pthread_mutex_lock(&c->mu);
	c->loop = loop;
	pthread_mutex_unlock(&c->mu);
}

void bench_cmd_destroy(struct bench_cmd *c)
{
	pthread_mutex_destroy(&c->mu);
}

/* Post c->cmd as it is now (under c->mu). */
static void post_locked(struct bench_cmd *c)
{
	if (c->loop)
		loop_post(c->loop, &c->cmd);
}

void bench_cmd_request(struct bench_cmd *c, int ctl_request)
{
	pthread_mutex_lock(&c->mu);
	c->cmd.request_seq++;
	c->cmd.request = ctl_request;
	post_locked(c);
	pthread_mutex_unlock(&c->mu);
}

void bench_cmd_goal(struct bench_cmd *c, const double goal[AX_COUNT])
{
	pthread_mutex_lock(&c->mu);
	c->cmd.goal_seq++;
	memcpy(c->cmd.goal, goal, sizeof(c->cmd.goal));
	post_locked(c);
	pthread_mutex_unlock(&c->mu);
}

uint32_t bench_cmd_release(struct bench_cmd *c, uint32_t mask, double lease_s, bool renew)
{
	pthread_mutex_lock(&c->mu);
	const uint32_t seq = ++c->cmd.release_seq;
	c->cmd.release_mask = mask;
	c->cmd.release_for_s = lease_s;
	c->cmd.release_renew = renew;
	post_locked(c);
	pthread_mutex_unlock(&c->mu);
	return seq;
}

uint32_t bench_cmd_excite(struct bench_cmd *c, const double amp_a[], const double freq_hz[],
			  int n_coils, double lease_s)
{
	pthread_mutex_lock(&c->mu);
	const uint32_t seq = ++c->cmd.excite_seq;
	c->cmd.excite_for_s = lease_s;
	for (int j = 0; j < MAGLEV_MAX_COILS; j++) {
		c->cmd.excite_amp_a[j] = j < n_coils ? amp_a[j] : 0.0;
		c->cmd.excite_freq_hz[j] = j < n_coils ? freq_hz[j] : 0.0;
	}
	post_locked(c);
	pthread_mutex_unlock(&c->mu);
	return seq;
}

bool bench_snapshot(struct maglev_loop *lp, struct maglev_snapshot *out)
{
	for (int i = 0; lp && i < 1000; i++)
		if (loop_snapshot(lp, out))
			return true;
	return false;
}

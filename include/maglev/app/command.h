/* command.h - what the bench's clients ask of its loop, posted one at a time: the loop's
 * mailbox takes a single producer (loop_post), and each group of a command's fields has
 * its own sequence number (controller.h, struct ctl_command), so a request, a goal and a
 * release posted between two cycles are all seen. Any thread but the cycle's; a lock
 * held for a copy. And the snapshot a client reads back.
 */
#ifndef MAGLEV_APP_COMMAND_H
#define MAGLEV_APP_COMMAND_H

#include <pthread.h>

#include "maglev/loop.h"

#ifdef __cplusplus
extern "C" {
#endif

struct bench_cmd {
	pthread_mutex_t mu;
	struct maglev_loop *loop;   /* posted to; NULL: nothing is posted */
	struct ctl_command cmd;     /* the last posted (under mu) */
};

/* For loop (NULL until it exists: bench_cmd_attach). Start-up. */
int bench_cmd_init(struct bench_cmd *c, struct maglev_loop *loop);
void bench_cmd_attach(struct bench_cmd *c, struct maglev_loop *loop);
void bench_cmd_destroy(struct bench_cmd *c);

/* The loop's request (enum ctl_request). */
void bench_cmd_request(struct bench_cmd *c, int ctl_request);
/* A pose goal (the loop checks it: ctl_goal_check). */
void bench_cmd_goal(struct bench_cmd *c, const double goal[AX_COUNT]);
/* The axes (bit AX_*) left to the magnets in hold for lease_s of loop time (the same mask
 * again renews the lease; ctl_command.release_for_s), 0: every axis held. Returns the
 * release's seq (maglev_snapshot.release_seq once the loop took it). */
uint32_t bench_cmd_release(struct bench_cmd *c, uint32_t mask, double lease_s, bool renew);
/* The calibration's multisine on the hold's currents for lease_s of loop time (0: end it;
 * ctl_command.excite_*): amp_a[j] at freq_hz[j] on coil j (n_coils of each). Returns its
 * seq (maglev_snapshot.excite_seq once the loop took it). */
uint32_t bench_cmd_excite(struct bench_cmd *c, const double amp_a[], const double freq_hz[],
			  int n_coils, double lease_s);

/* The loop's latest snapshot. A read that meets the loop writing it is retried: the loop
 * writes for well under a microsecond, so a thousand tries always succeed on a running
 * machine. false only when none did (or there is no loop). */
bool bench_snapshot(struct maglev_loop *lp, struct maglev_snapshot *out);

#ifdef __cplusplus
}
#endif

#endif

/* ctl_runner.h - a plug-in's code (ctl_plugin.h) run in a thread of its own, with a
 * deadline each cycle, so that the bench can still act when it blocks or spins: the cycle
 * posts the inputs and waits (futex, bounded by the deadline) for the output; one that is
 * not there in time is late, and the cycle goes on with the bench's own controller. A
 * plug-in still busy with an earlier cycle's step is late too. The loop creates a runner
 * when it starts its thread with a plug-in (loop_start); stepped without a thread
 * (loop_cycle), the plug-in runs in the caller's.
 */
#ifndef MAGLEV_CTL_RUNNER_H
#define MAGLEV_CTL_RUNNER_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "maglev/ctl_plugin.h"

struct ctl_runner;

/* The worker thread for ops and its state: at SCHED_FIFO priority rt_priority (0: normal
 * scheduling), on any CPU. 0, or a negative code and why. Start-up only. */
int ctl_runner_create(struct ctl_runner **out, const struct ctl_plugin_ops *ops, void *state,
		      int rt_priority, char *err, size_t errlen);

/* One cycle's call, waiting at most deadline_s: start() first when start is true, then
 * step(). CTL_RUNNER_DONE and its output and return code when it came in time, and in
 * took_ns the time from posting the inputs to having its output (the part of the cycle
 * the plug-in took); 
 * CTL_RUNNER_LATE when posted but not back in time (its output, when it comes, is
 * dropped; took_ns: the deadline); CTL_RUNNER_BUSY when nothing was posted: still
 * inside an earlier call, or abandoned. RT: the cycle's only wait besides its own period. */
enum { CTL_RUNNER_DONE = 0, CTL_RUNNER_LATE = 1, CTL_RUNNER_BUSY = 2 };
int ctl_runner_step(struct ctl_runner *r, bool start, const struct ctl_plugin_inputs *in,
		    struct ctl_plugin_output *out, int *rc, double deadline_s, int64_t *took_ns);

/* stop(), without waiting for it: at once when the worker is idle, else before the next
 * request. RT. */
void ctl_runner_stop(struct ctl_runner *r);

/* Give the worker up (it blocks or spins inside the plug-in): nothing more is posted, and
 * its thread runs on at SCHED_IDLE, below everything else. RT (one system call). */
void ctl_runner_abandon(struct ctl_runner *r);

/* Whether it was given up (ctl_runner_abandon). Any thread. */
bool ctl_runner_abandoned(const struct ctl_runner *r);

/* The worker to normal scheduling (the loop did not get the real-time priority the worker
 * was created one below). Start-up only. */
void ctl_runner_demote(struct ctl_runner *r);

/* End the worker and free the runner. A worker stuck inside the plug-in's code cannot be
 * ended: it is left running (detached) with the runner's memory, which is not freed, and
 * true is returned. Shutdown only. */
bool ctl_runner_destroy(struct ctl_runner *r);

#endif

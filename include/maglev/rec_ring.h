/* rec_ring.h - the full-rate recorder's ring: one sample per cycle, from the loop (the only
 * producer) to the recorder's writer thread (the only consumer), through a preallocated
 * single-producer single-consumer ring of C11 atomics. The producer's side never blocks,
 * allocates or does I/O: a sample that finds the ring full is counted as dropped.
 * recorder.h owns the storage, the file and the thread.
 */
#ifndef MAGLEV_REC_RING_H
#define MAGLEV_REC_RING_H

#include <stdatomic.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "maglev/common.h"

/* rec_sample.flags */
enum rec_flags {
	REC_SATURATED = 1u << 0,    /* the current allocation hit the limits */
	REC_EST_VALID = 1u << 1,    /* the pose estimate is valid */
	REC_EST_DEGRADED = 1u << 2, /* landing on a degraded estimate */
	REC_ENABLED = 1u << 3,      /* the amplifiers were enabled this cycle */
	REC_GAPS_STALE = 1u << 4,   /* the readings not the cycle's own (snapshot's
				     * gap_stale) */
	REC_EXCITING = 1u << 5,     /* the calibration's excitation was on (snapshot's) */
};

/* One cycle, as the loop saw it (SI units; axes x y z psi phi theta, common.h). Written to
 * the file as it is in memory (little-endian on the machines the bench runs on). */
struct rec_sample {
	uint64_t cycle;
	double t_s;                    /* loop time: cycle x period */
	int32_t mode;                  /* enum ctl_mode */
	uint32_t faults, hw_faults;    /* latched CTL_FAULT_*, HW_FAULT_* */
	uint32_t gap_valid_mask, est_used_mask, flags;
	double wake_latency_s;         /* this cycle's wake-up after its deadline */
	double prev_cycle_time_s;      /* the compute time of the cycle before */
	uint64_t overruns;             /* missed deadlines so far */
	uint32_t released_mask;        /* axes released (free vibration), bit AX_* */
	uint32_t reserved;
	double gap_m[MAGLEV_MAX_SENSORS];
	double pose[AX_COUNT], vel[AX_COUNT], ref[AX_COUNT], goal[AX_COUNT];
	double truth_pose[AX_COUNT];   /* the simulated rig's true pose; NaN otherwise */
	double current_a[MAGLEV_MAX_COILS];      /* setpoints sent */
	double current_meas_a[MAGLEV_MAX_COILS]; /* as the backend measured them */
	double coil_temp_c[MAGLEV_MAX_COILS];    /* each winding's estimate (thermal.h) */
	double coil_temp_truth_c[MAGLEV_MAX_COILS]; /* the simulated rig's; NaN otherwise */
};

struct rec_ring {
	struct rec_sample *slot;
	uint64_t mask;                 /* capacity - 1; the capacity is a power of two */
	_Atomic uint64_t head;         /* next slot the producer writes */
	_Atomic uint64_t tail;         /* next slot the consumer reads */
	_Atomic uint64_t dropped;      /* samples that found the ring full */
	atomic_bool enabled;           /* the producer pushes only while set */
	atomic_int in_push;            /* the producer is between its check and its commit */
};

/* Use slots[capacity] (capacity a power of two, >= 2) as the ring; disabled. Start-up. */
int rec_ring_init(struct rec_ring *r, struct rec_sample *slots, uint64_t capacity);

/* The producer: a sample when enabled; a full ring counts it dropped. RT-safe. */
void rec_ring_push(struct rec_ring *r, const struct rec_sample *s);

/* The consumer: the oldest samples in one contiguous run (*first; their number is the
 * return value, 0 when empty), then rec_ring_release() of as many as it took. */
uint64_t rec_ring_peek(struct rec_ring *r, const struct rec_sample **first);
void rec_ring_release(struct rec_ring *r, uint64_t n);

bool rec_ring_enabled(struct rec_ring *r);

#endif

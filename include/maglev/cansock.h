/* cansock.h - a SocketCAN CAN_RAW socket for the rig's protocol: opened and checked at
 * start-up (the interface exists, is a CAN interface, is up, has CAN FD when the layout
 * needs it), then non-blocking sends and receives of struct can_raw in the cycle.
 * Used by the socketcan backend and by maglev_rig_emulator. Linux only.
 */
#ifndef MAGLEV_CANSOCK_H
#define MAGLEV_CANSOCK_H

#include <stddef.h>
#include <stdint.h>

#include "maglev/proto/can_proto.h"

/* What the error frames (CAN_ERR_FLAG) said, by class (linux/can/error.h). */
enum cansock_err_class {
	CANSOCK_ERR_TX_TIMEOUT = 0, /* fatal */
	CANSOCK_ERR_LOSTARB,
	CANSOCK_ERR_CRTL,           /* controller problems: overflow, warning, passive */
	CANSOCK_ERR_PROT,
	CANSOCK_ERR_TRX,
	CANSOCK_ERR_ACK,
	CANSOCK_ERR_BUSOFF,         /* fatal */
	CANSOCK_ERR_BUSERROR,
	CANSOCK_ERR_RESTARTED,      /* fatal */
	CANSOCK_ERR_CLASSES
};
const char *cansock_err_class_name(int cls);
/* The classes set in an error frame's id; *fatal: bus-off, restarted or TX timeout.
 * Pure; RT-safe. */
uint32_t cansock_classify_error(uint32_t can_id, int *fatal);

struct cansock_open_args {
	const char *interface;     /* "can0", "vcan0" */
	int fd_frames;             /* CAN FD: the interface's MTU must be CANFD_MTU */
	const uint32_t *rx_ids;    /* the standard ids to receive (kernel filters); NULL:
				    * every frame (a monitor) */
	int n_rx_ids;
	int error_frames;          /* also receive every error frame */
};

/* Open, check and bind a non-blocking CAN_RAW socket. Returns the descriptor, or a
 * negative MAGLEV_E* code with the reason in err (naming the interface). Start-up only. */
int cansock_open(const struct cansock_open_args *a, char *err, size_t errlen);

/* Send one frame without blocking. 0, or -errno (-EAGAIN/-ENOBUFS: the queue is full).
 * RT-safe. */
int cansock_send(int fd, const struct can_raw *f);

/* Receive one frame without blocking: 1 and the frame (error frames too: their id has
 * CAN_ERR_FLAG), 0 when none is waiting, or -errno. A frame of an unexpected size is
 * reported as a frame of length 0xFF (the decoder rejects it). RT-safe. */
int cansock_recv(int fd, struct can_raw *f);

/* The CAN_ERR_FLAG bit of a SocketCAN id, for callers without linux/can.h. */
uint32_t cansock_err_flag(void);

void cansock_close(int fd);

#endif

/* cansock.c - SocketCAN CAN_RAW sockets (see cansock.h). */
#define _DEFAULT_SOURCE /* struct ifreq, IFF_UP, SOCK_NONBLOCK */
#include "maglev/cansock.h"

#include <errno.h>
#include <fcntl.h>
#include <net/if.h>
#include <net/if_arp.h>
#include <stdio.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>

#include "maglev/common.h"

const char *cansock_err_class_name(int cls)
{
	static const char *const names[CANSOCK_ERR_CLASSES] = {
		"tx timeout", "lost arbitration", "controller", "protocol", "transceiver",
		"no ack", "bus-off", "bus error", "restarted"};
	return cls >= 0 && cls < CANSOCK_ERR_CLASSES ? names[cls] : "?";
}

uint32_t cansock_classify_error(uint32_t can_id, int *fatal)
{
	static const uint32_t bits[CANSOCK_ERR_CLASSES] = {
		CAN_ERR_TX_TIMEOUT, CAN_ERR_LOSTARB, CAN_ERR_CRTL,     CAN_ERR_PROT,
		CAN_ERR_TRX,	    CAN_ERR_ACK,     CAN_ERR_BUSOFF,   CAN_ERR_BUSERROR,
		CAN_ERR_RESTARTED};
	uint32_t out = 0;

	for (int c = 0; c < CANSOCK_ERR_CLASSES; c++)
		if (can_id & bits[c])
			out |= 1u << c;
	if (fatal)
		*fatal = (out & ((1u << CANSOCK_ERR_BUSOFF) | (1u << CANSOCK_ERR_RESTARTED) |
				 (1u << CANSOCK_ERR_TX_TIMEOUT))) != 0;
	return out;
}

uint32_t cansock_err_flag(void)
{
	return CAN_ERR_FLAG;
}

int cansock_open(const struct cansock_open_args *a, char *err, size_t errlen)
{
	struct ifreq ifr;
	int fd, on = 1;

	if (!a->interface || !a->interface[0] || strlen(a->interface) >= IFNAMSIZ) {
		snprintf(err, errlen, "CAN interface name '%s' is empty or longer than %d",
			 a->interface ? a->interface : "", IFNAMSIZ - 1);
		return MAGLEV_EINVAL;
	}
	if (a->n_rx_ids < 0 || a->n_rx_ids > 64) {
		snprintf(err, errlen, "too many CAN receive filters (%d)", a->n_rx_ids);
		return MAGLEV_EINVAL;
	}
	fd = socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
	if (fd < 0) {
		snprintf(err, errlen, "no SocketCAN in this kernel (socket(PF_CAN): %s)",
			 strerror(errno));
		return MAGLEV_ESYS;
	}
	memset(&ifr, 0, sizeof(ifr));
	memcpy(ifr.ifr_name, a->interface, strlen(a->interface)); /* bounded above */
	if (ioctl(fd, SIOCGIFINDEX, &ifr) < 0) {
		snprintf(err, errlen, "CAN interface '%s': %s", a->interface,
			 errno == ENODEV ? "no such interface" : strerror(errno));
		goto out_close_socket;
	}
	const int ifindex = ifr.ifr_ifindex;
	if (ioctl(fd, SIOCGIFHWADDR, &ifr) < 0 || ifr.ifr_hwaddr.sa_family != ARPHRD_CAN) {
		snprintf(err, errlen, "interface '%s' is not a CAN interface", a->interface);
		goto out_close_socket;
	}
	if (ioctl(fd, SIOCGIFFLAGS, &ifr) < 0 || !(ifr.ifr_flags & IFF_UP)) {
		snprintf(err, errlen,
			 "CAN interface '%s' is down (ip link set %s up type can bitrate ...)",
			 a->interface, a->interface);
		goto out_close_socket;
	}
	if (a->fd_frames) {
		if (ioctl(fd, SIOCGIFMTU, &ifr) < 0 || ifr.ifr_mtu != (int)CANFD_MTU) {
			snprintf(err, errlen,
				 "CAN interface '%s' has no CAN FD (MTU %d, not %d): configure it "
				 "with 'fd on dbitrate ...' or choose can/layout: classic",
				 a->interface, ifr.ifr_mtu, (int)CANFD_MTU);
			goto out_close_socket;
		}
		if (setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FD_FRAMES, &on, sizeof(on)) < 0) {
			snprintf(err, errlen, "CAN interface '%s': CAN_RAW_FD_FRAMES: %s",
				 a->interface, strerror(errno));
			goto out_close_socket;
		}
	}
	struct can_filter filt[64];
	for (int k = 0; k < a->n_rx_ids; k++) {
		filt[k].can_id = a->rx_ids[k] & CAN_SFF_MASK;
		/* standard frames with exactly this id; no RTR */
		filt[k].can_mask = CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG;
	}
	if (a->rx_ids && setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FILTER, filt,
				   (socklen_t)(sizeof(filt[0]) * (size_t)a->n_rx_ids)) < 0) {
		snprintf(err, errlen, "CAN_RAW_FILTER: %s", strerror(errno));
		goto out_close_socket;
	}
	can_err_mask_t emask = a->error_frames ? CAN_ERR_MASK : 0;
	if (setsockopt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &emask, sizeof(emask)) < 0) {
		snprintf(err, errlen, "CAN_RAW_ERR_FILTER: %s", strerror(errno));
		goto out_close_socket;
	}
	struct sockaddr_can addr;
	memset(&addr, 0, sizeof(addr));
	addr.can_family = AF_CAN;
	addr.can_ifindex = ifindex;
	if (bind(fd, (struct sockaddr *)&addr, sizeof(addr)) < 0) {
		snprintf(err, errlen, "CAN interface '%s': bind: %s", a->interface,
			 strerror(errno));
		goto out_close_socket;
	}
	return fd;

out_close_socket:
	close(fd);
	return MAGLEV_ESYS;
}

int cansock_send(int fd, const struct can_raw *f)
{
	struct canfd_frame cf;
	size_t len = f->len;

	if (len > (f->fd ? CANFD_MAX_DLEN : CAN_MAX_DLEN))
		return -EINVAL;
	memset(&cf, 0, sizeof(cf));
	cf.can_id = f->id;
	cf.len = (uint8_t)len;
	if (f->fd)
		cf.flags = CANFD_BRS;
	memcpy(cf.data, f->data, len);
	ssize_t n = send(fd, &cf, f->fd ? CANFD_MTU : CAN_MTU, MSG_DONTWAIT);
	if (n < 0)
		return -errno;
	return 0;
}

int cansock_recv(int fd, struct can_raw *f)
{
	struct canfd_frame cf;
	ssize_t n = recv(fd, &cf, sizeof(cf), MSG_DONTWAIT);

	if (n < 0)
		return errno == EAGAIN || errno == EWOULDBLOCK ? 0 : -errno;
	memset(f, 0, sizeof(*f));
	f->id = cf.can_id;
	if (n == (ssize_t)CANFD_MTU) {
		f->fd = 1;
		f->len = cf.len <= CANFD_MAX_DLEN ? cf.len : 0xFF;
	} else if (n == (ssize_t)CAN_MTU) {
		f->len = cf.len <= CAN_MAX_DLEN ? cf.len : 0xFF;
	} else {
		f->len = 0xFF;
		return 1;
	}
	if (f->len != 0xFF)
		memcpy(f->data, cf.data, f->len);
	return 1;
}

void cansock_close(int fd)
{
	if (fd >= 0)
		close(fd);
}

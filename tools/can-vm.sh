#!/bin/bash
# can-vm.sh - run commands against a real kernel CAN stack (vcan) in a throwaway qemu guest
# that boots Debian 12's own kernel (software emulation, no KVM needed) with a busybox
# initramfs. The machines here have no CAN in their kernel; a Linux with vcan needs none of
# this (modprobe vcan; run the same command directly). After ../shared/notes/socketcan-in-qemu.md.
#
#   can-vm.sh setup             install qemu/busybox/can-utils, fetch the kernel, build the
#                               initramfs (idempotent; cached in $CAN_VM_DIR)
#   can-vm.sh run [-t SECS] DIR CMD [ARG...]
#       boots the guest with the host's /usr read-only as its /usr (so the host's
#       dynamically linked programs run; /etc/{catkin,ros,alternatives} link to the
#       host's, read-only), DIR read-write at the same absolute path as on
#       the host (so CMake build trees work), vcan0 (CAN FD MTU) and lo up, and runs
#       CMD ARG... there as root with cwd DIR; returns CMD's exit status (124: the guest
#       timed out, 125: no result from the guest).
#
# Env: CAN_VM_DIR (cache, default /var/tmp/can-vm), CAN_VM_MEM (MiB, 1024), CAN_VM_SMP (2)
set -euo pipefail
VM=${CAN_VM_DIR:-/var/tmp/can-vm}
STAMP=v4 # change when the initramfs changes

as_root() { if [ "$(id -u)" = 0 ]; then "$@"; else sudo "$@"; fi; }

setup() {
	[ -s "$VM/initrd.cpio.gz" ] && [ -s "$VM/vmlinuz" ] && [ "$(cat "$VM/stamp" 2>/dev/null)" = $STAMP ] &&
		command -v qemu-system-x86_64 >/dev/null && command -v cansend >/dev/null && return 0
	mkdir -p "$VM"
	# busybox must be the static one: the guest has no libc of its own before /usr is mounted
	if ! command -v qemu-system-x86_64 >/dev/null || ! command -v cansend >/dev/null ||
		[ ! -x /bin/busybox ] || ldd /bin/busybox >/dev/null 2>&1; then
		apt-cache policy qemu-system-x86 | grep -q 'Candidate: [0-9]' || as_root apt-get update -qq
		DEBIAN_FRONTEND=noninteractive as_root apt-get install -y -qq --no-install-recommends \
			qemu-system-x86 busybox-static can-utils >/dev/null
	fi
	local kpkg
	kpkg=$(apt-cache depends linux-image-amd64 | sed -n 's/^ *Depends: \(linux-image-[^ ]*\)$/\1/p' | head -n1)
	[ -n "$kpkg" ] || { echo "can-vm: cannot resolve linux-image-amd64" >&2; return 1; }
	rm -rf "$VM/dl" "$VM/k"
	mkdir -p "$VM/dl" "$VM/k"
	(cd "$VM/dl" && { apt-get download -qq -o APT::Sandbox::User=root "$kpkg" ||
		{ as_root apt-get update -qq && apt-get download -qq -o APT::Sandbox::User=root "$kpkg"; }; })
	# only vmlinuz and the modules needed (~11 MB of ~400)
	dpkg-deb --fsys-tarfile "$VM"/dl/*.deb | tar -x -C "$VM/k" --wildcards './boot/vmlinuz-*' \
		'./lib/modules/*/kernel/net/can/*' './lib/modules/*/kernel/drivers/net/can/*' \
		'./lib/modules/*/kernel/drivers/virtio/*' './lib/modules/*/kernel/net/9p/*' \
		'./lib/modules/*/kernel/fs/9p/*' './lib/modules/*/kernel/fs/netfs/*' \
		'./lib/modules/*/kernel/fs/fscache/*'
	rm -rf "$VM/dl"
	cp "$VM"/k/boot/vmlinuz-* "$VM/vmlinuz.tmp"
	local md
	md=$(echo "$VM"/k/lib/modules/*/kernel)
	local R=$VM/rootfs
	rm -rf "$R"
	mkdir -p "$R"/{bbin,proc,sys,dev,tmp,modules,etc,usr/bin,usr/sbin,usr/lib,usr/lib64}
	for d in bin sbin lib lib64; do ln -s "usr/$d" "$R/$d"; done # merged /usr, as the host
	cp /bin/busybox "$R/bbin/busybox"
	ln -s /bbin/busybox "$R/usr/bin/sh"
	printf 'root:x:0:0:root:/tmp:/bin/sh\n' >"$R/etc/passwd"
	printf 'root:x:0:\n' >"$R/etc/group"
	printf '127.0.0.1 localhost\n::1 localhost\n' >"$R/etc/hosts"
	# in dependency order (the modules' "depends=" fields; there is no modules.dep)
	local m src
	for m in drivers/net/can/dev/can-dev net/can/can net/can/can-raw drivers/net/can/vcan \
		drivers/virtio/virtio_ring drivers/virtio/virtio drivers/virtio/virtio_pci_modern_dev \
		drivers/virtio/virtio_pci_legacy_dev drivers/virtio/virtio_pci net/9p/9pnet \
		net/9p/9pnet_virtio fs/netfs/netfs fs/fscache/fscache fs/9p/9p; do
		src=$md/$m.ko
		if [ -f "$src" ]; then cp "$src" "$R/modules/"
		elif [ -f "$src.xz" ]; then xz -dc "$src.xz" >"$R/modules/${m##*/}.ko"
		elif [ -f "$src.zst" ]; then zstd -dcq "$src.zst" >"$R/modules/${m##*/}.ko"
		else echo "can-vm: module $m missing" >&2; return 1; fi
		echo "${m##*/}.ko" >>"$R/modules.list"
	done
	cat >"$R/init" <<'EOI'
#!/bbin/busybox sh
export PATH=/bbin
/bbin/busybox --install -s /bbin
mount -t proc proc /proc; mount -t sysfs sys /sys; mount -t devtmpfs dev /dev
mkdir -p /dev/shm /dev/pts; mount -t tmpfs shm /dev/shm; mount -t tmpfs tmp /tmp
for m in $(cat /modules.list); do insmod /modules/$m || echo "CAN-VM: insmod $m failed"; done
ip link add dev vcan0 type vcan && ip link set dev vcan0 up || echo "CAN-VM: vcan0 setup failed"
ip link set dev lo up; hostname localhost
dir=$(sed -n 's/.*can_vm_dir=\([^ ]*\).*/\1/p' /proc/cmdline)
P9=trans=virtio,version=9p2000.L,msize=512000
mount -t 9p -o $P9,ro,cache=loose hostusr /usr || echo "CAN-VM: /usr mount failed"
# the host's /etc read-only beside the guest's, for what /usr's programs look up there:
# catkin's environment hooks, ROS's settings, the alternatives' links
mkdir -p /hostetc
if mount -t 9p -o $P9,ro,cache=loose hostetc /hostetc; then
	for d in catkin ros alternatives; do [ -e /hostetc/$d ] && ln -s /hostetc/$d /etc/$d; done
fi
rc=125
if [ -n "$dir" ] && mkdir -p "$dir" && mount -t 9p -o $P9 host0 "$dir" && [ -f "$dir/.can-vm/cmd" ]; then
	cd "$dir"
	HOME=/tmp PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/bbin /bbin/sh "$dir/.can-vm/cmd"
	rc=$?
	echo $rc >"$dir/.can-vm/rc"
else
	echo "CAN-VM: no command"
fi
echo "CAN_VM_EXIT=$rc"
cd /; sync; umount "$dir" 2>/dev/null
poweroff -f
EOI
	chmod +x "$R/init"
	(cd "$R" && find . | busybox cpio -o -H newc -R 0:0 2>/dev/null) | gzip -1 >"$VM/initrd.cpio.gz.tmp"
	mv "$VM/initrd.cpio.gz.tmp" "$VM/initrd.cpio.gz"
	mv "$VM/vmlinuz.tmp" "$VM/vmlinuz"
	echo $STAMP >"$VM/stamp"
	rm -rf "$VM/k" "$R"
	echo "can-vm: ready ($kpkg)"
}

run() {
	local tmo=${CAN_VM_TIMEOUT:-600} o
	OPTIND=1
	while getopts "t:" o; do case $o in t) tmo=$OPTARG ;; *) return 2 ;; esac; done
	shift $((OPTIND - 1))
	[ $# -ge 2 ] || { echo "usage: can-vm.sh run [-t SECS] DIR CMD [ARG...]" >&2; return 2; }
	local dir
	dir=$(cd "$1" && pwd)
	shift
	case "$dir" in *' '*) echo "can-vm: DIR must not contain spaces" >&2; return 2 ;; esac
	setup
	mkdir -p "$dir/.can-vm"
	rm -f "$dir/.can-vm/rc"
	{ printf 'exec'; printf ' %q' "$@"; printf '\n'; } >"$dir/.can-vm/cmd"
	local args=(-accel tcg -cpu max -m "${CAN_VM_MEM:-1024}" -smp "${CAN_VM_SMP:-2}"
		-nodefaults -display none -serial stdio -no-reboot
		-kernel "$VM/vmlinuz" -initrd "$VM/initrd.cpio.gz"
		-append "console=ttyS0 quiet panic=-1 can_vm_dir=$dir"
		-virtfs "local,path=$dir,mount_tag=host0,security_model=none,id=host0"
		-virtfs "local,path=/usr,mount_tag=hostusr,security_model=none,readonly=on,id=hostusr"
		-virtfs "local,path=/etc,mount_tag=hostetc,security_model=none,readonly=on,id=hostetc")
	local qrc=0
	timeout "$tmo" qemu-system-x86_64 "${args[@]}" </dev/null 2>&1 | tr -d '\r' || qrc=${PIPESTATUS[0]}
	if [ -s "$dir/.can-vm/rc" ]; then return "$(cat "$dir/.can-vm/rc")"; fi
	[ "$qrc" = 124 ] && { echo "can-vm: guest timed out after ${tmo}s" >&2; return 124; }
	echo "can-vm: guest gave no result (qemu rc=$qrc)" >&2
	return 125
}

case "${1:-}" in
setup) setup ;;
run) shift; run "$@" ;;
*) sed -n '2,17p' "$0" >&2; exit 2 ;;
esac

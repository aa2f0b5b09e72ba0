#!/bin/sh
# run_in_guest.sh BUILD_DIR JUNIT_XML [CTEST_ARGS...] - the vcan-labelled CTests of a core
# build, inside the qemu guest of tools/can-vm.sh (or on any Linux with vcan0 up, as root).
# vcan0 gets the CAN FD MTU (the guest's /init creates it; here it is checked).
set -u
build=$1 xml=$2
shift 2
if ! ip link show vcan0 >/dev/null 2>&1; then
	ip link add dev vcan0 type vcan && ip link set vcan0 up || exit 125
fi
ip link set vcan0 mtu 72 2>/dev/null || true
ulimit -r unlimited 2>/dev/null || true
echo "in the guest: $(uname -r), $(nproc) CPUs"
ctest --test-dir "$build" -L vcan --output-on-failure --test-output-size-passed 100000 \
	--test-output-size-failed 400000 --output-junit "$xml" "$@"

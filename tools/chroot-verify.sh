#!/usr/bin/env bash
# chroot-verify.sh - check that the README commands work on a fresh Debian 12.
#
# The commands run in a freshly debootstrapped Debian 12 (bookworm) *minbase*
# chroot. Nothing is pre-installed beyond what debootstrap provides (no git,
# sudo, ca-certificates, compilers...). A missing install step in the README
# therefore cannot be hidden by packages that happen to be on the developer's
# host. The commands run as root, with a clean environment, in a clone of the
# *committed* HEAD of the repository (uncommitted changes are not tested).
#
# Usage (as root; the host needs debootstrap, git, util-linux, coreutils):
#   tools/chroot-verify.sh create [--fresh] [DIR]
#       Without --fresh: debootstrap --variant=minbase bookworm into DIR
#       (skipped if DIR/etc/debian_version exists), then copy the host's apt
#       sources (/etc/apt/sources.list, /etc/apt/sources.list.d/*.list and
#       *.sources) and /etc/resolv.conf into it, write /etc/hosts and
#       /etc/hostname. The first time, also save a pristine copy as DIR.tar.
#       With --fresh: throw DIR away and restore it from DIR.tar (creating
#       DIR and DIR.tar first if there is no tarball yet). Fast.
#   tools/chroot-verify.sh run [-f] [-d DIR] [-t SECS] [--] CMD...
#       Clone the repository (committed HEAD) into DIR/root/maglev_bench,
#       replacing an older clone, mount /proc, /sys, /dev, /dev/pts and tmpfs
#       /dev/shm and /run inside DIR, and run
#         chroot DIR /usr/bin/env -i HOME=/root PATH=... TERM=dumb \
#           bash -lc 'cd /root/maglev_bench && CMD'
#       under a timeout (default 3600 s), in its own UTS namespace with the
#       hostname "maglev-chroot". The words of CMD are joined with spaces and
#       interpreted by bash inside the chroot, so quote accordingly. Every
#       process left inside the chroot is killed and everything is unmounted
#       afterwards, also on failure, timeout or Ctrl-C. Exits with CMD's exit
#       status (124 on timeout). -f restores DIR from DIR.tar first
#       (same as "create --fresh"), so the run starts from a pristine system.
#       State (installed packages, ~/.bashrc ...) otherwise persists between
#       runs, so a multi-step README can be run step by step.
#   tools/chroot-verify.sh destroy [--all] [DIR]
#       Kill processes left in DIR, unmount leftovers, rm -rf DIR.
#       --all also removes the pristine tarball DIR.tar.
#
# DIR defaults to $MAGLEV_CHROOT or /var/tmp/maglev-chroot.
# Environment:
#   MAGLEV_REPO    what to clone (default: the git repository containing this
#                  script). Any "git clone" source; must have a commit.
#   MAGLEV_MIRROR  Debian mirror for debootstrap (default http://deb.debian.org/debian)
#   MAGLEV_CHROOT  default DIR.
#   MAGLEV_HOST_CA=0  do not copy the host's /usr/local/share/ca-certificates/*.crt
#                  into the chroot before "run" (by default they are copied, so
#                  HTTPS works behind a TLS-intercepting proxy once the commands
#                  have installed ca-certificates; nothing else is affected).
#
# Examples:
#   sudo tools/chroot-verify.sh create
#   sudo tools/chroot-verify.sh run -f -t 7200 'bash -x docs/install-steps.sh'
#   sudo tools/chroot-verify.sh run 'apt-get update && apt-get install -y git'

set -euo pipefail

readonly SUITE=bookworm
readonly CHROOT_HOSTNAME=maglev-chroot
readonly CLONE_PATH=/root/maglev_bench
readonly CHROOT_PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin
readonly DEFAULT_DIR=${MAGLEV_CHROOT:-/var/tmp/maglev-chroot}
readonly MIRROR=${MAGLEV_MIRROR:-http://deb.debian.org/debian}
SCRIPT_DIR=$(cd -- "$(dirname -- "${BASH_SOURCE[0]}")" && pwd)
readonly SCRIPT_DIR
readonly PROG=${0##*/}

# State used by the cleanup traps of "run".
DIR=
MOUNTED=()   # mount points created by us, in mount order
CHILD=       # pid of the running command (timeout wrapper)

log() { printf '%s: %s\n' "$PROG" "$*" >&2; }
die() { log "error: $*"; exit 2; }

usage() {
    sed -n '2,/^$/{s/^# \{0,1\}//;p}' "${BASH_SOURCE[0]}" >&2
    exit 2
}

need_root() { [[ $(id -u) -eq 0 ]] || die "must be run as root"; }

# Canonical absolute DIR; refuse things that would be dangerous to rm -rf.
set_dir() {
    local d=${1:-$DEFAULT_DIR}
    [[ $d =~ ^[^[:space:]]+$ ]] || die "DIR must not contain whitespace: '$d'"
    d=$(realpath -m -- "$d")
    case $d in
        / | /bin | /boot | /dev | /etc | /home | /lib* | /proc | /root | /run | \
        /sbin | /srv | /sys | /tmp | /usr | /var | /var/tmp | /work)
            die "refusing to use '$d' as chroot directory" ;;
    esac
    DIR=$d
}

# Serialise operations on the same DIR.
lock_dir() {
    mkdir -p -- "$(dirname -- "$DIR")"
    exec 9>"$DIR.lock"
    flock -n 9 || die "another $PROG is using $DIR (lock $DIR.lock)"
}

# Mount points at or below $1, deepest first.
mounts_under() {
    findmnt -rn -o TARGET | awk -v d="$1" '$0 == d || index($0, d "/") == 1' | sort -r
}

# Kill every process whose root directory is (inside) $1.
kill_chroot_procs() {
    local root=$1 sig p r found
    for sig in TERM TERM TERM KILL KILL; do
        found=
        for p in /proc/[0-9]*; do
            r=$(readlink "$p/root" 2>/dev/null) || continue
            if [[ $r == "$root" || $r == "$root"/* ]]; then
                found=1
                kill "-$sig" "${p#/proc/}" 2>/dev/null || true
            fi
        done
        [[ -n $found ]] || return 0
        log "sent SIG$sig to processes left in the chroot"
        for _ in 1 2 3 4 5 6 7 8 9 10; do
            sleep 0.2
            found=
            for p in /proc/[0-9]*; do
                r=$(readlink "$p/root" 2>/dev/null) || continue
                [[ $r == "$root" || $r == "$root"/* ]] && { found=1; break; }
            done
            [[ -n $found ]] || return 0
        done
    done
    log "warning: some processes in $root could not be killed"
}

umount_one() {
    local m=$1 i
    for i in 1 2 3 4 5; do
        umount -- "$m" 2>/dev/null && return 0
        mountpoint -q -- "$m" || return 0
        sleep 0.5
    done
    log "warning: $m busy, detaching it lazily"
    umount -l -- "$m"
}

# Unmount everything at or below $1 (our own mounts first, in reverse order,
# then anything the command may have mounted inside the chroot).
umount_all() {
    local root=$1 i m
    for ((i = ${#MOUNTED[@]} - 1; i >= 0; i--)); do
        m=${MOUNTED[i]}
        # Something mounted on top of ours must go first.
        while read -r sub; do
            [[ -n $sub && $sub != "$m" ]] && umount_one "$sub"
        done < <(mounts_under "$m")
        mountpoint -q -- "$m" && umount_one "$m"
    done
    MOUNTED=()
    while read -r m; do
        [[ -n $m ]] && umount_one "$m"
    done < <(mounts_under "$root")
    if [[ -n $(mounts_under "$root") ]]; then
        log "error: mounts left behind:"
        mounts_under "$root" >&2
        return 1
    fi
}

# Kill left-over processes and unmount; safe to call repeatedly.
teardown() {
    [[ -n $DIR && -d $DIR ]] || return 0
    kill_chroot_procs "$DIR"
    umount_all "$DIR"
}

# mount "$@" on the last argument, then cut it off from mount propagation so
# nothing we mount or unmount below it can reach the host (or vice versa).
do_mount() {
    local target=${!#}
    mount "$@"
    MOUNTED+=("$target")
    mount --make-private -- "$target"
}

copy_host_config() {
    local root=$1 f
    # apt sources: same mirrors as the host. Only files apt actually reads.
    rm -f -- "$root/etc/apt/sources.list"
    if [[ -f /etc/apt/sources.list ]]; then
        cp -L -- /etc/apt/sources.list "$root/etc/apt/sources.list"
    fi
    mkdir -p -- "$root/etc/apt/sources.list.d"
    for f in /etc/apt/sources.list.d/*.list /etc/apt/sources.list.d/*.sources; do
        [[ -f $f ]] || continue
        cp -L -- "$f" "$root/etc/apt/sources.list.d/"
        if grep -Eq '^[^#]*(https?|ftp)://' "$f" &&
           grep -E '^[^#]*(https?|ftp)://' "$f" | grep -Evq 'debian\.org'; then
            log "warning: $f (copied) uses a non-Debian repository"
        fi
    done
    [[ -f $root/etc/apt/sources.list || -n $(ls -A "$root/etc/apt/sources.list.d") ]] ||
        die "host has no apt sources to copy"
    refresh_resolv_conf "$root"
    cat >"$root/etc/hosts" <<EOF
127.0.0.1	localhost
127.0.1.1	$CHROOT_HOSTNAME
::1	localhost ip6-localhost ip6-loopback
ff02::1	ip6-allnodes
ff02::2	ip6-allrouters
EOF
    echo "$CHROOT_HOSTNAME" >"$root/etc/hostname"
}

refresh_resolv_conf() {
    rm -f -- "$1/etc/resolv.conf"
    cp -L -- /etc/resolv.conf "$1/etc/resolv.conf"
}

# Local CA certificates of the host (e.g. of a TLS-intercepting proxy) go to
# the chroot's /usr/local/share/ca-certificates. That installs nothing: they
# only become trusted if the commands install ca-certificates themselves
# (its postinst runs update-ca-certificates, which picks them up).
copy_host_cas() {
    local root=$1 f n=0
    [[ ${MAGLEV_HOST_CA:-1} != 0 ]] || return 0
    for f in /usr/local/share/ca-certificates/*.crt; do
        [[ -f $f ]] || continue
        mkdir -p -- "$root/usr/local/share/ca-certificates"
        cp -L -- "$f" "$root/usr/local/share/ca-certificates/"
        n=$((n + 1))
    done
    [[ $n -eq 0 ]] || log "copied $n host CA certificate(s) to /usr/local/share/ca-certificates (MAGLEV_HOST_CA=0 to skip)"
}

# Refuse to delete DIR while anything is mounted in it (rm -rf would then
# descend into the host's /dev or /proc).
remove_dir() {
    teardown
    [[ -z $(mounts_under "$DIR") ]] || die "mounts remain under $DIR, not removing it"
    rm -rf --one-file-system -- "$DIR"
}

tar_opts=(--numeric-owner --xattrs --xattrs-include='*' --acls)

create_fresh() {
    local start=$SECONDS
    if [[ ! -f $DIR.tar ]]; then
        log "no pristine tarball $DIR.tar yet, creating it"
        create_bootstrap
        return
    fi
    remove_dir
    mkdir -m 755 -- "$DIR"
    tar "${tar_opts[@]}" -xpf "$DIR.tar" -C "$DIR"
    [[ -f $DIR/etc/debian_version ]] || die "bad tarball $DIR.tar"
    refresh_resolv_conf "$DIR"
    log "restored pristine $DIR from $DIR.tar in $((SECONDS - start)) s"
}

create_bootstrap() {
    local start=$SECONDS partial=$DIR.partial
    command -v debootstrap >/dev/null ||
        die "debootstrap missing: apt-get install -y debootstrap"
    if [[ -f $DIR/etc/debian_version ]]; then
        log "$DIR already exists (Debian $(cat "$DIR/etc/debian_version")), not bootstrapping"
    else
        [[ ! -e $DIR ]] || { log "removing incomplete $DIR"; remove_dir; }
        if [[ -e $partial ]]; then
            local save=$DIR
            DIR=$partial; remove_dir; DIR=$save
        fi
        log "debootstrap --variant=minbase $SUITE $partial $MIRROR"
        debootstrap --variant=minbase "$SUITE" "$partial" "$MIRROR"
        # debootstrap may leave its own mounts behind on failure/success.
        [[ -z $(mounts_under "$partial") ]] || die "debootstrap left mounts under $partial"
        copy_host_config "$partial"
        rm -rf -- "$partial"/var/cache/apt/archives/*.deb
        mv -T -- "$partial" "$DIR"
        log "bootstrapped $DIR in $((SECONDS - start)) s"
    fi
    if [[ ! -f $DIR.tar ]]; then
        start=$SECONDS
        [[ -z $(mounts_under "$DIR") ]] || die "mounts under $DIR, not saving tarball"
        [[ ! -e $DIR/root/maglev_bench ]] ||
            log "warning: $DIR has been used already; saving it as pristine anyway"
        tar "${tar_opts[@]}" -cpf "$DIR.tar.tmp" -C "$DIR" .
        mv -- "$DIR.tar.tmp" "$DIR.tar"
        log "saved pristine copy $DIR.tar ($(du -h "$DIR.tar" | cut -f1)) in $((SECONDS - start)) s"
    fi
}

cmd_create() {
    local fresh=''
    while [[ $# -gt 0 ]]; do
        case $1 in
            --fresh) fresh=1; shift ;;
            -h | --help) usage ;;
            -*) die "create: unknown option $1" ;;
            *) break ;;
        esac
    done
    [[ $# -le 1 ]] || usage
    need_root
    set_dir "${1:-}"
    lock_dir
    if [[ -n $fresh ]]; then create_fresh; else create_bootstrap; fi
}

cmd_destroy() {
    local all=''
    while [[ $# -gt 0 ]]; do
        case $1 in
            --all) all=1; shift ;;
            -h | --help) usage ;;
            -*) die "destroy: unknown option $1" ;;
            *) break ;;
        esac
    done
    [[ $# -le 1 ]] || usage
    need_root
    set_dir "${1:-}"
    lock_dir
    remove_dir
    rm -rf -- "$DIR.partial" "$DIR.tar.tmp"
    [[ -z $all ]] || rm -f -- "$DIR.tar"
    rm -f -- "$DIR.lock"
    log "destroyed $DIR${all:+ and $DIR.tar}"
}

on_exit() {
    local rc=$?
    set +e
    trap - EXIT INT TERM HUP
    if [[ -n $CHILD ]]; then
        kill -TERM "$CHILD" 2>/dev/null
        wait "$CHILD" 2>/dev/null
    fi
    if ! teardown; then
        [[ $rc -ne 0 ]] || rc=3
    fi
    exit "$rc"
}

on_signal() {
    log "caught SIG$1, cleaning up"
    exit "$2"   # runs on_exit
}

cmd_run() {
    local secs=3600 fresh='' opt repo clone_dir cmd rc start
    local OPTIND=1
    while getopts ':fd:t:h' opt; do
        case $opt in
            f) fresh=1 ;;
            d) DIR=$OPTARG ;;
            t) secs=$OPTARG ;;
            h) usage ;;
            :) die "run: -$OPTARG needs an argument" ;;
            *) die "run: unknown option -$OPTARG" ;;
        esac
    done
    shift $((OPTIND - 1))
    [[ ${1:-} != -- ]] || shift
    [[ $# -gt 0 ]] || die "run: no command given"
    [[ $secs =~ ^[0-9]+$ && $secs -gt 0 ]] || die "run: bad timeout '$secs'"
    cmd="$*"
    need_root
    command -v git >/dev/null || die "git is needed on the host"
    set_dir "$DIR"
    lock_dir

    repo=${MAGLEV_REPO:-}
    if [[ -z $repo ]]; then
        repo=$(git -C "$SCRIPT_DIR" rev-parse --show-toplevel 2>/dev/null) ||
            die "$SCRIPT_DIR is not in a git repository; set MAGLEV_REPO"
    fi
    if [[ -d $repo ]]; then
        git -C "$repo" rev-parse -q --verify HEAD >/dev/null ||
            die "$repo has no commits; only committed HEAD can be tested"
        log "testing $repo at $(git -C "$repo" log -1 --format='%h %s')"
        [[ -z $(git -C "$repo" status --porcelain 2>/dev/null) ]] ||
            log "warning: $repo has uncommitted changes; they are NOT tested"
    fi

    trap on_exit EXIT
    trap 'on_signal INT 130' INT
    trap 'on_signal TERM 143' TERM
    trap 'on_signal HUP 129' HUP

    if [[ -n $fresh ]]; then
        create_fresh
    else
        [[ -f $DIR/etc/debian_version ]] ||
            die "$DIR is not a chroot; run: $PROG create $DIR"
        teardown   # leftovers of an earlier, killed run
        refresh_resolv_conf "$DIR"
    fi

    copy_host_cas "$DIR"

    clone_dir=$DIR$CLONE_PATH
    rm -rf --one-file-system -- "$clone_dir"
    git clone -q --no-hardlinks -- "$repo" "$clone_dir"

    do_mount -t proc proc "$DIR/proc"
    do_mount -t sysfs sysfs "$DIR/sys"
    do_mount --bind /dev "$DIR/dev"
    mkdir -p -- "$DIR/dev/pts" "$DIR/dev/shm"
    do_mount --bind /dev/pts "$DIR/dev/pts"
    do_mount -t tmpfs -o mode=1777,nosuid,nodev tmpfs "$DIR/dev/shm"
    do_mount -t tmpfs -o mode=755,nosuid,nodev tmpfs "$DIR/run"
    mkdir -m 1777 -- "$DIR/run/lock"   # as systemd-tmpfiles would at boot

    log "running in $DIR (timeout ${secs}s): cd $CLONE_PATH && $cmd"
    start=$SECONDS
    exec 3<&0
    # Own UTS namespace so that `hostname` says $CHROOT_HOSTNAME. The command
    # runs in the background so that our signal traps fire at once (bash
    # defers traps while it waits for a foreground job); it keeps our stdin
    # and stays in our process group (timeout --foreground), so that it can
    # still read from a terminal. On timeout only the top process is killed;
    # all other processes left in the chroot are killed by teardown.
    # shellcheck disable=SC2016  # expanded by the inner sh
    unshare --uts -- /bin/sh -c 'hostname "$1" && shift && exec "$@"' sh \
        "$CHROOT_HOSTNAME" \
        timeout --foreground -k 30 "$secs" \
        chroot "$DIR" /usr/bin/env -i HOME=/root PATH="$CHROOT_PATH" TERM=dumb \
        bash -lc "cd $CLONE_PATH && $cmd" <&3 3<&- 9>&- &
    CHILD=$!
    rc=0
    wait "$CHILD" || rc=$?
    CHILD=
    exec 3<&-
    case $rc in
        0) log "command succeeded after $((SECONDS - start)) s" ;;
        124 | 137) log "command TIMED OUT after $((SECONDS - start)) s (exit $rc)" ;;
        *) log "command FAILED with exit status $rc after $((SECONDS - start)) s" ;;
    esac
    exit "$rc"   # on_exit tears down and keeps rc (or 3 if mounts remain)
}

main() {
    [[ $# -gt 0 ]] || usage
    local sub=$1
    shift
    case $sub in
        create) cmd_create "$@" ;;
        run) cmd_run "$@" ;;
        destroy) cmd_destroy "$@" ;;
        -h | --help | help) usage ;;
        *) die "unknown command '$sub'" ;;
    esac
}

main "$@"

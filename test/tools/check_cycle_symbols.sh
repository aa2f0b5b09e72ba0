#!/bin/sh
# check_cycle_symbols.sh OBJECT... - the objects whose code runs in the real-time cycle
# call no allocator, no lock, no blocking or printing I/O: their undefined symbols (nm -u)
# must not name any. The loop's own object may create its thread and lock memory at
# start-up (pthread_create, mlockall, sched_setscheduler, clock_nanosleep) but nothing
# else on the list. Which objects: those of the cycle's modules among the arguments (the
# build passes all of libmaglev_core's); the allocation-counting test covers the calls.
set -eu
cycle_modules="estimator controller ctl_runner ctl_goal alloc traj mbox linalg body loop field_poly plant field_rig field_table field model hw hw_sim can_proto cansock hw_socketcan rec_ring winding thermal"
# the list: include/maglev/rt_forbidden.h (the plug-in loader refuses the same), its shell
# patterns as one anchored regex
here=$(dirname "$0")
list=$(sed -n '/#define MAGLEV_RT_FORBIDDEN/,/^$/p' "$here/../../include/maglev/rt_forbidden.h" |
	grep -o '"[^"]*"' | tr -d '"' | tr -s ' \n' ' ')
[ -n "$list" ] || { echo "FAIL no list in rt_forbidden.h"; exit 1; }
forbidden="^($(printf '%s' "$list" | sed 's/^ *//; s/ *$//; s/\*/.*/g; s/ /|/g'))\$"
# start-up code in these objects that is allowed to allocate: listed per object, with why
allowed_field_poly='^(malloc|calloc|free)$'   # field_poly_build/free, start-up only
allowed_plant='^(calloc|free)$'                # plant_open/close: the field model
allowed_field_table='^(malloc|free)$'          # field_table_build/free, start-up only
allowed_ctl_runner='^(calloc|free|nanosleep|pthread_create|pthread_join|pthread_setschedparam|syscall)$'
                                             # create/destroy at start-up and shutdown; the
                                             # cycle's bounded wait is a futex (syscall), and
                                             # giving a plug-in up lowers its thread once
allowed_hw_sim=''
allowed_hw=''
allowed_loop='^(calloc|free|clock_nanosleep|mlockall|pthread_create|pthread_join)$' # loop_create/
                                             # destroy, loop_start/stop (start-up, shutdown);
                                             # the wait for the next cycle, its own
allowed_cansock='^(close|ioctl|recv|send)$'  # cansock_open's ioctl and cansock_close,
                                             # start-up/shutdown only; the cycle's send/recv
                                             # are MSG_DONTWAIT
allowed_hw_socketcan='^(nanosleep|calloc|free)$' # hw_socketcan_open (allocates, waits for
                                             # the rig), _destroy, _recover (a service thread)
fail=0
checked=0
# CTest hands the generator expression's list over as one ;-separated argument
objs=$(printf '%s\n' "$@" | tr ';' ' ')
for obj in $objs; do
	base=$(basename "$obj")
	mod=${base%%.c.o}
	mod=${mod%%.o}
	case " $cycle_modules " in *" $mod "*) ;; *) continue ;; esac
	checked=$((checked + 1))
	eval "allow=\${allowed_$mod:-}"
	syms=$(nm -u "$obj") || { echo "FAIL nm $obj"; fail=1; continue; }
	for sym in $(printf '%s\n' "$syms" | awk '{print $NF}' | sed 's/@.*//'); do
		if echo "$sym" | grep -Eq "$forbidden"; then
			if [ -n "$allow" ] && echo "$sym" | grep -Eq "$allow"; then
				continue
			fi
			echo "FAIL $base calls $sym"
			fail=1
		fi
	done
done
echo "checked $checked objects of the cycle's modules"
[ "$checked" -ge 23 ] || { echo "FAIL expected the cycle's objects"; exit 1; }
exit $fail

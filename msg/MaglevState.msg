# State of a maglev bench, from the real-time loop's latest snapshot.
# Units are SI (REP 103); poses are of maglev_platform in maglev_base (with the bench's
# frame_prefix), rotations roll, pitch, yaw about the base's X, Y, Z.

uint8 MODE_IDLE = 0        # coils off, platform resting on its landing pads
uint8 MODE_LIFTOFF = 1     # currents ramping in, then rising to the goal
uint8 MODE_HOLD = 2        # levitating, tracking goals
uint8 MODE_LANDING = 3     # controlled descent onto the pads, currents ramping out

uint32 FAULT_SENSOR = 1    # the valid gap readings no longer determine the pose
uint32 FAULT_BACKEND = 2   # the backend failed to read or write
uint32 FAULT_ESTOP = 4     # an e-stop was requested
uint32 FAULT_TRACKING = 8  # the pose error exceeded its limit
uint32 FAULT_ENVELOPE = 16 # the estimated pose left the workspace by more than its margin,
                           # or moved faster than the envelope's speed (limits.yaml)

Header header                  # stamp: when published; frame_id: the base frame
float64 loop_time_s            # the loop's clock (simulated time on the sim backend)
uint64 cycle                   # loop cycles since start
uint8 mode
string mode_name
uint32 faults                  # latched FAULT_* bits; cleared by a reset
uint32 BACKEND_SENSOR_TIMEOUT = 1  # no gap readings in time
uint32 BACKEND_AMP_TIMEOUT = 2     # the amplifiers' heartbeat stopped
uint32 BACKEND_AMP_FAULT = 4       # an amplifier reported a fault
uint32 BACKEND_BUS = 8             # bus-off, controller restart, TX timeout
uint32 BACKEND_LINK = 16           # the interface went away or down
uint32 backend_faults          # the backend's latched BACKEND_* bits (reset recovers it)

geometry_msgs/Pose pose        # estimated platform pose
geometry_msgs/Twist twist      # estimated velocity, both parts in the base frame
                               # (header.frame_id): linear, of the platform frame's origin
                               # (m/s); angular, the angular velocity vector (rad/s)
float64[3] euler_rates         # d/dt of roll, pitch, yaw (rad/s): not a vector
geometry_msgs/Wrench wrench_commanded  # what the commanded currents ask of the magnets on
                               # the controller's model at the estimated pose, gravity
                               # excluded: N and N m, base frame, about the platform's
                               # origin (0 with the coils off)
geometry_msgs/Pose goal        # the goal being tracked
float64[6] reference           # x y z (m), roll pitch yaw (rad): the trajectory now
float64[6] pose_error          # estimate minus reference, same units

# The free-vibration release (/maglev/release): axes left to the magnets alone, and how
# long until the bench holds them again by itself (the lease)
string[] released_axes         # of x y z roll pitch yaw; empty: every axis held
float64 release_left_s         # of the lease (s); 0 with none released
uint64 releases_expired        # leases that ran out (the bench held the axes again)

string[] coil_names
float64[] coil_current_a       # setpoints sent to the backend (always within limits)
float64[] coil_current_measured_a  # as the backend measured them (the sim: its amplifiers)
float64 coil_current_max_abs_a
bool currents_saturated        # the allocator had to clamp a current this cycle
float64[] coil_temperature_c   # each winding, as the core estimates it (C)
float64 coil_temperature_land_c  # a coil predicted above this lands the bench (C)

string[] sensor_names
float64[] gap_m                # latest gap readings
uint32 gap_valid_mask          # bit k: reading k is valid and used

uint64 goals_accepted          # by the node and the core
uint64 goals_rejected          # with the reason in a ROS warning
uint64 requests_refused        # levitate/land requests the loop could not act on
float64 loop_rate_hz           # measured over the last second
uint64 loop_overruns           # deadlines missed since start
float64 loop_wake_latency_max_s
# wake-up latencies of the loop thread since start, counts per bin: bin 0 below 1 us,
# bin k (1..15) from 2^(k-1) to 2^k us, bin 16 from 32.768 ms up
uint64[17] loop_wake_latency_histogram
float64 loop_cycle_time_max_s
bool realtime_scheduling       # SCHED_FIFO was granted
bool memory_locked             # mlockall succeeded

# A controller plug-in (docs/controllers.md): "" for the bench's own controller alone
string controller_plugin
bool controller_plugin_running    # it has the coils now (in hold, not taken over)
string controller_plugin_stopped  # why the bench took over from it ("" when it did not)
uint64 controller_plugin_cycles     # cycles it had the coils
uint64 controller_plugin_limited    # cycles its output was held to its authority
uint64 controller_plugin_clamped    # cycles a current it asked for was clamped to its limit
uint64 controller_plugin_takeovers  # times the bench took over from it
uint64 controller_plugin_late       # cycles its output (in its own thread) was not in time
float64 controller_plugin_time_max_s  # its longest call in its thread since selected, s (0: external, called in the cycle, not timed)
float64 controller_plugin_time_p99_s  # the 99th percentile of its calls over the last
                                      # second (controller/latency), s; NaN: none

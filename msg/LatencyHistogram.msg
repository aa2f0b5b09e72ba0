# Durations over a window, in 1 us bins (/maglev/latency: the loop thread's wake-up
# latency; /maglev/controller/latency: the plug-in's call in its thread), published at 1 Hz.
Header header
string name            # "wake_up" or the plug-in's name
float64 window_s       # the window's length (wall time)
uint64 samples         # in the window
uint64 samples_total   # since the start
float64 p50_s          # upper edge of the bin holding the median (<= 1 us above it)
float64 p99_s          # the same for the 99th percentile; NaN without samples
float64 max_s          # the largest in the window
float64 max_total_s    # the largest since the start
float64 bin_width_s    # 1e-6
uint32[] counts        # counts[k]: samples in [k, k+1) bin widths; the last bin of 1024
                       # holds everything longer; trailing empty bins are left out

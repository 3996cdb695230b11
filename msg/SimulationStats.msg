# How the simulation keeps up with its pacing, in the spirit of Gazebo's world statistics.

std_msgs/Header header            # stamp: simulated time
float64 simulated_time            # [s]
float64 wall_time                 # wall time since the simulation started [s]
float64 real_time_factor          # achieved simulated s per wall s over the last stats period [-]
float64 target_real_time_factor   # the real_time_factor parameter; 0 = as fast as possible [-]
uint64 steps                      # integration steps so far
uint64 transitions                # contact transitions so far
uint64 overruns                   # publication instants reached later than one publish period
uint64 dropped_samples            # samples not handed to DDS because the queue was full
bool keeping_up                   # no overrun and no drop in the last stats period

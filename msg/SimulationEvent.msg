# A change to the simulation as it took effect: the start, a reset, an applied command or
# parameter set, a pause or a resume. The events from a START or RESET on are enough to replay
# the run exactly (blade_sim analyze does, to recompute the undamped baseline of a recording).

uint8 START=0
uint8 RESET=1
uint8 DISC_SPEED=2
uint8 EXCITATION=3
uint8 PARAMETERS=4
uint8 PAUSE=5
uint8 RESUME=6

std_msgs/Header header   # stamp: simulated time at which it took effect; frame_id: "disc"
uint64 sequence          # number of this event since the node started (0, 1, ...); a repeat has the same
uint8 kind               # START, RESET, DISC_SPEED, EXCITATION, PARAMETERS, PAUSE or RESUME
uint64 step              # integration steps done before it took effect (0 for START and RESET)
float64 target_speed     # DISC_SPEED: target w [rad/s]; otherwise NaN
float64 ramp_time        # DISC_SPEED: duration of the change [s]; otherwise NaN
string parameters        # START, RESET, EXCITATION, PARAMETERS: every parameter in force after it, as a
                         # ROS 2 parameters YAML file; empty for DISC_SPEED, PAUSE and RESUME (unchanged)

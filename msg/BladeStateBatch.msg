# Every sample at batch.sample_rate over one batch period, so that a subscriber or a bag misses
# nothing between BladeState messages. Sample i is at header.stamp + i * sample_period.
# SI units (REP 103); meanings as in BladeState.

std_msgs/Header header                 # stamp: simulated time of the first sample; frame_id: "disc"
float64 sample_period                  # time between samples [s]
float64[] blade_displacement           # y1 [m]
float64[] blade_velocity               # dy1/dt [m/s]
float64[] damper_displacement          # y2 [m]
float64[] normal_load                  # N [N]
float64[] friction_force               # f1 [N]
uint8[] contact_state                  # BladeState.STICK, SLIP or SEPARATED
float64[] disc_speed                   # w [rad/s]
float64[] excitation_force             # Q1 [N]
float64[] undamped_blade_displacement  # y1 of the blade without damper [m]

# Every sample of the bladed disc at batch.sample_rate over one batch period, so that a
# subscriber or a bag misses nothing between BladedDiscState messages. Sample i is at
# header.stamp + i * sample_period. SI units (REP 103); meanings as in BladedDiscState.
# The per-sector arrays hold sample by sample, N elements each: sample i, sector j is element
# i * blades + j. disc_speed has one element per sample.

std_msgs/Header header                   # stamp: simulated time of the first sample; frame_id: "disc"
float64 sample_period                    # time between samples [s]
uint32 blades                            # N, the sectors per sample
float64[] disc_speed                     # w [rad/s], per sample
float64[] blade_displacement             # y1_j [m]
float64[] blade_velocity                 # dy1_j/dt [m/s]
float64[] damper_displacement            # y2_j [m]
float64[] normal_load                    # N_j [N]
float64[] friction_force_a               # f_A,j [N]
float64[] friction_force_b               # f_B,j [N]
uint8[] contact_state_a                  # BladedDiscState.STICK, SLIP or SEPARATED
uint8[] contact_state_b                  # BladedDiscState.STICK, SLIP or SEPARATED
float64[] excitation_force               # Q_j [N]
float64[] undamped_blade_displacement    # y1_j of the disc without dampers [m]
float64[] undamped_blade_velocity        # its velocity [m/s]

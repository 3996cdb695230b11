# One sample of the blade-damper simulation, all values consistent at one instant.
# SI units (REP 103). Displacements and velocities are relative to the rotating disc, in its
# tangential direction y (paper Fig. 1-2); the normal load acts in the radial direction z.

# Contact states of the Jenkins friction element (paper eq. 7, Fig. 4).
uint8 STICK=0
uint8 SLIP=1
uint8 SEPARATED=2

std_msgs/Header header               # stamp: simulated time; frame_id: "disc"
float64 blade_displacement           # y1 [m]
float64 blade_velocity               # dy1/dt [m/s]
float64 damper_displacement          # y2 [m]
float64 damper_velocity              # dy2/dt [m/s]
float64 relative_displacement        # y1 - y2 [m]
float64 normal_load                  # N = m3 (l2 w^2 - 2 w dy2/dt) [N] (eq. 5)
float64 friction_force               # f1 = kd (y1 - yb) [N] (eq. 7)
uint8 contact_state                  # STICK, SLIP or SEPARATED
float64 disc_speed                   # w [rad/s]
float64 disc_acceleration            # alpha = dw/dt [rad/s^2]
float64 excitation_force             # Q1 [N]
float64 undamped_blade_displacement  # y1 of the blade without damper [m] (NaN if the baseline is off)

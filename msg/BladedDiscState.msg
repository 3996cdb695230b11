# One sample of the bladed disc (disc.blades >= 2), all values consistent at one instant.
# SI units (REP 103). Displacements and velocities are relative to the rotating disc, in its
# tangential direction y; the normal loads act in the radial direction z.
# Element j of each array is sector j: blade j, damper j (between blade j and blade j+1, mod N)
# and damper j's two contacts, A (with blade j) and B (with blade j+1). Every array has N
# elements.

# Contact states of the Jenkins friction elements (as BladeState's).
uint8 STICK=0
uint8 SLIP=1
uint8 SEPARATED=2

std_msgs/Header header                   # stamp: simulated time; frame_id: "disc"
float64 disc_speed                       # w [rad/s]
float64 disc_acceleration                # alpha = dw/dt [rad/s^2]
float64[] blade_displacement             # y1_j [m]
float64[] blade_velocity                 # dy1_j/dt [m/s]
float64[] damper_displacement            # y2_j [m]
float64[] damper_velocity                # dy2_j/dt [m/s]
float64[] normal_load                    # N_j = m3 (l2 w^2 - 2 w dy2_j/dt) [N], half on each contact
float64[] friction_force_a               # f_A,j: contact A (damper j on blade j) [N]
float64[] friction_force_b               # f_B,j: contact B (damper j on blade j+1) [N]
uint8[] contact_state_a                  # STICK, SLIP or SEPARATED
uint8[] contact_state_b                  # STICK, SLIP or SEPARATED
float64[] excitation_force               # Q_j = F0 sin(psi + 2 pi n j / N) [N]
float64[] undamped_blade_displacement    # y1_j of the disc without dampers [m] (NaN if the baseline is off)
float64[] undamped_blade_velocity        # its velocity [m/s] (NaN if the baseline is off)

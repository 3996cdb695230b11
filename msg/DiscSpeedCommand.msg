# Move the disc from its current speed and acceleration to a target speed, with the paper's
# cosine-shaped acceleration (Section 3) over the ramp time.

float64 target_speed   # target w [rad/s], 0 <= target_speed <= disc.max_speed
float64 ramp_time      # duration of the change [s], > 0; 0 uses the parameter disc.ramp_time

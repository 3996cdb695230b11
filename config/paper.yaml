# The paper's default configuration of blade_dynamics, as a ROS 2 parameters file.
#
# Paper: "Dynamics of a Turbine Blade with an Under-Platform Damper Considering the Bladed
# Disc's Rotation" (shared/paper/). Every value equals `Parameters::default()` (checked by
# tests/config.rs); `blade_sim params` lists the same parameters with their rules.
#
# Use:
#   blade_sim run --params config/paper.yaml                      # the paper's run
#   blade_sim run --params config/paper.yaml -p damper.mass:=0.04 # with an override
#   ros2 run ... --ros-args --params-file config/paper.yaml       # later, for the ROS 2 node
#
# Section `/**` addresses every node; use `blade_node:` (or `/ns/blade_node:`) to address one.
# Each comment gives the unit in brackets ([-]: dimensionless or not a number) and the source.
# Doubles are written with a decimal point so that ROS 2 types them as double, not integer.
/**:
  ros__parameters:
    real_time_factor: 1.0           # [-] simulated s per wall s (0: as fast as possible); ROS 2 node, not in the paper
    publish_rate: 100.0             # [Hz] rate of state, joint_states, contact_wrench (simulated time); not in the paper
    publish_clock: true             # [-] publish /clock with the simulated time; not in the paper
    stats_rate: 1.0                 # [Hz] rate of the stats topic (wall time); not in the paper
    batch:
      enabled: true                 # [-] publish state_batch (every sample, lossless); not in the paper
      sample_rate: 10000.0          # [Hz] samples per simulated second in state_batch; not in the paper
      period: 0.01                  # [s] simulated time per state_batch message; not in the paper
    blade:
      mass: 0.5                     # [kg] equivalent blade mass m1; Table 1
      stiffness: 4.0e+5             # [N/m] blade vibrational stiffness k1; Table 1
      damping: 1.0                  # [N s/m] blade linear damping c1; Table 1
      radius: 0.01                  # [m] rotation radius of the platform l1; Table 1, eq. 4
    damper:
      equivalent_mass: 0.059        # [kg] equivalent mass of damper and elastic beam m2; Table 5 (= m3 + 0.009, Table 4)
      mass: 0.05                    # [kg] damper mass m3 pressing on the platform, must be < m2; Table 5, eq. 5
      stiffness: 8.0e+5             # [N/m] damper vibrational stiffness k2; Tables 4 and 6 (Table 5 sweeps 6e5..1e6)
      damping: 1.0                  # [N s/m] damper linear damping c2; Table 1
      radius: 0.01                  # [m] rotation radius of the damper l2; Table 1, eq. 4 and 6
    contact:
      stiffness: 1.0e+6             # [N/m] contact stiffness kd of the Jenkins element; Table 1, eq. 7
      friction_coefficient: 0.2     # [-] coefficient of kinetic friction mu; Table 1
      coriolis: true                # [-] Coriolis term in N = m3 (l2 w^2 - 2 w v2); eq. 5-6 (false: N = m3 l2 w^2)
    disc:
      profile: spin_up              # [-] spin_up (cosine spin-up from rest) or constant; Section 3
      speed: 600.0                  # [rad/s] working angular speed w0; Table 1
      spin_up_time: 3.0             # [s] spin-up from rest to w0, alpha = w0 (cos(2 pi t/3 + pi) + 1)/3; Section 3
      ramp_time: 1.0                # [s] duration of a commanded speed change; not in the paper (same cosine shape)
      max_speed: 3000.0             # [rad/s] highest accepted speed for w0 and commands; not in the paper (safety limit)
      blades: 1                     # [-] blades on the disc N; 1 is the paper's reduction to one sector (Section 2.1); N >= 2: blade_sim disc (docs/disc.md)
      coupling_stiffness: 0.0       # [N/m] blade-to-blade coupling through the disc kc; the disc only, not in the paper
      stiffness_deviations: []      # [-] blades' deviations delta_j, k1 (1 + delta_j)^2, one per blade; []: drawn from mistuning.scatter; the disc only, not in the paper
    excitation:
      amplitude: 400.0              # [N] excitation amplitude F0; Tables 4 and 5 (Table 6 sweeps 200..800)
      phase: paper                  # [-] paper: Q1 = F0 sin(EO w(t) t), Table 1 literally; integrated: F0 sin(EO theta(t))
      engine_order: 1.0             # [-] engine order EO, excitations per revolution; Table 1 (Q1 = F0 sin(w(t) t))
      nodal_diameter: -1            # [-] forcing's nodal diameter n on the disc, blade j at phase 2 pi n j / N; -1: EO mod N; the disc only, not in the paper
    integration:
      step: 2.0e-5                  # [s] fixed RK4 step h; Section 3 (RK4), value from the README convergence study
      event_tolerance: 1.0e-12      # [s] width to which stick/slip transitions are bisected; Section 2.3.2
      output_every: 1               # [-] keep every n-th step in timeseries.csv (integer >= 1); not in the paper
      energy_account: false         # [-] keep the energy account (input, dissipation by c1, c2, friction) and report the balance; not in the paper (a check; slower)
    simulation:
      duration: 10.0                # [s] simulated duration of `blade_sim run`; Section 3 (spin-up, then steady state)
      baseline: true                # [-] also integrate the undamped blade y1'; eq. 8-10 (reduction rates)
    record:
      enabled: false                # [-] record every topic to a rosbag2 (MCAP) directory; not in the paper (blade_node --record DIR sets it)
      path: ""                      # [-] bag directory of the next recording, relative to blade_node --record-dir (default: the working directory), which must not exist; empty: blade_node_YYYY_MM_DD-HH_MM_SS; not in the paper
      every_step: false             # [-] record every integration step on state_batch, not every batch.sample_rate sample; not in the paper
      max_size: 4294967296          # [B] the recording ends cleanly before its messages pass this size (4 GiB; 0: no limit); not in the paper
      max_total_size: 17179869184   # [B] all recordings of this node since it started, together (16 GiB; 0: no limit); not in the paper
    control:
      read_only: false              # [-] publish only: no command topics, no control services, parameter sets refused; not in the paper
    mistuning:
      scatter: 0.0                  # [-] standard deviation of the blades' deviations delta, k1 (1 + delta)^2 (and of kd, mu on a fleet node); 0: tuned; not in the paper
      seed: 0                       # [-] seed of the scatter (integer >= 0); not in the paper
      blade: 0                      # [-] index of this blade on the disc (integer >= 0); not in the paper

# 4.8 MW benchmark wind turbine (Odgaard, Stoustrup & Kinnaert, IEEE TCST 2013),
# as used in thesis chapter 4 (Table 4-4, l.2236; model l.1768-1800).
# Units are SI except where the thesis states degrees (keys ending in _deg),
# which are converted to radians once, on load.

rotor:
  radius: 57.5            # R [m], Table 4-4
  air_density: 1.225      # rho [kg/m^3], Table 4-4
  # Geometry for wind shear / tower shadow (eq. GrindEQ__4-27_, Dolan & Lehn 2006).
  # Not given by the thesis or the benchmark: chosen values, see docs/notes/plant.md.
  hub_height: 90.0        # H [m]
  tower_radius: 2.0       # a [m], tower radius at the height of the blade tips
  tower_distance: 6.0     # x [m], rotor plane to tower axis

# Cp fit of eq. Equation_4_/Equation_6_: C1..C6 from the thesis (l.511),
# C7 = 0.08, C8 = 0.035 the standard values of this fit.
cp_coefficients: [0.5176, 116.0, 0.4, 5.0, 21.0, 0.0068, 0.08, 0.035]

drivetrain:               # eq. GrindEQ__4-7_
  J_r: 55.0e+6             # rotor inertia [kg m^2]
  J_g: 390.0              # generator inertia [kg m^2]
  K_ls: 2.7e+9             # low-speed shaft stiffness [N m/rad]
  D_ls: 775.49            # low-speed shaft damping [N m s/rad]
  B_r: 7.11               # rotor viscous friction [N m s/rad] (benchmark)
  B_g: 45.6               # generator viscous friction [N m s/rad] (benchmark; Table 4-4 prints 46.6)
  N_gb: 95.0              # gearbox ratio
  eta_dt: 0.97            # drivetrain efficiency

generator:                # eq. GrindEQ__4-9_ and P_g = eta_g T_g omega_g
  alpha_gc: 50.0          # converter bandwidth [rad/s]
  eta_g: 0.98             # generator efficiency
  P_r: 4.8e+6              # rated power [W]
  omega_nom: 162.0        # nominal generator speed [rad/s]
  k_opt_table: 1.2171     # K_opt as printed in Table 4-4 (kept for reference only)

pitch:                    # eq. GrindEQ__4-6_, Remark 4-2
  omega_n: 11.11          # [rad/s] fault-free, Table 4-FF2
  zeta: 0.6               # fault-free damping ratio
  beta_min_deg: -3.0
  beta_max_deg: 90.0
  rate_max_deg_s: 8.0
  realisation: physical   # angle and rate continuous across a pitch fault (windftc_plant.pitch)

sensors:                  # Gaussian noise std. dev. (Odgaard et al. 2013)
  sigma_beta_deg: 0.2
  sigma_omega_r: 0.025    # [rad/s]
  sigma_omega_g: 0.05     # [rad/s]
  sigma_tau_g: 90.0       # [N m]
  sigma_p_g: 1000.0       # [W]
  sigma_v_w: 0.5          # [m/s] not in the benchmark: chosen (nacelle anemometer)

# Generator torque controller (windftc_control.torque), seed l.1800-1808 and
# Table 4-4.  Region II: K_opt*omega_g^2; region III: p_rated/(eta_g*omega_g).
# Keys, units and ranges: TORQUE_PARAMS in windftc_control/schemas.py.
# k_opt (on GENERATOR speed, Table 4-4), p_rated, eta_g, omega_nom: the turbine file's, their
# one home; a value here would override them for this controller.
omega_delta: 15.0        # rad/s, leave region III below omega_nom - omega_delta (and fine pitch)
beta_fine_deg: 0.0       # fine pitch
beta_active_deg: 0.5     # mean pitch above fine pitch + this = pitch active (region III)
t_blend: 1.0             # s, region weight ramps 0 <-> 1 in this time
tau_min: 0.0             # N*m
tau_max: 36000.0         # N*m, ~1.2 x rated torque P_r/(eta_g*omega_nom) = 30.2 kN*m
tau_rate_max: 20000.0    # N*m/s
omega_min: 10.0          # rad/s, floor of omega in P/omega
dt: 0.01                 # s
# Speed filter + drivetrain damper (not in the seed; see torque.py).  On the raw speed the
# region-III law P_r/(eta_g*omega_g) is a negative damper (-T/omega = -187 N*m*s/rad) that
# destabilises the shaft torsional mode (28.16 rad/s, zeta ~4e-6) at 14..20 m/s.
speed_filter_freq: 5.0   # rad/s, 2nd-order low-pass of omega_g for both laws + region logic (0 = off);
                         # 5.6x below the mode: |H| = 0.033 there, phase past -90 deg
speed_filter_zeta: 0.7   # damping ratio of that low-pass
dtd_gain: 300.0          # N*m*s/rad, drivetrain damper dtd_gain*BP(s)*omega_g (0 = off); ~0.8 of it
                         # acts after the 50 rad/s converter lag: mode decays at ~0.4-0.6 1/s
dtd_freq: 28.2           # rad/s, band-pass centre = torsional mode sqrt(K_ls*(1/J_r + eta_dt/(N^2 J_g)))
dtd_zeta: 0.2            # band-pass damping ratio (zero DC gain: steady state unchanged)

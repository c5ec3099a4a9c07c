# fault_diagnoser (issue 12): model-based FDI of F5-F8 and active accommodation.
# Validated by windftc_control.diagnoser.DIAGNOSER_PARAMS (unknown keys are errors).
# The actuator/drivetrain/converter MODELS (omega_n0, zeta0, alpha_gc, J_r, J_g,
# N_gb, eta_dt, eta_g, B_r, B_g, radius, air_density, Cp fit) and the sensor noise
# statistics (sigma_beta_deg, sigma_tau_g, sigma_omega_g, sigma_p_g) come from the
# scenario's turbine file; only the test parameters are set here.
#
# Noise statistics the thresholds are built from (Odgaard et al. 2013 sensor noise):
#   pitch sensors sigma = 0.2 deg -> per-sample r^2/sigma^2 has mean 1, and its
#   EWMA (alpha_pitch = 0.01) std sqrt(2a/(2-a)) = 0.100; k_pitch = 2.5 is
#   15 std above the noise mean.  Measured fault-free maximum of the nominal
#   statistic (min over the two sensors of a blade): see docs/fdi.md.
#   converter (F8): tau_g,m (sigma 90 N*m) and P_g,m / (eta_g omega_g,m) (sigma ~ 11 N*m
#   near rated from sigma_p_g = 1 kW and sigma_omega_g = 0.05 rad/s) are two torque
#   sensors.  Fast path: CUSUM (drift 1.5, level 8 sigmas) of the structured power
#   residual (the smaller of the two encoders' when they agree in sign: an encoder
#   fault moves one only), or of tau_g,m's when it is the quieter (benchmark noise).  Slow path and offset estimate: EWMA (alpha_conv = 0.02)
#   of the inverse-variance mean residual, threshold k_conv = 6 of its std (~5 N*m
#   near rated; the benchmark offset is 100 N*m).
#   friction factor estimate (tau_dt = 5 s, two EWMA stages): fault-free
#   excursions measured below thr_friction; see docs/fdi.md.
wind_factor: 0.9908       # azimuth mean of the Dolan & Lehn shear + tower-shadow factor (plant notes)
n_grid: 4
alpha_pitch: 0.01
k_pitch: 2.5
r2_cap: 400.0
n_pitch: 20
n_iso: 50
tau_dt: 5.0
thr_friction: 0.2
n_dt: 100
min_friction_torque: 1.0e+5
alpha_conv: 0.02
k_conv: 6.0
n_conv: 5
n_release: 300
n_warmup: 500
accommodate_pitch: false
accommodate_converter: false
alpha_glr: 0.002
k_glr: 0.3
cusum_drift_conv: 1.5
cusum_h_conv: 8.0       # >= 2e11 samples between false alarms per side (Siegmund); 5 gave one in 2.2e6 (issue 18)
omega_g_min: 10.0
h_llr: 25.0              # bank LLR CUSUM level: >= exp(25)/24 = 3e9 samples between false alarms per turbine
h_iso: 10.0              # F5 vs F6: latched at a log-likelihood lead of 10 (22000 : 1)
h_back: 10.0             # fault over when the nominal model leads by 10 (reverse CUSUM)
alpha_pair: 0.05
k_consistent: 4.0

# Collective pitch controller (windftc_control.pitch), seed Table 4-5 (l.2256).
# Gains are in DEGREES of pitch per rad/s of GENERATOR speed error
# e = omega_g - omega_nom (stable sign, see pitch.py) and hold at dt below
# (the benchmark's 0.01 s); they are converted once to SI at load.
# Keys, units, ranges and docs: one schema per law in windftc_control/schemas.py
# (kp/ki/kd in [-500, 500] deg/(rad/s); delta, mu in (0, 2]; gamma in [0, 1];
# upsilon integer; optional operator keys method, integral_method,
# derivative_method, memory, time_unit, wb, wh, N; pi: optional t_track).
dt: 0.01                 # s, sample time at which the gains hold
# omega_nom, beta_min_deg, beta_max_deg, rate_max_deg_s: the turbine file's (Table 4-4,
# Remark 4-2), their one home; a value here would override them for this controller.
beta_fine_deg: 0.0       # region II parking pitch (Cp max of Equation_4_ at beta = 0)
gain_unit: deg          # must be deg: the schema's file unit of kp/ki/kd
# presets: per-law gains {pi: {kp, ki}, fopid: {..}, em_fopid: {..}}. None here: each law
# runs with Table 4-5 (l.2256), whose one home is the schema defaults in
# windftc_control/schemas.py (pi 4.0/1.0, Odgaard et al. 2013; DWPFA-FOPID; DWPFA-EM-FOPID,
# eq. GrindEQ__4-25_). A preset given here wins; `windftc tune` writes one.
presets: {}

# Thesis chapter 6, section 6.4 (seed l.3150-3250): 1.5 MW DFIG (Table 6-1) under
# FTSMC rotor-current control with the algebraic state estimator (O1, eq. 6-45)
# and the eq. 6-49 stator-side reconstruction; 50 s of wind with mean 5.3 m/s in
# 3.7-6.7 m/s (seeded, windftc_plant.dfig_plant.ch6_wind_profile; file mean 5.32).
# F3 rotor-current sensor faults on the seed's windows (i_dr 25-35 s; i_qr 15-20 s
# and 35-45 s); the seed gives no fault kind: the kinds/sizes are chosen here
# (docs/ch6.md).  Lumped uncertainty d = 50 % f + 50 % h u (eq. 6-14) on the plant.
# The diagram runs at the current-loop rate 5 kHz (dt = 2e-4 s); the speed loop at
# 100 Hz inside it.
name: thesis_ch6_ase
description: >-
  1.5 MW DFIG, 50 s, FTSMC current + speed control, ASE observer, F3 rotor-current
  sensor faults of section 6.4, d = 50 % f + 50 % h u.
diagram: ch6
duration: 50
dt: 0.0002
seed: 1
turbine: dfig_1p5mw.yaml
wind: {profile: thesis_ch6_ase_50s.csv}
plant: {model: 0, d_f: 0.5, d_h: 0.5}
# Gains: DWPFA-tuned on thesis_ch6_ase (windftc.studies.ch6.tune, 200 closed-loop runs per set,
# seed 0; windftc_control/config/tuned_ch6_{ftsmc,fsmc,speed}.yaml, docs/ch6.md "DWPFA
# tuning"); per-law current gains, so --set controllers.current.kind=fsmc gets the
# FSMC's own tuned set.  Hand gains: the schema defaults (python -m windftc.studies.ch6.tune --compare).
controllers:
  current:
    kind: ftsmc
    gains:
      ftsmc: tuned_ch6_ftsmc.yaml   # windftc.studies.ch6.tune result (docs/ch6.md)
      fsmc: tuned_ch6_fsmc.yaml
  observer: {kind: ase}
  speed: {gains: tuned_ch6_speed.yaml}
faults: []
current_faults:
  - {channel: i_qr, kind: gain, value: 0.5, start: 15, end: 20, note: "50 % loss of effectiveness"}
  - {channel: i_dr, kind: bias, value: 300, start: 25, end: 35, note: "+300 A offset (~0.1 pu)"}
  - {channel: i_qr, kind: stuck, value: -1000, start: 35, end: 45, note: "stuck outside the operating range"}

# Thesis chapter 6, section 6.5 (seed l.3250-3350): 1.5 MW DFIG (Table 6-1) under
# FTSMC rotor-current control with the sliding-mode observer (O2, eq. SMO2) and the
# SMO12 reconstruction; 200 s of wind with mean 5.2 m/s in 3.8-5.8 m/s (seeded,
# windftc_plant.dfig_plant.ch6_wind_profile).  F3 windows of the seed (i_dr 35-50 s
# and 120-140 s; i_qr 15-35 s, 65-75 s and 150-170 s); kinds/sizes chosen here
# (docs/ch6.md).  d = 50 % f + 50 % h u (eq. 6-14).  5 kHz diagram, 100 Hz speed loop.
name: thesis_ch6_smo
description: >-
  1.5 MW DFIG, 200 s, FTSMC current + speed control, SMO observer, F3 rotor-current
  sensor faults of section 6.5, d = 50 % f + 50 % h u.
diagram: ch6
duration: 200
dt: 0.0002
seed: 1
turbine: dfig_1p5mw.yaml
wind: {profile: thesis_ch6_smo_200s.csv}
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
  observer: {kind: smo}
  speed: {gains: tuned_ch6_speed.yaml}
faults: []
current_faults:
  - {channel: i_qr, kind: bias, value: -250, start: 15, end: 35}
  - {channel: i_dr, kind: gain, value: 0.7, start: 35, end: 50}
  - {channel: i_qr, kind: stuck, value: -1000, start: 65, end: 75}
  - {channel: i_dr, kind: loss, start: 120, end: 140, note: "signal lost"}
  - {channel: i_qr, kind: gain, value: 1.5, start: 150, end: 170, note: "over-reading"}

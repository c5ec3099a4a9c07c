# The fault scenario of the FDI/FTC benchmark (Odgaard, Stoustrup & Kinnaert,
# IEEE TCST 21(4), 2013) as its own data file and model give it: source [A] of
# docs/seed-notes.md, FDIBenchMarkData.m ("By Peter Fogh Odgaard ... 7.11.2008"),
# lines cited as l.N.  The file's fault signals D_FaultN (l.143-160) are
# 1 - [zeros ones zeros] over Time = Ts:Ts:4400 (l.6-7), so each fault acts from
# the sample after the listed start (one Ts later than here) up to the listed end.
# The id is the thesis class the report scores against (the thesis' F1..F7, F8 =
# benchmark fault 8): benchmark 1 -> F1, 2 -> F2, 3 -> F3, 4 and 5 -> F4 (speed
# encoders), 6 -> F5, 7 -> F6, 8 -> F8, 9 -> F7.  Differences from thesis_ch4: the
# table in docs/seed-notes.md, section "odgaard2013 and thesis_ch4 (issue 18)".
name: odgaard2013
description: >-
  4.8 MW benchmark turbine as the benchmark model realises it (tf2ss pitch
  actuators, the model's sensor noise), 4400 s, the benchmark data file's nine
  faults, classes F1..F8 (F8 = benchmark fault 8, converter torque offset).
duration: 4400
dt: 0.01          # l.6 Ts=1/100
seed: 1
wind: {profile: thesis_ch4_4400s.csv, shear_tower_shadow: true}
# pitch.realisation: benchmark and the model's noise std = sqrt(file sigma)
turbine: odgaard2013_4p8mw.yaml
controllers: {pitch: {algorithm: pi}}
faults:
  # fault 5: l.136-137 Gain_Omega_r_m2=1.1, Gain_Omega_g_m1=0.9, window l.152; the encoder is
  # omega_g,m2 as in N. Laouti's copy of the file ([B]) and the paper, not [A]'s m1.
  - {id: F4, kind: sensor_gain, target: omega_r_m2, gain: 1.1, start: 1000, end: 1100}
  - {id: F4, kind: sensor_gain, target: omega_g_m2, gain: 0.9, start: 1000, end: 1100}
  # fault 4: l.135 Constant_Omega_r_m1=1.4 [rad/s], window l.150.
  - {id: F4, kind: sensor_fixed, target: omega_r_m1, value: 1.4, start: 1500, end: 1600}
  # fault 1: l.132 Constant_Beta_1_m1=5 [deg], window l.144.
  - {id: F1, kind: sensor_fixed, target: beta1_m1, value: 5.0, start: 2000, end: 2100}
  # fault 2: l.133 Gain_Beta_2_m2=1.2, window l.146.
  - {id: F2, kind: sensor_gain, target: beta2_m2, gain: 1.2, start: 2300, end: 2400}
  # fault 3: l.134 Constant_Beta_3_m1=10 [deg], window l.148.
  - {id: F3, kind: sensor_fixed, target: beta3_m1, value: 10.0, start: 2600, end: 2700}
  # fault 6 (pressure drop, actuator 2, abrupt): l.48-50 xi2=0.45, omega_n2=5.73 (the thesis'
  # Table 4-FF2 has these for high air content), model l.57, window l.154.
  - {id: F5, kind: pitch_hydraulic, target: 2, severity: 1.0, omega_nf: 5.73, zeta_f: 0.45,
     start: 2900, end: 3000}
  # fault 7 (air content, actuator 3): l.51-53 xi3=0.9, omega_n3=3.42, model l.58; window l.156:
  # zeros(1,3400/Ts), a ramp 0..2999/3000 (30 s), ones(1,40/Ts), the ramp back (30 s).
  - {id: F6, kind: pitch_air, target: 3, severity: 1.0, omega_nf: 3.42, zeta_f: 0.9,
     start: 3400, end: 3500, ramp: 30, ramp_out: 30}
  # fault 8: l.96 Constant_tau_gc=100 [N m] on the converter output, window l.158.
  - {id: F8, kind: converter_offset, value: 100.0, start: 3800, end: 3900}
  # fault 9: l.80-81 eta_dt2=.92 (from eta_dt=0.97, l.69; the drive-train model Addt2, l.83),
  # window l.160; the thesis' drivetrain class F7.
  - {id: F7, kind: drivetrain_efficiency, value: 0.92, start: 4000, end: 4200}

# The 4.8 MW turbine as the FDI/FTC benchmark's own model has it (Odgaard,
# Stoustrup & Kinnaert, IEEE TCST 2013): everything of benchmark_4p8mw.yaml
# except the pitch realisation and the sensor noise below.
# Source [A] (docs/seed-notes.md): the benchmark data file FDIBenchMarkData.m
# ("By Peter Fogh Odgaard ... 7.11.2008"), lines cited as l.N, and the model
# compiled from it (FDIBenchMark_acc.c), whose Random Number blocks take each
# sigma_* of the file as a VARIANCE: the standard deviations here are its
# square roots.
base: benchmark_4p8mw.yaml

pitch:
  # l.56-58: each actuator is tf2ss(omega_n^2, [1 2 xi omega_n omega_n^2]) (controller-
  # canonical, C = [0, omega_n^2]); the fault switches A, B, C with the state shared.
  realisation: benchmark

sensors:                  # standard deviation = sqrt(file sigma)
  sigma_beta_deg: 0.44721 # l.128 sigma_Beta=0.2 [deg^2]
  sigma_omega_r: 0.15853  # l.116 sigma_omega_r=0.004*2*pi = 0.02513 [(rad/s)^2]
  sigma_omega_g: 0.22361  # l.119 sigma_omega_g=0.05 [(rad/s)^2]
  sigma_tau_g: 9.4868     # l.122 sigma_tau_g=90 [(N m)^2]
  sigma_p_g: 31.623       # l.125 sigma_P_g=1e3 [W^2]
  sigma_v_w: 0.70711      # l.113 sigma_vm=0.5 [(m/s)^2]; its mean offset m_vw=1.5 m/s (l.112) is not modelled

# odgaard2013_4p8mw.yaml (the benchmark model's sensor noise) with the physical-state
# pitch actuators of the thesis' plant: the one difference is pitch.realisation, so that
# FDI numbers on the two files isolate the effect of the realisation (docs/fdi.md).
base: odgaard2013_4p8mw.yaml

pitch:
  realisation: physical   # angle and rate continuous across a pitch fault (windftc_plant.pitch)

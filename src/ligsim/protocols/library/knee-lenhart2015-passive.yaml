name: knee-lenhart2015-passive
description: >
  Passive flexion of the Lenhart 2015 knee (knee-lenhart2015; issue 17), as OpenSim JAM's
  passive-flexion example sets it up (jam-resources
  matlab/example/PassiveKneeFlexion/healthy/examplePassiveFlexion.m): knee flexion
  prescribed from 0 to 90 deg in 10 deg increments, the five other tibiofemoral and the six
  patellofemoral coordinates free, held by the ligaments, the cartilage contact and the
  knee-spanning muscles at the example's 2 % activation (the model's *_tone cables). No
  other load: the example's gravity is left out (see the model's import report).
units: {angle: deg}
tolerances:
  force: 0.1
  moment: 0.001
  rule: >
    Fixed from the contact model, not from a solve: the residual of a mesh contact with
    per-face layer thicknesses jumps where a casting face's ray moves to a neighbouring
    target face of another thickness, by about pressure x face area x relative thickness
    step (1 MPa x 0.5 mm^2 x 0.1 = 0.05 N), so Newton cannot go below that. Force
    tolerance 0.1 N (twice the jump); moment tolerance 0.1 N x 10 mm = 0.001 N*m (the
    lever of a face about the knee's axes).
steps:
  - name: extension
    prescribed: {knee_flex_r: 0.0}
  - name: flex
    prescribed: {knee_flex_r: 90.0}
    increments: 9

name: hinge-demo-sweep
description: >
  Flexion moment ramped to 2 N*m or 15 deg of knee flexion, whichever comes first, then
  released.
units: {angle: deg, moment: N*m}
steps:
  - name: flex
    loads: {flexion_moment: 2.0}
    increments: 20
    limit: {channel: flexion, max: 15}
  - name: release
    loads: {flexion_moment: 0.0}
    increments: 10

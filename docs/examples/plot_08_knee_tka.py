"""
Study, short: the post-TKA knee's squat (seed 001)
==================================================

The balanced post-TKA knee on the virtual knee simulator: the hip slider lowers the hip
while the quadriceps holds the 90 N ankle load, from 35° to 110° of flexion. At each frame
the tibiofemoral and patellofemoral joints settle where the ligaments, the implant contact
and the quadriceps balance. The full study (``ligsim reproduce knee-tka``) also squats the
lax specimen, fits stiffnesses and compares ultrasound strain errors with implant
malrotation; this runs the balanced squat only (the same frames as the study, so a docs
build after ``ligsim reproduce`` reuses its compiled solver from the disk cache).
"""

import matplotlib.pyplot as plt
import numpy as np

from ligsim.studies.knee_tka import flexion_grid, load_variant, squat, squat_table

model = load_variant("balanced")
result = squat(model, flexion_grid(), variant="balanced")
table = squat_table(result)
print(table[["flexion_deg", "vv_deg", "ie_deg", "ap_mm", "ml_mm", "is_mm", "quad_N"]]
      .round(2).to_string(index=False))

# %%
# Tibiofemoral kinematics (Grood–Suntay) over the squat, and the collateral ligaments'
# mean strain. These are the generic model's predictions, not measurements; the study's
# report sets them beside the paper's numbers.
kin = result.kinematics()
flexion = np.degrees(result.flexion)
fig, (ax_rot, ax_tr, ax_eps) = plt.subplots(1, 3, figsize=(10, 3.2), layout="constrained")
for name, label in (("vv_deg", "valgus"), ("ie_deg", "external")):
    ax_rot.plot(flexion, kin[name], label=label)
for name, label in (("ap_mm", "anterior"), ("ml_mm", "medial"), ("is_mm", "superior")):
    ax_tr.plot(flexion, kin[name], label=label)
for ligament in ("MCL", "LCL"):
    ax_eps.plot(flexion, 100 * result.ligament_strain(ligament), label=ligament)
ax_rot.set(xlabel="knee flexion (deg)", ylabel="rotation (deg)")
ax_tr.set(xlabel="knee flexion (deg)", ylabel="translation (mm)")
ax_eps.set(xlabel="knee flexion (deg)", ylabel="mean strain (%)")
for ax in (ax_rot, ax_tr, ax_eps):
    ax.legend()
plt.show()

# %%
# The quadriceps load that holds the ankle load grows with flexion, as the lever of the
# 90 N load about the knee grows.
plt.figure(figsize=(4, 3), layout="constrained")
plt.plot(flexion, table["quad_N"])
plt.xlabel("knee flexion (deg)")
plt.ylabel("quadriceps load (N)")
plt.show()

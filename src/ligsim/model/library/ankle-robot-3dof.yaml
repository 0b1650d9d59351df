# ankle-robot-3dof: seed 002 robot-driven ankle (GENERATED - do not edit by hand).
# Built by scripts/build_ankle_robot_model.py from ../shared/data (README section 2);
# the numbers it uses are copied with their sources into src/ligsim/studies/data/.
# Sources and assumptions of every number are in `metadata` at the end of this file.
name: ankle-robot-3dof
description: 'Robot-driven 3-DOF ankle of seed 002 (Zhang, Davies, Xie et al., IEEE TBME): tibia/fibula
  fixed, talus+calcaneus one body on three intersecting rotations R = R_aa R_ie R_dp (DP about +z, IE
  about +x, AA about -y: dorsiflexion, inversion and abduction positive for a right foot, ISB), 12 Gait2392
  passive muscles (Thelen 2003 exponential) and 7 linear tension-only ligaments. Built by scripts/build_ankle_robot_model.py;
  see metadata for every source and assumption.'
units:
  length: mm
  angle: deg
  force: N
  moment: N*m
bodies:
  tibia:
    description: Gait2392 tibia_r with the fibula
  foot:
    description: talus + calcaneus (+ navicular); Gait2392 talus_r frame, origin at the ankle centre
joints:
  tibia_weld:
    parent: ground
    child: tibia
  ankle:
    parent: tibia
    child: foot
    parent_frame:
      origin:
      - 0.0
      - -430.0
      - 0.0
    coordinates:
      aa:
        type: rotation
        axis:
        - 0.0
        - -1.0
        - 0.0
        mode: prescribed
        range:
        - -45.0
        - 45.0
      ie:
        type: rotation
        axis: x
        mode: prescribed
        range:
        - -45.0
        - 45.0
      dp:
        type: rotation
        axis: z
        mode: prescribed
        range:
        - -60.0
        - 50.0
landmarks:
  ankle_centre:
    body: tibia
    position:
    - 0.0
    - -430.0
    - 0.0
  foot_origin:
    body: foot
    position:
    - 0.0
    - 0.0
    - 0.0
  calcn_origin:
    body: foot
    position:
    - -48.77
    - -41.95
    - 7.92
elements:
  EXTDIG:
    kind: muscle
    path:
    - body: tibia
      position:
      - 28.9
      - -400.7
      - 7.2
    - body: foot
      position:
      - 43.43
      - -3.15
      - 7.82
    law:
      type: Thelen2003PassiveMuscle
      max_force: 512.0
      shape: 4.0
      eps0: 0.6
    reference_strain: 0.0
  EXTHAL:
    kind: muscle
    path:
    - body: tibia
      position:
      - 32.6
      - -398.5
      - -8.5
    - body: foot
      position:
      - 48.23
      - -3.05
      - -13.18
    law:
      type: Thelen2003PassiveMuscle
      max_force: 162.0
      shape: 4.0
      eps0: 0.6
    reference_strain: 0.0
  FLEXDIG:
    kind: muscle
    path:
    - body: tibia
      position:
      - -15.4
      - -405.1
      - -19.6
    - body: foot
      position:
      - -5.17
      - -10.45
      - -20.08
    law:
      type: Thelen2003PassiveMuscle
      max_force: 310.0
      shape: 4.0
      eps0: 0.6
    reference_strain: 0.0
  FLEXHAL:
    kind: muscle
    path:
    - body: tibia
      position:
      - -18.6
      - -407.9
      - -17.4
    - body: foot
      position:
      - -11.37
      - -14.35
      - -16.18
    law:
      type: Thelen2003PassiveMuscle
      max_force: 322.0
      shape: 4.0
      eps0: 0.6
    reference_strain: 0.0
  LATGAS:
    kind: muscle
    path:
    - body: tibia
      position:
      - -19.2
      - -25.3
      - 27.2
    - body: foot
      position:
      - -48.77
      - -10.95
      - 2.62
    law:
      type: Thelen2003PassiveMuscle
      max_force: 683.0
      shape: 4.0
      eps0: 0.6
    reference_strain: 0.0
  MEDGAS:
    kind: muscle
    path:
    - body: tibia
      position:
      - -20.9
      - -22.3
      - -23.5
    - body: foot
      position:
      - -48.77
      - -10.95
      - 2.62
    law:
      type: Thelen2003PassiveMuscle
      max_force: 1558.0
      shape: 4.0
      eps0: 0.6
    reference_strain: 0.0
  PERBREV:
    kind: muscle
    path:
    - body: tibia
      position:
      - -14.4
      - -429.5
      - 28.9
    - body: foot
      position:
      - -1.67
      - -14.95
      - 31.22
    law:
      type: Thelen2003PassiveMuscle
      max_force: 435.0
      shape: 4.0
      eps0: 0.6
    reference_strain: 0.0
  PERLONG:
    kind: muscle
    path:
    - body: tibia
      position:
      - -16.2
      - -431.9
      - 28.9
    - body: foot
      position:
      - -4.97
      - -18.95
      - 30.02
    law:
      type: Thelen2003PassiveMuscle
      max_force: 943.0
      shape: 4.0
      eps0: 0.6
    reference_strain: 0.0
  PERTERT:
    kind: muscle
    path:
    - body: tibia
      position:
      - 22.9
      - -406.9
      - 15.9
    - body: foot
      position:
      - 36.93
      - -19.15
      - 37.82
    law:
      type: Thelen2003PassiveMuscle
      max_force: 180.0
      shape: 4.0
      eps0: 0.6
    reference_strain: 0.0
  SOL:
    kind: muscle
    path:
    - body: tibia
      position:
      - -2.4
      - -153.3
      - 7.1
    - body: foot
      position:
      - -48.77
      - -10.95
      - 2.62
    law:
      type: Thelen2003PassiveMuscle
      max_force: 3549.0
      shape: 4.0
      eps0: 0.6
    reference_strain: 0.0
  TIBANT:
    kind: muscle
    path:
    - body: tibia
      position:
      - 32.9
      - -395.1
      - -17.7
    - body: foot
      position:
      - 67.83
      - -24.15
      - -22.58
    law:
      type: Thelen2003PassiveMuscle
      max_force: 905.0
      shape: 4.0
      eps0: 0.6
    reference_strain: 0.0
  TIBPOST:
    kind: muscle
    path:
    - body: tibia
      position:
      - -14.4
      - -405.1
      - -22.9
    - body: foot
      position:
      - -7.07
      - -8.55
      - -20.68
    law:
      type: Thelen2003PassiveMuscle
      max_force: 1588.0
      shape: 4.0
      eps0: 0.6
    reference_strain: 0.0
  ATaFL:
    kind: ligament
    path:
    - body: tibia
      position:
      - 0.0
      - -434.0
      - 25.5
    - body: foot
      position:
      - 15.9409
      - -13.8848
      - 13.5443
    law:
      type: LinearTensionSpring
      stiffness: 10.14
    reference_strain: 0.0
  PTaFL:
    kind: ligament
    path:
    - body: tibia
      position:
      - -19.9
      - -438.5
      - 21.0
    - body: foot
      position:
      - -29.8136
      - -17.611
      - 3.8296
    law:
      type: LinearTensionSpring
      stiffness: 2.19
    reference_strain: 0.0
  ATiTL:
    kind: ligament
    path:
    - body: tibia
      position:
      - 26.0
      - -422.0
      - -21.0
    - body: foot
      position:
      - 35.1922
      - -6.2461
      - -11.6239
    law:
      type: LinearTensionSpring
      stiffness: 7.41
    reference_strain: 0.0
  PTiTL:
    kind: ligament
    path:
    - body: tibia
      position:
      - 5.0
      - -424.0
      - -25.0
    - body: foot
      position:
      - 3.1391
      - -10.4861
      - -22.5188
    law:
      type: LinearTensionSpring
      stiffness: 14.07
    reference_strain: 0.0
  CaFL:
    kind: ligament
    path:
    - body: tibia
      position:
      - -13.0
      - -442.6
      - 24.0
    - body: foot
      position:
      - -39.7419
      - -27.1282
      - 24.0
    law:
      type: LinearTensionSpring
      stiffness: 6.08
    reference_strain: 0.0
  TiNL:
    kind: ligament
    path:
    - body: tibia
      position:
      - 26.0
      - -426.0
      - -21.0
    - body: foot
      position:
      - 56.2125
      - -23.2698
      - -30.8588
    law:
      type: LinearTensionSpring
      stiffness: 39.1
    reference_strain: 0.0
  TiCL:
    kind: ligament
    path:
    - body: tibia
      position:
      - 18.0
      - -428.0
      - -27.0
    - body: foot
      position:
      - 15.7936
      - -31.2088
      - -19.9838
    law:
      type: LinearTensionSpring
      stiffness: 5.35
    reference_strain: 0.0
metadata:
  seed: '002: Zhang M, Davies TC, Xie S et al., A Robot-Driven Computational Model for Estimating Passive
    Ankle Torque with Subject-Specific Adaptation, IEEE TBME'
  built_by: scripts/build_ankle_robot_model.py from ../shared/data (README section 2)
  base_subject: young adult male, 1.80 m, 75 kg (seed II.B)
  frames:
    convention: 'OpenSim right leg: x anterior, y superior, z lateral'
    T_tib_tal_mm:
    - 0.0
    - -430.0
    - 0.0
    source: 'opensim-org/opensim-models: Models/Gait2392_Simbody/gait2392_thelen2003muscle.osim (commit
      20a888b)'
  coordinates:
    order: aa, ie, dp listed => R = R_aa(aa) R_ie(ie) R_dp(dp), body-fixed (seed eq. 2 with the typos
      of README 2.2 corrected)
    axes: dp about +z (Gait2392 ankle axis direction, made orthogonal), ie about +x, aa about -y. With
      P = [z x y] (columns) this is R = P Rz(-aa) Ry(ie) Rx(dp) P^T of the paper's frame; the sign of
      aa is flipped so that abduction (toes lateral) is positive for a right foot (ISB, seed ref. 27)
    status: 'ASSUMPTION (README 2.2): DP to the ankle-axis direction z, IE to x, AA to y, common centre
      at the talus origin'
  assumptions:
  - 'Seed Table I ligament rows not found: ligament attachments placed as described in built_by; proximal
    nodes from AnyBody/gm-foot Seg.any shank nodes assumed to share the ankle centre as origin (TLEM2
    shank frame, axes as OpenSim)'
  - 'Distal ligament directions in the horizontal plane: textbook course of each band (Golano et al. 2010,
    seed ref. 23); horizontal and vertical components from seed Table V (DERIVED, README 2.3)'
  - 'TiCL Table V entries truncated (33.x, 31.x): male 33.5 mm, female 31.2 mm assumed (a mostly vertical
    band with real components)'
  - 'Ligament stiffness: GM-foot linear-equivalent k = F1/(eps1*L0) (README 1.3, gm_foot_ankle_ligaments.csv)
    in place of Wei et al. 2011 (not found)'
  - 'Ligament slack length = base-model neutral length (reference_strain 0 at the neutral pose): no pretension,
    no slack'
  - 'Passive muscle law: Thelen 2003 exponential (shape 4, eps0 0.6, Gait2392) in place of Hase & Yamazaki
    1997 (not found), normalised to the neutral straight-line length of the ankle-spanning segment (README
    2.4)'
  - 'Muscles: straight line from the last Gait2392 tibia_r path point to the first calcn_r path point
    (seed Table I rows match these to the mm)'
  - 'Gastrocnemii: femoral origins expressed in tibia_r at 90 deg knee flexion (seated protocol of seed
    II.C; README 2.1)'
  - Navicular rigid with talus and calcaneus (TiNL inserts on the foot body)
  - 'Coordinate ranges DP -60..50 deg, IE and AA -45..45 deg: chosen to cover the measured DP range of
    motion of seed 002 (-50 deg plantarflexion to 40 deg dorsiflexion, Discussion); the torque CLI rejects
    angles outside them'
  elements:
    EXTDIG:
      opensim_name: ext_dig_r
      tibia_point: tibia_r
      foot_point: Gait2392 calcn_r first path point + T_tal-cal
      neutral_length_mm: 35.56
      source: 'opensim-org/opensim-models: Models/Gait2392_Simbody/gait2392_thelen2003muscle.osim (commit
        20a888b)'
    EXTHAL:
      opensim_name: ext_hal_r
      tibia_point: tibia_r
      foot_point: Gait2392 calcn_r first path point + T_tal-cal
      neutral_length_mm: 38.209
      source: 'opensim-org/opensim-models: Models/Gait2392_Simbody/gait2392_thelen2003muscle.osim (commit
        20a888b)'
    FLEXDIG:
      opensim_name: flex_dig_r
      tibia_point: tibia_r
      foot_point: Gait2392 calcn_r first path point + T_tal-cal
      neutral_length_mm: 36.804
      source: 'opensim-org/opensim-models: Models/Gait2392_Simbody/gait2392_thelen2003muscle.osim (commit
        20a888b)'
    FLEXHAL:
      opensim_name: flex_hal_r
      tibia_point: tibia_r
      foot_point: Gait2392 calcn_r first path point + T_tal-cal
      neutral_length_mm: 37.18
      source: 'opensim-org/opensim-models: Models/Gait2392_Simbody/gait2392_thelen2003muscle.osim (commit
        20a888b)'
    LATGAS:
      opensim_name: lat_gas_r
      tibia_point: tibia_r (from femur_r origin, knee 90 deg flexion)
      foot_point: Gait2392 calcn_r first path point + T_tal-cal
      neutral_length_mm: 417.425
      source: 'opensim-org/opensim-models: Models/Gait2392_Simbody/gait2392_thelen2003muscle.osim (commit
        20a888b)'
    MEDGAS:
      opensim_name: med_gas_r
      tibia_point: tibia_r (from femur_r origin, knee 90 deg flexion)
      foot_point: Gait2392 calcn_r first path point + T_tal-cal
      neutral_length_mm: 420.389
      source: 'opensim-org/opensim-models: Models/Gait2392_Simbody/gait2392_thelen2003muscle.osim (commit
        20a888b)'
    PERBREV:
      opensim_name: per_brev_r
      tibia_point: tibia_r
      foot_point: Gait2392 calcn_r first path point + T_tal-cal
      neutral_length_mm: 20.153
      source: 'opensim-org/opensim-models: Models/Gait2392_Simbody/gait2392_thelen2003muscle.osim (commit
        20a888b)'
    PERLONG:
      opensim_name: per_long_r
      tibia_point: tibia_r
      foot_point: Gait2392 calcn_r first path point + T_tal-cal
      neutral_length_mm: 20.447
      source: 'opensim-org/opensim-models: Models/Gait2392_Simbody/gait2392_thelen2003muscle.osim (commit
        20a888b)'
    PERTERT:
      opensim_name: per_tert_r
      tibia_point: tibia_r
      foot_point: Gait2392 calcn_r first path point + T_tal-cal
      neutral_length_mm: 49.622
      source: 'opensim-org/opensim-models: Models/Gait2392_Simbody/gait2392_thelen2003muscle.osim (commit
        20a888b)'
    SOL:
      opensim_name: soleus_r
      tibia_point: tibia_r
      foot_point: Gait2392 calcn_r first path point + T_tal-cal
      neutral_length_mm: 291.398
      source: 'opensim-org/opensim-models: Models/Gait2392_Simbody/gait2392_thelen2003muscle.osim (commit
        20a888b)'
    TIBANT:
      opensim_name: tib_ant_r
      tibia_point: tibia_r
      foot_point: Gait2392 calcn_r first path point + T_tal-cal
      neutral_length_mm: 68.781
      source: 'opensim-org/opensim-models: Models/Gait2392_Simbody/gait2392_thelen2003muscle.osim (commit
        20a888b)'
    TIBPOST:
      opensim_name: tib_post_r
      tibia_point: tibia_r
      foot_point: Gait2392 calcn_r first path point + T_tal-cal
      neutral_length_mm: 34.316
      source: 'opensim-org/opensim-models: Models/Gait2392_Simbody/gait2392_thelen2003muscle.osim (commit
        20a888b)'
    ATaFL:
      gm_foot_name: TaloFibularAnterior
      distal_bone: talus
      base_length_mm: 22.2432
      horizontal_mm: 19.9261
      vertical_mm: 9.8848
      source: 'attachments: proximal = AnyBody/gm-foot shank node (commit 59d5710) + ankle centre; distal
        = proximal + (h*azimuth, -v); h, v solved from seed 002 Table V with G of Table II; stiffness:
        GM-foot k_lin = F1/(eps1*L0) (AnyBody/gm-foot: FootGM/LigamentProperties.any (commit 59d5710)
        ; nodes: AnyBody/gm-foot: FootGM/Seg.any (commit 59d5710))'
    PTaFL:
      gm_foot_name: TaloFibularPosterior
      distal_bone: talus
      base_length_mm: 21.8201
      horizontal_mm: 19.8268
      vertical_mm: 9.111
      source: 'attachments: proximal = AnyBody/gm-foot shank node (commit 59d5710) + ankle centre; distal
        = proximal + (h*azimuth, -v); h, v solved from seed 002 Table V with G of Table II; stiffness:
        GM-foot k_lin = F1/(eps1*L0) (AnyBody/gm-foot: FootGM/LigamentProperties.any (commit 59d5710)
        ; nodes: AnyBody/gm-foot: FootGM/Seg.any (commit 59d5710))'
    ATiTL:
      gm_foot_name: TibioTalarAnterior
      distal_bone: talus
      base_length_mm: 19.3742
      horizontal_mm: 13.1304
      vertical_mm: 14.2461
      source: 'attachments: proximal = AnyBody/gm-foot shank node (commit 59d5710) + ankle centre; distal
        = proximal + (h*azimuth, -v); h, v solved from seed 002 Table V with G of Table II; stiffness:
        GM-foot k_lin = F1/(eps1*L0) (AnyBody/gm-foot: FootGM/LigamentProperties.any (commit 59d5710)
        ; nodes: AnyBody/gm-foot: FootGM/Seg.any (commit 59d5710))'
    PTiTL:
      gm_foot_name: TibioTalarPosterior
      distal_bone: talus
      base_length_mm: 16.7753
      horizontal_mm: 3.1015
      vertical_mm: 16.4861
      source: 'attachments: proximal = AnyBody/gm-foot shank node (commit 59d5710) + ankle centre; distal
        = proximal + (h*azimuth, -v); h, v solved from seed 002 Table V with G of Table II; stiffness:
        GM-foot k_lin = F1/(eps1*L0) (AnyBody/gm-foot: FootGM/LigamentProperties.any (commit 59d5710)
        ; nodes: AnyBody/gm-foot: FootGM/Seg.any (commit 59d5710))'
    CaFL:
      gm_foot_name: CalcaneoFibular
      distal_bone: calcaneus
      base_length_mm: 30.4335
      horizontal_mm: 26.7419
      vertical_mm: 14.5282
      source: 'attachments: proximal = AnyBody/gm-foot shank node (commit 59d5710) + ankle centre; distal
        = proximal + (h*azimuth, -v); h, v solved from seed 002 Table V with G of Table II; stiffness:
        GM-foot k_lin = F1/(eps1*L0) (AnyBody/gm-foot: FootGM/LigamentProperties.any (commit 59d5710)
        ; nodes: AnyBody/gm-foot: FootGM/Seg.any (commit 59d5710))'
    TiNL:
      gm_foot_name: TibioNavicular
      distal_bone: navicular
      base_length_mm: 41.8764
      horizontal_mm: 31.7804
      vertical_mm: 27.2698
      source: 'attachments: proximal = AnyBody/gm-foot shank node (commit 59d5710) + ankle centre; distal
        = proximal + (h*azimuth, -v); h, v solved from seed 002 Table V with G of Table II; stiffness:
        GM-foot k_lin = F1/(eps1*L0) (AnyBody/gm-foot: FootGM/LigamentProperties.any (commit 59d5710)
        ; nodes: AnyBody/gm-foot: FootGM/Seg.any (commit 59d5710))'
    TiCL:
      gm_foot_name: TibioCalcaneal
      distal_bone: calcaneus (sustentaculum tali)
      base_length_mm: 34.0135
      horizontal_mm: 7.355
      vertical_mm: 33.2088
      source: 'attachments: proximal = AnyBody/gm-foot shank node (commit 59d5710) + ankle centre; distal
        = proximal + (h*azimuth, -v); h, v solved from seed 002 Table V with G of Table II; stiffness:
        GM-foot k_lin = F1/(eps1*L0) (AnyBody/gm-foot: FootGM/LigamentProperties.any (commit 59d5710)
        ; nodes: AnyBody/gm-foot: FootGM/Seg.any (commit 59d5710))'

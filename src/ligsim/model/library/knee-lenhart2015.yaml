name: knee-lenhart2015
description: 'Lenhart et al. 2015 right knee (opensim-jam-org/jam-resources lenhart2015.osim,
  Apache-2.0): 76 Blankevoort1991 ligament strands, 30 of them wrapping over ellipsoids
  and a cylinder as in OpenSim; tibiofemoral and patellofemoral cartilage contact
  as elastic foundations on the file''s meshes (the femur cartilage and the femur
  bone it is measured to are stand-ins, see vendor/opensim-jam/NOTICE); knee flexion
  prescribed, the 11 other knee coordinates free, the knee-spanning muscles at 2 %
  tone. Built by scripts/build_knee_lenhart2015_model.py.'
units:
  length: m
  angle: rad
bodies:
  pelvis: {}
  femur_r: {}
  femur_distal_r: {}
  patella_r: {}
  tibia_proximal_r: {}
  tibia_r: {}
joints:
  gnd_pelvis:
    parent: ground
    child: pelvis
    coordinates:
      pelvis_tilt:
        type: rotation
        axis:
        - 0.0
        - 0.0
        - 1.0
      pelvis_list:
        type: rotation
        axis:
        - 1.0
        - 0.0
        - 0.0
      pelvis_rot:
        type: rotation
        axis:
        - 0.0
        - 1.0
        - 0.0
      pelvis_tx:
        type: translation
        axis:
        - 1.0
        - 0.0
        - 0.0
      pelvis_ty:
        type: translation
        axis:
        - 0.0
        - 1.0
        - 0.0
        value: 0.969
      pelvis_tz:
        type: translation
        axis:
        - 0.0
        - 0.0
        - 1.0
  hip_r:
    parent: pelvis
    child: femur_r
    parent_frame:
      origin:
      - -0.06729784863619219
      - -0.08324146321207777
      - 0.09239163738773559
    coordinates:
      hip_flex_r:
        type: rotation
        axis:
        - 0.0
        - 0.0
        - 1.0
        range:
        - -1.047197551197
        - 2.617993877991
      hip_add_r:
        type: rotation
        axis:
        - 1.0
        - 0.0
        - 0.0
        range:
        - -1.047197551197
        - 1.047197551197
      hip_rot_r:
        type: rotation
        axis:
        - 0.0
        - 1.0
        - 0.0
        range:
        - -1.047197551197
        - 1.047197551197
  femur_femur_distal_r:
    parent: femur_r
    child: femur_distal_r
    parent_frame:
      origin:
      - -0.005551356437663364
      - -0.3741814363716979
      - -0.0011706232813375212
  pf_r:
    parent: femur_distal_r
    child: patella_r
    coordinates:
      pf_flex_r:
        type: rotation
        axis:
        - -0.0
        - -0.0
        - -1.0
        mode: free
        range:
        - -1.570796326795
        - 1.570796326795
        stiffness:
          law: linear
          stiffness: 0.0
      pf_rot_r:
        type: rotation
        axis:
        - 1.0
        - 0.0
        - 0.0
        mode: free
        range:
        - -1.570796326795
        - 1.570796326795
        stiffness:
          law: linear
          stiffness: 0.0
      pf_tilt_r:
        type: rotation
        axis:
        - 0.0
        - 1.0
        - 0.0
        mode: free
        range:
        - -0.872664625997
        - 0.872664625997
        stiffness:
          law: linear
          stiffness: 0.0
      pf_tx_r:
        type: translation
        axis:
        - 1.0
        - 0.0
        - 0.0
        mode: free
        value: 0.053
        range:
        - -0.2
        - 0.2
        stiffness:
          law: linear
          stiffness: 0.0
      pf_ty_r:
        type: translation
        axis:
        - 0.0
        - 1.0
        - 0.0
        mode: free
        value: 0.005
        range:
        - -0.2
        - 0.2
        stiffness:
          law: linear
          stiffness: 0.0
      pf_tz_r:
        type: translation
        axis:
        - 0.0
        - 0.0
        - 1.0
        mode: free
        value: 0.004
        range:
        - -0.2
        - 0.2
        stiffness:
          law: linear
          stiffness: 0.0
  knee_r:
    parent: femur_distal_r
    child: tibia_proximal_r
    coordinates:
      knee_flex_r:
        type: rotation
        axis:
        - -0.0
        - -0.0
        - -1.0
        mode: prescribed
        range:
        - -0.174532925199433
        - 2.79252680319093
        stiffness:
          law: linear
          stiffness: 0.0
      knee_add_r:
        type: rotation
        axis:
        - 1.0
        - 0.0
        - 0.0
        mode: free
        range:
        - -0.872664625997
        - 0.872664625997
        stiffness:
          law: linear
          stiffness: 0.0
      knee_rot_r:
        type: rotation
        axis:
        - 0.0
        - 1.0
        - 0.0
        mode: free
        range:
        - -0.872664625997
        - 0.872664625997
        stiffness:
          law: linear
          stiffness: 0.0
      knee_tx_r:
        type: translation
        axis:
        - 1.0
        - 0.0
        - 0.0
        mode: free
        range:
        - -0.2
        - 0.2
        stiffness:
          law: linear
          stiffness: 0.0
      knee_ty_r:
        type: translation
        axis:
        - 0.0
        - 1.0
        - 0.0
        mode: free
        range:
        - -0.2
        - 0.2
        stiffness:
          law: linear
          stiffness: 0.0
      knee_tz_r:
        type: translation
        axis:
        - 0.0
        - 0.0
        - 1.0
        mode: free
        range:
        - -0.2
        - 0.2
        stiffness:
          law: linear
          stiffness: 0.0
  tibia_tibia_proximal_r:
    parent: tibia_proximal_r
    child: tibia_r
    parent_frame:
      origin:
      - 0.006
      - 0.0
      - 0.0
landmarks:
  S2:
    body: pelvis
    position:
    - -0.2023716690743935
    - 0.023182225097571063
    - -0.00046261467062569395
  R.PSIS:
    body: pelvis
    position:
    - -0.19500927243991636
    - 0.028452123548335484
    - 0.05185674404680096
  L.PSIS:
    body: pelvis
    position:
    - -0.191667097982793
    - 0.03606599712314695
    - -0.05400963808463777
  R.ASIS:
    body: pelvis
    position:
    - 0.04823009472380663
    - 0.0016448762714105225
    - 0.12741576315966263
  L.ASIS:
    body: pelvis
    position:
    - 0.04439143347593366
    - 0.0008444295145111358
    - -0.12798646210614173
  R.Knee:
    body: femur_r
    position:
    - -0.0038049555175362904
    - -0.36631848647755205
    - 0.07044214189749987
  R.TH1:
    body: femur_r
    position:
    - 0.09135969491051521
    - -0.15539844254378
    - 0.08387758113614585
  R.TH2:
    body: femur_r
    position:
    - -0.06195374845860219
    - -0.1454023994537288
    - 0.08292084926608578
  R.TH3:
    body: femur_r
    position:
    - -0.06493814402153436
    - -0.21894365696352525
    - 0.06770579908134478
  R.Ankle:
    body: tibia_r
    position:
    - -0.003686130649560748
    - -0.3953452603081755
    - 0.04669760132330003
  R.SH1:
    body: tibia_r
    position:
    - 0.028852137013892165
    - -0.12593092253936866
    - 0.08384305721920149
  R.SH2:
    body: tibia_r
    position:
    - 0.02923101110942594
    - -0.19934606838965108
    - 0.06876468686752624
  R.SH3:
    body: tibia_r
    position:
    - -0.0872989103733035
    - -0.11959534397170501
    - 0.056533033508452624
  R.SH4:
    body: tibia_r
    position:
    - -0.08696913750832186
    - -0.19579322601710392
    - 0.052520581626880336
elements:
  MCLd1:
    path:
    - body: femur_distal_r
      position:
      - -0.0017455
      - -0.00045737
      - -0.037269
    - body: tibia_proximal_r
      position:
      - -0.00021515
      - -0.031853
      - -0.031379
    law:
      type: Blankevoort1991
      stiffness: 500.0
    slack_length: 0.030749999999185186
    wraps:
    - surface: Med_Lig_r
  MCLd2:
    path:
    - body: femur_distal_r
      position:
      - 0.0028899
      - -0.0006742
      - -0.038035
    - body: tibia_proximal_r
      position:
      - 0.0049463
      - -0.031262
      - -0.031379
    law:
      type: Blankevoort1991
      stiffness: 500.0
    slack_length: 0.032678200001410786
    wraps:
    - surface: Med_Lig_r
  MCLd3:
    path:
    - body: femur_distal_r
      position:
      - 0.0038775
      - 0.0036824
      - -0.039033
    - body: tibia_proximal_r
      position:
      - 0.0054198
      - -0.032627
      - -0.031467
    law:
      type: Blankevoort1991
      stiffness: 500.0
    slack_length: 0.037121400001926756
    wraps:
    - surface: Med_Lig_r
  MCLd4:
    path:
    - body: femur_distal_r
      position:
      - 0.00096177
      - 0.0014429
      - -0.038236
    - body: tibia_proximal_r
      position:
      - 0.0026082
      - -0.032414
      - -0.031427
    law:
      type: Blankevoort1991
      stiffness: 500.0
    slack_length: 0.033244300000474465
    wraps:
    - surface: Med_Lig_r
  MCLd5:
    path:
    - body: femur_distal_r
      position:
      - -0.0010825
      - 0.0046882
      - -0.038669
    - body: tibia_proximal_r
      position:
      - -9.2907e-05
      - -0.033387
      - -0.031424
    law:
      type: Blankevoort1991
      stiffness: 500.0
    slack_length: 0.037279799999557064
    wraps:
    - surface: Med_Lig_r
  MCLs1:
    path:
    - body: femur_distal_r
      position:
      - 0.0053709
      - 0.0083394
      - -0.04065
    - body: tibia_proximal_r
      position:
      - 0.014323
      - -0.061131
      - -0.015466
    law:
      type: Blankevoort1991
      stiffness: 500.0
    slack_length: 0.07231980000297847
    wraps:
    - surface: Med_Lig_r
  MCLs2:
    path:
    - body: femur_distal_r
      position:
      - 0.0056326
      - 0.015275
      - -0.040595
    - body: tibia_proximal_r
      position:
      - 0.019234
      - -0.071438
      - -0.010942
    law:
      type: Blankevoort1991
      stiffness: 500.0
    slack_length: 0.08979820000378581
    wraps:
    - surface: Med_Lig_r
  MCLs3:
    path:
    - body: femur_distal_r
      position:
      - -0.00040512
      - 0.016541
      - -0.038878
    - body: tibia_proximal_r
      position:
      - 0.0011834
      - -0.05547
      - -0.021542
    law:
      type: Blankevoort1991
      stiffness: 500.0
    slack_length: 0.07135730000001138
    wraps:
    - surface: Med_Lig_r
  MCLs4:
    path:
    - body: femur_distal_r
      position:
      - -0.0011507
      - 0.0080931
      - -0.039482
    - body: tibia_proximal_r
      position:
      - 0.0065168
      - -0.074829
      - -0.017341
    law:
      type: Blankevoort1991
      stiffness: 500.0
    slack_length: 0.0822691999998307
    wraps:
    - surface: Med_Lig_r
  MCLs5:
    path:
    - body: femur_distal_r
      position:
      - 0.0025007
      - 0.011534
      - -0.040624
    - body: tibia_proximal_r
      position:
      - 0.011919
      - -0.065762
      - -0.016444
    law:
      type: Blankevoort1991
      stiffness: 500.0
    slack_length: 0.07813760000181837
    wraps:
    - surface: Med_Lig_r
  MCLs6:
    path:
    - body: femur_distal_r
      position:
      - 0.00092052
      - 0.013423
      - -0.040266
    - body: tibia_proximal_r
      position:
      - 0.0071679
      - -0.06075
      - -0.019481
    law:
      type: Blankevoort1991
      stiffness: 500.0
    slack_length: 0.07410860000097685
    wraps:
    - surface: Med_Lig_r
  ACLpl1:
    path:
    - body: femur_distal_r
      position:
      - -0.0038361
      - -3.0877e-05
      - 0.0070808
    - body: tibia_proximal_r
      position:
      - 0.010136
      - -0.020482
      - -0.00036186
    law:
      type: Blankevoort1991
      stiffness: 820.0
    slack_length: 0.025109099998553906
  ACLpl2:
    path:
    - body: femur_distal_r
      position:
      - -0.0038641
      - -0.0030479
      - 0.0072371
    - body: tibia_proximal_r
      position:
      - 0.010071
      - -0.021322
      - 0.0039158
    law:
      type: Blankevoort1991
      stiffness: 820.0
    slack_length: 0.022989899997645405
  ACLpl3:
    path:
    - body: femur_distal_r
      position:
      - -0.0012585
      - -0.00061438
      - 0.005778
    - body: tibia_proximal_r
      position:
      - 0.014123
      - -0.021793
      - 0.0014326
    law:
      type: Blankevoort1991
      stiffness: 820.0
    slack_length: 0.027929599999300614
  ACLpl4:
    path:
    - body: femur_distal_r
      position:
      - -0.00049734
      - -0.0048442
      - 0.0061921
    - body: tibia_proximal_r
      position:
      - 0.014311
      - -0.021465
      - 0.0048355
    law:
      type: Blankevoort1991
      stiffness: 820.0
    slack_length: 0.025343199998009457
  ACLpl5:
    path:
    - body: femur_distal_r
      position:
      - -0.0015255
      - -0.0021886
      - 0.0062745
    - body: tibia_proximal_r
      position:
      - 0.012201
      - -0.021304
      - 0.0017124
    law:
      type: Blankevoort1991
      stiffness: 820.0
    slack_length: 0.02446059999876937
  ACLpl6:
    path:
    - body: femur_distal_r
      position:
      - -0.0027392
      - -0.0031662
      - 0.0068024
    - body: tibia_proximal_r
      position:
      - 0.012531
      - -0.021976
      - 0.0043276
    law:
      type: Blankevoort1991
      stiffness: 820.0
    slack_length: 0.025107099997935627
  ACLam1:
    path:
    - body: femur_distal_r
      position:
      - 0.0011685
      - 0.0031897
      - 0.002616
    - body: tibia_proximal_r
      position:
      - 0.016437
      - -0.020666
      - -0.0052185
    law:
      type: Blankevoort1991
      stiffness: 820.0
    slack_length: 0.03417100000147954
  ACLam2:
    path:
    - body: femur_distal_r
      position:
      - -0.0011691
      - 0.0010628
      - 0.0052107
    - body: tibia_proximal_r
      position:
      - 0.014972
      - -0.021642
      - -0.00057088
    law:
      type: Blankevoort1991
      stiffness: 820.0
    slack_length: 0.029948599999830343
  ACLam3:
    path:
    - body: femur_distal_r
      position:
      - -0.0009364
      - 0.0036972
      - 0.0041682
    - body: tibia_proximal_r
      position:
      - 0.011939
      - -0.019622
      - -0.0038468
    law:
      type: Blankevoort1991
      stiffness: 820.0
    slack_length: 0.030236200000491625
  ACLam4:
    path:
    - body: femur_distal_r
      position:
      - 0.00084902
      - 0.0010256
      - 0.0040526
    - body: tibia_proximal_r
      position:
      - 0.018517
      - -0.022158
      - -0.001854
    law:
      type: Blankevoort1991
      stiffness: 820.0
    slack_length: 0.03458250000072176
  ACLam5:
    path:
    - body: femur_distal_r
      position:
      - 0.00056465
      - 0.0025467
      - 0.003565
    - body: tibia_proximal_r
      position:
      - 0.016132
      - -0.02093
      - -0.0036845
    law:
      type: Blankevoort1991
      stiffness: 820.0
    slack_length: 0.033822100001032696
  ACLam6:
    path:
    - body: femur_distal_r
      position:
      - -0.00057334
      - 0.0017233
      - 0.0046087
    - body: tibia_proximal_r
      position:
      - 0.016387
      - -0.02174
      - -0.0013455
    law:
      type: Blankevoort1991
      stiffness: 820.0
    slack_length: 0.033587800000296146
  PCLal1:
    path:
    - body: femur_distal_r
      position:
      - 0.0010633
      - -0.0026457
      - -0.010709
    - body: tibia_proximal_r
      position:
      - -0.014049
      - -0.03139
      - 0.0029368
    law:
      type: Blankevoort1991
      stiffness: 900.0
    slack_length: 0.03419940000094941
  PCLal2:
    path:
    - body: femur_distal_r
      position:
      - 0.0071112
      - -0.00473
      - -0.0046475
    - body: tibia_proximal_r
      position:
      - -0.010099
      - -0.02566
      - 0.00288
    law:
      type: Blankevoort1991
      stiffness: 900.0
    slack_length: 0.031248100004441906
  PCLal3:
    path:
    - body: femur_distal_r
      position:
      - 0.0046634
      - -0.00088757
      - -0.0070401
    - body: tibia_proximal_r
      position:
      - -0.012055
      - -0.028137
      - 0.0030545
    law:
      type: Blankevoort1991
      stiffness: 900.0
    slack_length: 0.032548700002006756
  PCLal4:
    path:
    - body: femur_distal_r
      position:
      - 0.0048125
      - -0.0045282
      - -0.00815
    - body: tibia_proximal_r
      position:
      - -0.012695
      - -0.030786
      - -0.0022615
    law:
      type: Blankevoort1991
      stiffness: 900.0
    slack_length: 0.03344150000325826
  PCLal5:
    path:
    - body: femur_distal_r
      position:
      - 0.0050176
      - -0.0034313
      - -0.0075544
    - body: tibia_proximal_r
      position:
      - -0.01241
      - -0.029808
      - 0.00089554
    law:
      type: Blankevoort1991
      stiffness: 900.0
    slack_length: 0.033391700002925746
  PCLpm1:
    path:
    - body: femur_distal_r
      position:
      - 0.0045535
      - -0.0054955
      - -0.0090256
    - body: tibia_proximal_r
      position:
      - -0.013917
      - -0.031775
      - -0.0033347
    law:
      type: Blankevoort1991
      stiffness: 300.0
    slack_length: 0.034338300003484874
  PCLpm2:
    path:
    - body: femur_distal_r
      position:
      - 0.0022125
      - -0.008266
      - -0.010651
    - body: tibia_proximal_r
      position:
      - -0.017052
      - -0.032778
      - -0.0065962
    law:
      type: Blankevoort1991
      stiffness: 300.0
    slack_length: 0.0357260000037677
  PCLpm3:
    path:
    - body: femur_distal_r
      position:
      - 0.0018148
      - -0.0061646
      - -0.010734
    - body: tibia_proximal_r
      position:
      - -0.013228
      - -0.029616
      - -0.0066956
    law:
      type: Blankevoort1991
      stiffness: 300.0
    slack_length: 0.03060050000255079
  PCLpm4:
    path:
    - body: femur_distal_r
      position:
      - 0.0065082
      - -0.0078452
      - -0.0080514
    - body: tibia_proximal_r
      position:
      - -0.016262
      - -0.033443
      - -0.0014326
    law:
      type: Blankevoort1991
      stiffness: 300.0
    slack_length: 0.039651400005490105
  PCLpm5:
    path:
    - body: femur_distal_r
      position:
      - 0.0048766
      - -0.0078242
      - -0.0097349
    - body: tibia_proximal_r
      position:
      - -0.014784
      - -0.032047
      - -0.0047864
    law:
      type: Blankevoort1991
      stiffness: 300.0
    slack_length: 0.0350972000046712
  LCL1:
    path:
    - body: femur_distal_r
      position:
      - -0.0021714
      - 0.0020776
      - 0.035465
    - body: tibia_proximal_r
      position:
      - -0.013217
      - -0.048269
      - 0.043157
    law:
      type: Blankevoort1991
      stiffness: 600.0
    slack_length: 0.04916489999883082
  LCL2:
    path:
    - body: femur_distal_r
      position:
      - -0.0021909
      - 0.006045
      - 0.035642
    - body: tibia_proximal_r
      position:
      - -0.014842
      - -0.050771
      - 0.045564
    law:
      type: Blankevoort1991
      stiffness: 600.0
    slack_length: 0.05570479999843217
  LCL3:
    path:
    - body: femur_distal_r
      position:
      - -0.000376
      - 0.0039832
      - 0.036523
    - body: tibia_proximal_r
      position:
      - -0.011881
      - -0.050605
      - 0.045433
    law:
      type: Blankevoort1991
      stiffness: 600.0
    slack_length: 0.05329669999945892
  LCL4:
    path:
    - body: femur_distal_r
      position:
      - -3.0505e-05
      - 0.0065622
      - 0.036488
    - body: tibia_proximal_r
      position:
      - -0.011705
      - -0.053176
      - 0.0463
    law:
      type: Blankevoort1991
      stiffness: 600.0
    slack_length: 0.05816419999941393
  PT1:
    path:
    - body: patella_r
      position:
      - 0.0023888
      - -0.009575232366
      - 0.01486
    - body: tibia_proximal_r
      position:
      - 0.032815
      - -0.046612
      - 0.01998
    law:
      type: Blankevoort1991
      stiffness: 3000.0
    slack_length: 0.04679169988502697
    wraps:
    - surface: PatTen_r
  PT2:
    path:
    - body: patella_r
      position:
      - 0.0034486
      - -0.011502932366
      - -0.011925
    - body: tibia_proximal_r
      position:
      - 0.033646
      - -0.049788
      - 0.0046861
    law:
      type: Blankevoort1991
      stiffness: 3000.0
    slack_length: 0.049532599895259606
    wraps:
    - surface: PatTen_r
  PT3:
    path:
    - body: patella_r
      position:
      - 0.0061702
      - -0.008735332366
      - 0.0034073
    - body: tibia_proximal_r
      position:
      - 0.037044
      - -0.050068
      - 0.014577
    law:
      type: Blankevoort1991
      stiffness: 3000.0
    slack_length: 0.0518790998956126
    wraps:
    - surface: PatTen_r
  PT4:
    path:
    - body: patella_r
      position:
      - 0.0028259
      - -0.016421442366
      - 0.0032342
    - body: tibia_proximal_r
      position:
      - 0.034705
      - -0.046151
      - 0.013008
    law:
      type: Blankevoort1991
      stiffness: 3000.0
    slack_length: 0.04064919987718408
    wraps:
    - surface: PatTen_r
  PT5:
    path:
    - body: patella_r
      position:
      - 0.0032667
      - -0.012493932366
      - 0.010452
    - body: tibia_proximal_r
      position:
      - 0.035086
      - -0.048114
      - 0.017907
    law:
      type: Blankevoort1991
      stiffness: 3000.0
    slack_length: 0.045940699887783217
    wraps:
    - surface: PatTen_r
  PT6:
    path:
    - body: patella_r
      position:
      - 0.0058293
      - -0.012701332366
      - -0.0037896
    - body: tibia_proximal_r
      position:
      - 0.035954
      - -0.048374
      - 0.0099597
    law:
      type: Blankevoort1991
      stiffness: 3000.0
    slack_length: 0.04673699988853011
    wraps:
    - surface: PatTen_r
  lPFL1:
    path:
    - body: femur_distal_r
      position:
      - 0.02
      - 0.01
      - 0.035456
    - body: patella_r
      position:
      - -0.0015501
      - 0.010821767634
      - 0.018582
    law:
      type: Blankevoort1991
      stiffness: 150.0
    slack_length: 0.03413659976891595
  lPFL2:
    path:
    - body: femur_distal_r
      position:
      - 0.023
      - 0.0005
      - 0.0344
    - body: patella_r
      position:
      - -0.00011041
      - -0.008670132366
      - 0.017223
    law:
      type: Blankevoort1991
      stiffness: 150.0
    slack_length: 0.03658929974997942
  lPFL3:
    path:
    - body: femur_distal_r
      position:
      - 0.017602
      - 0.0055075
      - 0.036008
    - body: patella_r
      position:
      - -0.0030893
      - 0.002456767634
      - 0.021373
    law:
      type: Blankevoort1991
      stiffness: 150.0
    slack_length: 0.033732499761057494
  lPFL4:
    path:
    - body: femur_distal_r
      position:
      - 0.025
      - 0.0070288
      - 0.033883
    - body: patella_r
      position:
      - 0.00092173
      - 0.004008767634
      - 0.021066
    law:
      type: Blankevoort1991
      stiffness: 150.0
    slack_length: 0.032924499735408605
  lPFL5:
    path:
    - body: femur_distal_r
      position:
      - 0.019
      - 0.008
      - 0.035591
    - body: patella_r
      position:
      - -0.0025654
      - 0.006071767634
      - 0.021187
    law:
      type: Blankevoort1991
      stiffness: 150.0
    slack_length: 0.03292449976105163
  lPFL6:
    path:
    - body: femur_distal_r
      position:
      - 0.019
      - 0.003
      - 0.035537
    - body: patella_r
      position:
      - -0.0024546
      - -0.004656232366
      - 0.020621
    law:
      type: Blankevoort1991
      stiffness: 150.0
    slack_length: 0.033154699765988026
  lPFL7:
    path:
    - body: femur_distal_r
      position:
      - 0.023
      - 0.0095
      - 0.034
    - body: patella_r
      position:
      - -0.00087067
      - 0.007909767634
      - 0.020645
    law:
      type: Blankevoort1991
      stiffness: 150.0
    slack_length: 0.03346099973677576
  lPFL8:
    path:
    - body: femur_distal_r
      position:
      - 0.0235
      - 0.0042486
      - 0.035
    - body: patella_r
      position:
      - -5.8994e-05
      - -0.000805232366
      - 0.021541
    law:
      type: Blankevoort1991
      stiffness: 150.0
    slack_length: 0.033612199737957565
  mPFL1:
    path:
    - body: femur_distal_r
      position:
      - 0.01482
      - 0.014851
      - -0.037847
    - body: patella_r
      position:
      - 0.00022401
      - 0.007770767634
      - -0.018839
    law:
      type: Blankevoort1991
      stiffness: 150.0
    slack_length: 0.047175799757569484
  mPFL2:
    path:
    - body: femur_distal_r
      position:
      - 0.014175
      - 0.0056463
      - -0.039555
    - body: patella_r
      position:
      - 0.00109
      - -0.009672032366
      - -0.016379
    law:
      type: Blankevoort1991
      stiffness: 150.0
    slack_length: 0.04888929978742161
  mPFL3:
    path:
    - body: femur_distal_r
      position:
      - 0.011384
      - 0.010327
      - -0.040161
    - body: patella_r
      position:
      - 0.00031179
      - -0.001101232366
      - -0.020734
    law:
      type: Blankevoort1991
      stiffness: 150.0
    slack_length: 0.04797729977230996
  mPFL4:
    path:
    - body: femur_distal_r
      position:
      - 0.018919
      - 0.010476
      - -0.036686
    - body: patella_r
      position:
      - 0.0032401
      - -5.0232366e-05
      - -0.020656
    law:
      type: Blankevoort1991
      stiffness: 150.0
    slack_length: 0.04544189975322473
  mPFL5:
    path:
    - body: femur_distal_r
      position:
      - 0.015379
      - 0.012476
      - -0.038367
    - body: patella_r
      position:
      - 0.00088381
      - 0.002788767634
      - -0.020659
    law:
      type: Blankevoort1991
      stiffness: 150.0
    slack_length: 0.04582499976192719
  mPFL6:
    path:
    - body: femur_distal_r
      position:
      - 0.014485
      - 0.0085394
      - -0.039286
    - body: patella_r
      position:
      - 0.0016164
      - -0.004529232366
      - -0.02005
    law:
      type: Blankevoort1991
      stiffness: 150.0
    slack_length: 0.046603499776246865
  MCLp1:
    path:
    - body: femur_distal_r
      position:
      - -0.0080573
      - -0.0071292
      - -0.034763
    - body: tibia_proximal_r
      position:
      - -0.01695
      - -0.034752
      - -0.024723
    law:
      type: Blankevoort1991
      stiffness: 500.0
    slack_length: 0.029244499997589418
    wraps:
    - surface: Med_LigP_r
  MCLp2:
    path:
    - body: femur_distal_r
      position:
      - -0.0055986
      - -0.0063413
      - -0.03542
    - body: tibia_proximal_r
      position:
      - -0.0154
      - -0.034926
      - -0.02684
    law:
      type: Blankevoort1991
      stiffness: 500.0
    slack_length: 0.029916999998550842
    wraps:
    - surface: Med_LigP_r
  MCLp3:
    path:
    - body: femur_distal_r
      position:
      - -0.0072934
      - -0.0097238
      - -0.034157
    - body: tibia_proximal_r
      position:
      - -0.015144
      - -0.037335
      - -0.024747
    law:
      type: Blankevoort1991
      stiffness: 500.0
    slack_length: 0.029651899998034147
    wraps:
    - surface: Med_LigP_r
  MCLp4:
    path:
    - body: femur_distal_r
      position:
      - -0.0046077
      - -0.0095908
      - -0.034789
    - body: tibia_proximal_r
      position:
      - -0.01293
      - -0.037191
      - -0.02677
    law:
      type: Blankevoort1991
      stiffness: 500.0
    slack_length: 0.03053279999921137
    wraps:
    - surface: Med_LigP_r
  MCLp5:
    path:
    - body: femur_distal_r
      position:
      - -0.0063085
      - -0.0083706
      - -0.034788
    - body: tibia_proximal_r
      position:
      - -0.015199
      - -0.03615
      - -0.025692
    law:
      type: Blankevoort1991
      stiffness: 500.0
    slack_length: 0.029097899998465303
    wraps:
    - surface: Med_LigP_r
  PFL1:
    path:
    - body: femur_distal_r
      position:
      - -0.0017516
      - -0.0011259
      - 0.034832
    - body: tibia_proximal_r
      position:
      - -0.023707
      - -0.039486
      - 0.036077
    law:
      type: Blankevoort1991
      stiffness: 440.0
    slack_length: 0.04377859999953561
  PFL2:
    path:
    - body: femur_distal_r
      position:
      - -0.0009411
      - -0.0064366
      - 0.033945
    - body: tibia_proximal_r
      position:
      - -0.021428
      - -0.039528
      - 0.034615
    law:
      type: Blankevoort1991
      stiffness: 440.0
    slack_length: 0.04423360000143586
  PFL3:
    path:
    - body: femur_distal_r
      position:
      - 0.00435
      - -0.0027203
      - 0.036774
    - body: tibia_proximal_r
      position:
      - -0.023292
      - -0.041485
      - 0.038865
    law:
      type: Blankevoort1991
      stiffness: 440.0
    slack_length: 0.04913050000257556
  PFL4:
    path:
    - body: femur_distal_r
      position:
      - 0.0035
      - -0.007151
      - 0.034517
    - body: tibia_proximal_r
      position:
      - -0.021261
      - -0.041671
      - 0.038733
    law:
      type: Blankevoort1991
      stiffness: 440.0
    slack_length: 0.04964060000396192
  PFL5:
    path:
    - body: femur_distal_r
      position:
      - 0.0017
      - -0.0048477
      - 0.03444
    - body: tibia_proximal_r
      position:
      - -0.022384
      - -0.039633
      - 0.036734
    law:
      type: Blankevoort1991
      stiffness: 440.0
    slack_length: 0.04707910000225223
  pCAP1:
    path:
    - body: femur_distal_r
      position:
      - -0.00965
      - 0.016897
      - -0.024009
    - body: tibia_proximal_r
      position:
      - -0.019173
      - -0.033168
      - -0.017395
    law:
      type: Blankevoort1991
      stiffness: 500.0
    slack_length: 0.052959099989368486
    wraps:
    - surface: Capsule_r
  pCAP2:
    path:
    - body: femur_distal_r
      position:
      - -0.009839
      - 0.016583
      - 0.024113
    - body: tibia_proximal_r
      position:
      - -0.017485
      - -0.03569
      - 0.021412
    law:
      type: Blankevoort1991
      stiffness: 500.0
    slack_length: 0.05455709998977492
    wraps:
    - surface: Capsule_r
  pCAP3:
    path:
    - body: femur_distal_r
      position:
      - -0.00965
      - 0.016897
      - -0.023009
    - body: tibia_proximal_r
      position:
      - -0.017476
      - -0.035694
      - 0.020413
    law:
      type: Blankevoort1991
      stiffness: 500.0
    slack_length: 0.06910819999157565
    wraps:
    - surface: Capsule_r
  pCAP4:
    path:
    - body: femur_distal_r
      position:
      - -0.009839
      - 0.016583
      - 0.023113
    - body: tibia_proximal_r
      position:
      - -0.01918
      - -0.033164
      - -0.016395
    law:
      type: Blankevoort1991
      stiffness: 500.0
    slack_length: 0.06504269999153502
    wraps:
    - surface: Capsule_r
  pCAP5:
    path:
    - body: femur_distal_r
      position:
      - -0.00965
      - 0.016897
      - -0.020009
    - body: tibia_proximal_r
      position:
      - -0.019206
      - -0.033152
      - -0.013396
    law:
      type: Blankevoort1991
      stiffness: 500.0
    slack_length: 0.05291019998941805
    wraps:
    - surface: Capsule_r
  pCAP6:
    path:
    - body: femur_distal_r
      position:
      - -0.009839
      - 0.016583
      - 0.020113
    - body: tibia_proximal_r
      position:
      - -0.017453
      - -0.035705
      - 0.017413
    law:
      type: Blankevoort1991
      stiffness: 500.0
    slack_length: 0.0546060999897269
    wraps:
    - surface: Capsule_r
  pCAP7:
    path:
    - body: femur_distal_r
      position:
      - -0.00965
      - 0.016897
      - -0.016009
    - body: tibia_proximal_r
      position:
      - -0.019237
      - -0.033136
      - -0.0093957
    law:
      type: Blankevoort1991
      stiffness: 500.0
    slack_length: 0.05286219998946711
    wraps:
    - surface: Capsule_r
  pCAP8:
    path:
    - body: femur_distal_r
      position:
      - -0.009839
      - 0.016583
      - 0.016113
    - body: tibia_proximal_r
      position:
      - -0.01742
      - -0.035721
      - 0.013413
    law:
      type: Blankevoort1991
      stiffness: 500.0
    slack_length: 0.05465679998967843
    wraps:
    - surface: Capsule_r
  ITB1:
    path:
    - body: pelvis
      position:
      - -0.08370974135570143
      - 0.05302679526823657
      - 0.11958534479385918
    - body: femur_r
      position:
      - -0.009252183627908708
      - -0.004348526305117093
      - 0.05551310176745224
    - body: tibia_r
      position:
      - 0.010889281595096082
      - -0.031256271245183195
      - 0.03488603177688189
    law:
      type: Blankevoort1991
      stiffness: 10000.0
    slack_length: 0.5351247347733864
  bflh_r_tone:
    kind: muscle
    path:
    - body: pelvis
      position:
      - -0.12436875858561354
      - -0.1263098263289395
      - 0.07007701204920148
    - body: tibia_r
      position:
      - -0.03196205801523572
      - -0.04285133961033181
      - 0.03357528491821292
    law:
      type: ConstantForce
      force: 14.104000000000001
  bfsh_r_tone:
    kind: muscle
    path:
    - body: femur_r
      position:
      - 0.004626091813954354
      - -0.19531359638515283
      - 0.021650109689306377
    - body: tibia_r
      position:
      - -0.03034883111225852
      - -0.04224637952171535
      - 0.032062884696671796
    law:
      type: ConstantForce
      force: 12.632000000000001
  grac_r_tone:
    kind: muscle
    path:
    - body: pelvis
      position:
      - -0.056635619294371706
      - -0.13714850328176706
      - 0.029370160681371812
    - body: tibia_r
      position:
      - -0.018572274720524983
      - -0.04794308702285358
      - -0.029854780373221756
    - body: tibia_r
      position:
      - 0.001794714929562132
      - -0.0701955356157953
      - -0.01586003698989457
    law:
      type: ConstantForce
      force: 2.7460000000000004
  recfem_r_tone:
    kind: muscle
    path:
    - body: pelvis
      position:
      - -0.028700482750526203
      - -0.04114879312815158
      - 0.11157312669267061
    - body: patella_r
      position:
      - -0.000102437
      - 0.0149698
      - 0.0011381
    - body: patella_r
      position:
      - 0.00351873
      - 0.0125708
      - 0.00078874
    law:
      type: ConstantForce
      force: 16.976
  sart_r_tone:
    kind: muscle
    path:
    - body: pelvis
      position:
      - -0.02331914223480254
      - -0.01654436012368981
      - 0.1262821241023153
    - body: femur_r
      position:
      - -0.0027756550883726123
      - -0.3301179118437827
      - -0.038951693073495657
    - body: tibia_r
      position:
      - -0.025307497040454784
      - -0.040431499255866005
      - -0.03680173872416731
    - body: tibia_r
      position:
      - -0.016031442348335898
      - -0.060395182180208826
      - -0.026618243899123754
    - body: tibia_r
      position:
      - 0.013712428675306176
      - -0.08166961196322062
      - -0.0026214937173379455
    law:
      type: ConstantForce
      force: 2.27
  semimem_r_tone:
    kind: muscle
    path:
    - body: pelvis
      position:
      - -0.11803073531153901
      - -0.12090109321157938
      - 0.07342540170342954
    - body: tibia_r
      position:
      - -0.029239737616461703
      - -0.04204472615884321
      - -0.019762029561470666
    law:
      type: ConstantForce
      force: 23.254
  semiten_r_tone:
    kind: muscle
    path:
    - body: pelvis
      position:
      - -0.12412958789602584
      - -0.13288514894220085
      - 0.06158645256883748
    - body: tibia_r
      position:
      - -0.03145792460805535
      - -0.05121995416952601
      - -0.023089310048861136
    - body: tibia_r
      position:
      - 0.0019157069472854216
      - -0.07793902475008584
      - -0.011796721728020754
    law:
      type: ConstantForce
      force: 6.037999999999999
  tfl_r_tone:
    kind: muscle
    path:
    - body: pelvis
      position:
      - -0.0371910422308902
      - 0.022695468374805253
      - 0.14840541288917924
    - body: femur_r
      position:
      - 0.0272014198660516
      - -0.09205922709769164
      - 0.055235536258614985
    - body: tibia_r
      position:
      - 0.010889281595096082
      - -0.04133893938879068
      - 0.03488603177688189
    law:
      type: ConstantForce
      force: 3.1
  vasint_r_tone:
    kind: muscle
    path:
    - body: femur_r
      position:
      - 0.026831332520935253
      - -0.17801201300096353
      - 0.028681769246516994
    - body: femur_r
      position:
      - 0.030994815153494174
      - -0.19281550680561746
      - 0.026368723339539817
    - body: patella_r
      position:
      - -0.00380437
      - 0.0180608
      - -0.00035737
    law:
      type: ConstantForce
      force: 20.484
  vaslat_r_tone:
    kind: muscle
    path:
    - body: femur_r
      position:
      - 0.004441048141396179
      - -0.17153548446142744
      - 0.03229012086140139
    - body: femur_r
      position:
      - 0.024888373959074422
      - -0.23972407779911462
      - 0.03784143103814661
    - body: patella_r
      position:
      - 0.00165463
      - 0.0150908
      - 0.01185
    law:
      type: ConstantForce
      force: 45.108000000000004
  vasmed_r_tone:
    kind: muscle
    path:
    - body: femur_r
      position:
      - 0.012953057079072192
      - -0.19420333434980377
      - 0.017394105220468373
    - body: femur_r
      position:
      - 0.032937773715355
      - -0.2561929646567921
      - 0.0008326965265117837
    - body: patella_r
      position:
      - -0.000394407
      - 0.0156828
      - -0.0093351
    law:
      type: ConstantForce
      force: 28.874000000000002
contacts:
  tf_contact:
    body_a: tibia_proximal_r
    body_b: femur_distal_r
    surface_a:
      type: mesh
      file: vendor/jam-resources/Geometry/lenhart2015-R-tibia-cartilage.stl
    surface_b:
      type: mesh
      file: vendor/opensim-jam/Geometry/lenhart2015-R-femur-cartilage.stl
    method: elastic_foundation
    layer:
      elastic_modulus: 5000000.0
      poissons_ratio: 0.45
      thickness_from:
        file: vendor/jam-resources/Geometry/lenhart2015-R-tibia-bone.stl
        min_thickness: 0.001
        max_thickness: 0.01
    target_layer:
      elastic_modulus: 5000000.0
      poissons_ratio: 0.45
      thickness_from:
        file: vendor/opensim-jam/Geometry/lenhart2015-R-femur-subchondral-bone.stl
        min_thickness: 0.001
        max_thickness: 0.01
    options:
      layers: series
      law: nonlinear
      proximity: ray
      min_proximity: 0.0
      max_proximity: 0.02
  pf_contact:
    body_a: patella_r
    body_b: femur_distal_r
    surface_a:
      type: mesh
      file: vendor/jam-resources/Geometry/lenhart2015-R-patella-cartilage.stl
    surface_b:
      type: mesh
      file: vendor/opensim-jam/Geometry/lenhart2015-R-femur-cartilage.stl
    method: elastic_foundation
    layer:
      elastic_modulus: 5000000.0
      poissons_ratio: 0.45
      thickness_from:
        file: vendor/jam-resources/Geometry/lenhart2015-R-patella-bone.stl
        min_thickness: 0.001
        max_thickness: 0.01
    target_layer:
      elastic_modulus: 5000000.0
      poissons_ratio: 0.45
      thickness_from:
        file: vendor/opensim-jam/Geometry/lenhart2015-R-femur-subchondral-bone.stl
        min_thickness: 0.001
        max_thickness: 0.01
    options:
      layers: series
      law: nonlinear
      proximity: ray
      min_proximity: 0.0
      max_proximity: 0.02
wraps:
  Capsule_r:
    type: cylinder
    body: femur_distal_r
    frame:
      origin:
      - -0.004
      - -0.003
      - 0.0
      orientation:
      - -0.0299066
      - 0.02
      - 0.331613
    radius: 0.018
    length: 0.5
  PatTen_r:
    type: ellipsoid
    body: patella_r
    frame:
      origin:
      - 0.0005
      - -0.00938923236
      - 0.00048233
      orientation:
      - 0.0
      - 0.0
      - 0.01
    radii:
    - 0.005
    - 0.008
    - 0.012
  Med_Lig_r:
    type: ellipsoid
    body: tibia_proximal_r
    frame:
      origin:
      - 0.001
      - -0.0346
      - -0.0187
      orientation:
      - -0.104907
      - -0.0349066
      - 0.181613
    radii:
    - 0.03
    - 0.017999999999999995
    - 0.011999999999999999
  Med_LigP_r:
    type: ellipsoid
    body: tibia_proximal_r
    frame:
      origin:
      - -0.0104
      - -0.0314
      - -0.0227
      orientation:
      - -0.139813
      - 0.349066
      - 0.181613
    radii:
    - 0.024999999999999998
    - 0.0054
    - 0.0053
metadata:
  source: vendor/jam-resources/lenhart2015.osim
  import_report:
    unmapped:
    - 'force addbrev_r: Millard2012EquilibriumMuscle has no ligsim counterpart'
    - 'force addlong_r: Millard2012EquilibriumMuscle has no ligsim counterpart'
    - 'force addmagProx_r: Millard2012EquilibriumMuscle has no ligsim counterpart'
    - 'force addmagMid_r: Millard2012EquilibriumMuscle has no ligsim counterpart'
    - 'force addmagDist_r: Millard2012EquilibriumMuscle has no ligsim counterpart'
    - 'force addmagIsch_r: Millard2012EquilibriumMuscle has no ligsim counterpart'
    - 'force bflh_r: Millard2012EquilibriumMuscle has no ligsim counterpart'
    - 'force bfsh_r: Millard2012EquilibriumMuscle has no ligsim counterpart'
    - 'force edl_r: Millard2012EquilibriumMuscle has no ligsim counterpart'
    - 'force ehl_r: Millard2012EquilibriumMuscle has no ligsim counterpart'
    - 'force fdl_r: Millard2012EquilibriumMuscle has no ligsim counterpart'
    - 'force fhl_r: Millard2012EquilibriumMuscle has no ligsim counterpart'
    - 'force gaslat_r: Millard2012EquilibriumMuscle has no ligsim counterpart'
    - 'force gasmed_r: Millard2012EquilibriumMuscle has no ligsim counterpart'
    - 'force gem_r: Millard2012EquilibriumMuscle has no ligsim counterpart'
    - 'force glmax1_r: Millard2012EquilibriumMuscle has no ligsim counterpart'
    - 'force glmax2_r: Millard2012EquilibriumMuscle has no ligsim counterpart'
    - 'force glmax3_r: Millard2012EquilibriumMuscle has no ligsim counterpart'
    - 'force glmed1_r: Millard2012EquilibriumMuscle has no ligsim counterpart'
    - 'force glmed2_r: Millard2012EquilibriumMuscle has no ligsim counterpart'
    - 'force glmed3_r: Millard2012EquilibriumMuscle has no ligsim counterpart'
    - 'force glmin1_r: Millard2012EquilibriumMuscle has no ligsim counterpart'
    - 'force glmin2_r: Millard2012EquilibriumMuscle has no ligsim counterpart'
    - 'force glmin3_r: Millard2012EquilibriumMuscle has no ligsim counterpart'
    - 'force grac_r: Millard2012EquilibriumMuscle has no ligsim counterpart'
    - 'force iliacus_r: Millard2012EquilibriumMuscle has no ligsim counterpart'
    - 'force pect_r: Millard2012EquilibriumMuscle has no ligsim counterpart'
    - 'force perbrev_r: Millard2012EquilibriumMuscle has no ligsim counterpart'
    - 'force perlong_r: Millard2012EquilibriumMuscle has no ligsim counterpart'
    - 'force pertert_r: Millard2012EquilibriumMuscle has no ligsim counterpart'
    - 'force piri_r: Millard2012EquilibriumMuscle has no ligsim counterpart'
    - 'force psoas_r: Millard2012EquilibriumMuscle has no ligsim counterpart'
    - 'force quadfem_r: Millard2012EquilibriumMuscle has no ligsim counterpart'
    - 'force recfem_r: Millard2012EquilibriumMuscle has no ligsim counterpart'
    - 'force sart_r: Millard2012EquilibriumMuscle has no ligsim counterpart'
    - 'force semimem_r: Millard2012EquilibriumMuscle has no ligsim counterpart'
    - 'force semiten_r: Millard2012EquilibriumMuscle has no ligsim counterpart'
    - 'force soleus_r: Millard2012EquilibriumMuscle has no ligsim counterpart'
    - 'force tfl_r: Millard2012EquilibriumMuscle has no ligsim counterpart'
    - 'force tibant_r: Millard2012EquilibriumMuscle has no ligsim counterpart'
    - 'force tibpost_r: Millard2012EquilibriumMuscle has no ligsim counterpart'
    - 'force vasint_r: Millard2012EquilibriumMuscle has no ligsim counterpart'
    - 'force vaslat_r: Millard2012EquilibriumMuscle has no ligsim counterpart'
    - 'force vasmed_r: Millard2012EquilibriumMuscle has no ligsim counterpart'
    lossy:
    - 'joint knee_l: rotation2 is SimmSpline(knee_flex_l); frozen as locked coordinate
      knee_l_rotation2 = 0 at the default pose (evaluated linear interpolation of
      its knots)'
    - 'joint knee_l: rotation3 is SimmSpline(knee_flex_l); frozen as locked coordinate
      knee_l_rotation3 = 0 at the default pose (evaluated linear interpolation of
      its knots)'
    - 'joint knee_l: translation1 is MultiplierFunction(knee_flex_l); frozen as locked
      coordinate knee_l_translation1 = 0 at the default pose (evaluated linear interpolation
      of its knots)'
    - 'joint knee_l: translation2 is MultiplierFunction(knee_flex_l); frozen as locked
      coordinate knee_l_translation2 = 0 at the default pose (evaluated linear interpolation
      of its knots)'
    - 'joint knee_l: translation3 is MultiplierFunction(knee_flex_l); frozen as locked
      coordinate knee_l_translation3 = 0 at the default pose (evaluated linear interpolation
      of its knots)'
    assumptions:
    - 'Blankevoort1991Ligament: eps_l = transition_strain / 2; damping ignored (quasi-static)'
    - 'contact mesh femur_cartilage: mesh_back_file lenhart2015-R-femur-bone.stl replaced
      by lenhart2015-R-femur-subchondral-bone.stl (mesh substitutes)'
    - 'Smith2018ArticularContactForce -> elastic_foundation (ray): each casting face''s
      ray takes the first target face it leaves (JAM: the first face it hits; the
      same face for a ray that starts inside a closed target mesh, as a penetrating
      face''s does)'
    - kept bodies pelvis, femur_r, femur_distal_r, patella_r, tibia_proximal_r, tibia_r
      (a joint whose parent is dropped is attached to ground); dropped 19 other bodies,
      19 joints, no elements spanning them, 35 wrap surfaces on them or unused
    - 'ellipsoid wraps: discretization smooth (exact tangent points), not OpenSim''s
      polyline: the solver differentiates twice through them'
    - 'muscle tone: 11 knee-spanning muscles as straight constant-tension cables at
      2% of max_isometric_force (bflh_r_tone 14.1 N, bfsh_r_tone 12.6 N, grac_r_tone
      2.7 N, recfem_r_tone 17.0 N, sart_r_tone 2.3 N, semimem_r_tone 23.3 N, semiten_r_tone
      6.0 N, tfl_r_tone 3.1 N, vasint_r_tone 20.5 N, vaslat_r_tone 45.1 N, vasmed_r_tone
      28.9 N); gastrocnemii (on the dropped foot) and gravity left out'

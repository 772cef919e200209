%YAML:1.0
---
# Bandai Namco Research Motiondataset-2 (22 joints, 6 channels each, Z-X-Y rotations, Maya-style
# joint frames with bones along +-X, Y-up, centimetres, 30 fps). Schema and dof choice:
# models/body/README.md. Data licence CC BY-NC 4.0: fine for tests/experiments, not a shipped model.
name: bandai_namco
description: "Bandai Namco dataset 2: 35 dof = torso 11, each arm 6, each leg 6"
length_scale: 0.01
up_axis: Y
# Reference (neutral standing) pose: the zero pose of this skeleton is not a rest pose (every bone
# along +X: spine and legs point the same way), so joint angles are measured from this pose instead.
# Values: imupose::estimate_reference_pose over frames 0-4 of
# bandai-namco-2/raise-up-both-hands/dataset-2_raise-up-both-hands_normal_001.bvh (standing, arms
# down), heading turned so the body faces +Z with X = body left; regenerated and checked by the data
# test BodyModelData.BandaiReferencePoseIsTheDocumentedEstimate (tests/io/).
reference_pose:
  - { joint: joint_Root, wxyz: [0.999703976, 0.000000000, 0.024330252, 0.000000000] }
  - { joint: Hips, wxyz: [0.713044311, -0.023068156, -0.011233707, 0.700649324] }
  - { joint: Spine, wxyz: [0.706101718, 0.707587467, -0.018686918, 0.019777241] }
  - { joint: Chest, wxyz: [0.999907252, 0.002101151, 0.001542525, -0.013367590] }
  - { joint: Neck, wxyz: [0.999075210, -0.017321565, 0.025587847, 0.029899010] }
  - { joint: Head, wxyz: [0.997963270, -0.002096310, -0.033638121, 0.054160816] }
  - { joint: Shoulder_L, wxyz: [0.565120532, -0.405840051, -0.418987629, -0.583422663] }
  - { joint: UpperArm_L, wxyz: [0.808585364, 0.146809622, -0.286034218, -0.492768779] }
  - { joint: LowerArm_L, wxyz: [0.923685204, 0.154437729, -0.345740040, 0.058467567] }
  - { joint: Hand_L, wxyz: [0.996279651, 0.049698222, -0.069190999, 0.013021094] }
  - { joint: Shoulder_R, wxyz: [0.612052651, 0.436530359, -0.382878797, 0.536876732] }
  - { joint: UpperArm_R, wxyz: [0.816770831, 0.175704141, -0.281164291, -0.472186516] }
  - { joint: LowerArm_R, wxyz: [0.915369591, 0.153650485, -0.366402682, 0.065108483] }
  - { joint: Hand_R, wxyz: [0.998338018, 0.046482920, 0.005360134, -0.033642357] }
  - { joint: UpperLeg_L, wxyz: [0.028409300, -0.029630655, 0.073678099, -0.996436889] }
  - { joint: LowerLeg_L, wxyz: [0.989840937, 0.001608517, 0.142169895, -0.000231051] }
  - { joint: Foot_L, wxyz: [0.854830025, 0.030197346, -0.517648735, -0.019837738] }
  - { joint: Toes_L, wxyz: [0.989552328, -0.000000318, -0.144174168, 0.000000023] }
  - { joint: UpperLeg_R, wxyz: [0.095319401, 0.995366989, -0.007507473, -0.010119634] }
  - { joint: LowerLeg_R, wxyz: [0.993118895, 0.001803076, 0.117096433, -0.000184126] }
  - { joint: Foot_R, wxyz: [0.857071487, 0.058356523, -0.511259049, -0.025242181] }
  - { joint: Toes_R, wxyz: [0.985856283, -0.000583737, -0.167591904, 0.000049905] }
joints:
  # ---- torso (11) ----
  - name: pelvis
    chain: torso
    skeleton: [Hips]
    # heading about the vertical first; it is dropped (sensors have no yaw)
    order: YXZ
    dofs:
      - { name: pelvis_tilt, component: 1 }
      - { name: pelvis_list, component: 2 }
  - name: lower_spine
    chain: torso
    skeleton: [Spine]
    order: XZY
    dofs:
      - { name: lower_spine_flexion, component: 0 }
      - { name: lower_spine_lateral_bend, component: 1 }
      - { name: lower_spine_twist, component: 2 }
  - name: upper_spine
    chain: torso
    skeleton: [Chest]
    order: XZY
    dofs:
      - { name: upper_spine_flexion, component: 0 }
      - { name: upper_spine_lateral_bend, component: 1 }
      - { name: upper_spine_twist, component: 2 }
  - name: neck
    chain: torso
    skeleton: [Neck, Head]
    order: XZY
    dofs:
      - { name: neck_flexion, component: 0 }
      - { name: neck_lateral_bend, component: 1 }
      - { name: neck_twist, component: 2 }
  # ---- left arm (6) ----
  - name: left_shoulder
    chain: left_arm
    skeleton: [Shoulder_L, UpperArm_L]
    # arms-down reference: flexion about lateral X, twist about the arm (Y'), abduction about Z''.
    # Twist in the middle puts gimbal lock at +-90 deg twist, which waving and raising rarely reach
    # (with abduction in the middle, lateral waving hits it: 73 deg steps; see README).
    order: XYZ
    dofs:
      - { name: left_shoulder_flexion, component: 0 }
      - { name: left_shoulder_twist, component: 1 }
      - { name: left_shoulder_abduction, component: 2 }
  - name: left_elbow
    chain: left_arm
    skeleton: [LowerArm_L]
    order: XZY
    dofs:
      - { name: left_elbow_flexion, component: 0 }
      - { name: left_elbow_carrying, component: 1 }
  - name: left_wrist
    chain: left_arm
    skeleton: [Hand_L]
    order: XZY
    dofs:
      - { name: left_wrist_flexion, component: 0 }
  # ---- right arm (6) ----
  - name: right_shoulder
    chain: right_arm
    skeleton: [Shoulder_R, UpperArm_R]
    order: XYZ
    dofs:
      - { name: right_shoulder_flexion, component: 0 }
      - { name: right_shoulder_twist, component: 1 }
      - { name: right_shoulder_abduction, component: 2 }
  - name: right_elbow
    chain: right_arm
    skeleton: [LowerArm_R]
    order: XZY
    dofs:
      - { name: right_elbow_flexion, component: 0 }
      - { name: right_elbow_carrying, component: 1 }
  - name: right_wrist
    chain: right_arm
    skeleton: [Hand_R]
    order: XZY
    dofs:
      - { name: right_wrist_flexion, component: 0 }
  # ---- left leg (6) ----
  - name: left_hip
    chain: left_leg
    skeleton: [UpperLeg_L]
    order: XZY
    dofs:
      - { name: left_hip_flexion, component: 0 }
      - { name: left_hip_abduction, component: 1 }
      - { name: left_hip_rotation, component: 2 }
  - name: left_knee
    chain: left_leg
    skeleton: [LowerLeg_L]
    order: XZY
    dofs:
      - { name: left_knee_flexion, component: 0 }
  - name: left_ankle
    chain: left_leg
    skeleton: [Foot_L]
    order: XYZ
    dofs:
      - { name: left_ankle_flexion, component: 0 }
      - { name: left_ankle_rotation, component: 1 }
  # ---- right leg (6) ----
  - name: right_hip
    chain: right_leg
    skeleton: [UpperLeg_R]
    order: XZY
    dofs:
      - { name: right_hip_flexion, component: 0 }
      - { name: right_hip_abduction, component: 1 }
      - { name: right_hip_rotation, component: 2 }
  - name: right_knee
    chain: right_leg
    skeleton: [LowerLeg_R]
    order: XZY
    dofs:
      - { name: right_knee_flexion, component: 0 }
  - name: right_ankle
    chain: right_leg
    skeleton: [Foot_R]
    order: XYZ
    dofs:
      - { name: right_ankle_flexion, component: 0 }
      - { name: right_ankle_rotation, component: 1 }

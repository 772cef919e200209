%YAML:1.0
---
# CMU Graphics Lab mocap, cgspeed "MotionBuilder-friendly" BVH conversion (31 joints, 96 channels,
# Y-up, 120 fps). Schema and the choice of the 35 dofs: models/body/README.md.
name: cmu_cgspeed
description: "CMU mocap (cgspeed BVH): 35 dof = torso 11, each arm 6, each leg 6"
# 1 BVH unit = 1/0.45 inch (the CMU ASF length unit).
length_scale: 0.05644
up_axis: Y
# No reference_pose: the skeleton's zero pose is its rest pose (T-pose facing +Z, X = body left,
# joint frames aligned with the world), so the anatomical rotation of a joint is its channel rotation.
joints:
  # ---- torso (11) ----
  - name: pelvis
    chain: torso
    skeleton: [Hips]
    # heading about the vertical first; it is dropped (sensors have no yaw)
    order: YXZ
    dofs:
      # about the lateral axis (anterior/posterior)
      - { name: pelvis_tilt, component: 1 }
      # about the forward axis (side to side)
      - { name: pelvis_list, component: 2 }
  - name: lower_spine
    chain: torso
    skeleton: [LowerBack]
    order: XZY
    dofs:
      - { name: lower_spine_flexion, component: 0 }
      - { name: lower_spine_lateral_bend, component: 1 }
      - { name: lower_spine_twist, component: 2 }
  - name: upper_spine
    chain: torso
    skeleton: [Spine, Spine1]
    order: XZY
    dofs:
      - { name: upper_spine_flexion, component: 0 }
      - { name: upper_spine_lateral_bend, component: 1 }
      - { name: upper_spine_twist, component: 2 }
  - name: neck
    chain: torso
    skeleton: [Neck, Neck1, Head]
    order: XZY
    dofs:
      - { name: neck_flexion, component: 0 }
      - { name: neck_lateral_bend, component: 1 }
      - { name: neck_twist, component: 2 }
  # ---- left arm (6) ----
  - name: left_shoulder
    chain: left_arm
    skeleton: [LeftShoulder, LeftArm]
    # T-pose reference: abduction about forward Z, swing about Y', twist about the arm (X'')
    order: ZYX
    dofs:
      - { name: left_shoulder_abduction, component: 0 }
      - { name: left_shoulder_flexion, component: 1 }
      - { name: left_shoulder_twist, component: 2 }
  - name: left_elbow
    chain: left_arm
    skeleton: [LeftForeArm]
    # the cgspeed elbow hinge is oblique in Y/Z (ASF radius axis); no twist
    order: YZX
    dofs:
      - { name: left_elbow_flexion, component: 0 }
      - { name: left_elbow_flexion_oblique, component: 1 }
  - name: left_wrist
    chain: left_arm
    skeleton: [LeftHand]
    # cgspeed LeftHand rotates about the forearm axis only
    order: XYZ
    dofs:
      - { name: left_wrist_twist, component: 0 }
  # ---- right arm (6) ----
  - name: right_shoulder
    chain: right_arm
    skeleton: [RightShoulder, RightArm]
    order: ZYX
    dofs:
      - { name: right_shoulder_abduction, component: 0 }
      - { name: right_shoulder_flexion, component: 1 }
      - { name: right_shoulder_twist, component: 2 }
  - name: right_elbow
    chain: right_arm
    skeleton: [RightForeArm]
    order: YZX
    dofs:
      - { name: right_elbow_flexion, component: 0 }
      - { name: right_elbow_flexion_oblique, component: 1 }
  - name: right_wrist
    chain: right_arm
    skeleton: [RightHand]
    order: XYZ
    dofs:
      - { name: right_wrist_twist, component: 0 }
  # ---- left leg (6) ----
  - name: left_hip
    chain: left_leg
    skeleton: [LHipJoint, LeftUpLeg]
    order: XZY
    dofs:
      - { name: left_hip_flexion, component: 0 }
      - { name: left_hip_abduction, component: 1 }
      - { name: left_hip_rotation, component: 2 }
  - name: left_knee
    chain: left_leg
    skeleton: [LeftLeg]
    order: XZY
    dofs:
      - { name: left_knee_flexion, component: 0 }
  - name: left_ankle
    chain: left_leg
    skeleton: [LeftFoot]
    order: XYZ
    dofs:
      - { name: left_ankle_flexion, component: 0 }
      - { name: left_ankle_rotation, component: 1 }
  # ---- right leg (6) ----
  - name: right_hip
    chain: right_leg
    skeleton: [RHipJoint, RightUpLeg]
    order: XZY
    dofs:
      - { name: right_hip_flexion, component: 0 }
      - { name: right_hip_abduction, component: 1 }
      - { name: right_hip_rotation, component: 2 }
  - name: right_knee
    chain: right_leg
    skeleton: [RightLeg]
    order: XZY
    dofs:
      - { name: right_knee_flexion, component: 0 }
  - name: right_ankle
    chain: right_leg
    skeleton: [RightFoot]
    order: XYZ
    dofs:
      - { name: right_ankle_flexion, component: 0 }
      - { name: right_ankle_rotation, component: 1 }

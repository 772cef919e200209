#!/usr/bin/env python3
"""Joint positions from imupose's LCM messages, in plain Python (no numpy): an example for users.

skeleton_t carries the person's body (segments with parents, offsets in metres and rest rotations; the
anatomical joints with their Euler sequences; which angle is which component), pose_t the angles.
Body.from_skeleton(msg).positions(pose.joint_angles) gives every segment origin (joint centre) in the
right-handed Z-up world, metres, the root at the origin - the same as the C++ library's
imupose::BodyKinematics (include/imupose/motion/body_skeleton.hpp), whose file comment gives the math:

    A_k = R_o0(e0) R_o1(e1) R_o2(e2)   joint k's rotation (intrinsic, axes o = its order, e from the angles)
    G0_j = G0_parent * rest_j          the reference pose
    W_j = W_parent * A_k (k drives j), else W_parent;   G_j = W_j * G0_j
    p_j = p_parent + G_parent * offset_j;   world = world_from_file(up_axis) * file frame
"""
import math

AXES = {"X": (1.0, 0.0, 0.0), "Y": (0.0, 1.0, 0.0), "Z": (0.0, 0.0, 1.0)}


def q_mul(a, b):
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return (aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw)


def q_conj(q):
    return (q[0], -q[1], -q[2], -q[3])


def q_axis(axis, angle):
    s = math.sin(0.5 * angle)
    x, y, z = AXES[axis]
    return (math.cos(0.5 * angle), s * x, s * y, s * z)


def q_rotate(q, v):
    w = q_mul(q_mul(q, (0.0, v[0], v[1], v[2])), q_conj(q))
    return (w[1], w[2], w[3])


def v_add(a, b):
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


class Body:
    """The tree of one skeleton_t message."""

    def __init__(self, names, parents, offsets, rest, joint_segment, joint_order, dof_joint, dof_component,
                 up_axis, end_site_segment=(), end_site_offset=()):
        self.names = list(names)
        self.parents = list(parents)
        self.offsets = [tuple(o) for o in offsets]
        self.joint_segment = list(joint_segment)
        self.joint_order = list(joint_order)
        self.dof_joint = list(dof_joint)
        self.dof_component = list(dof_component)
        self.end_site_segment = list(end_site_segment)
        self.end_site_offset = [tuple(o) for o in end_site_offset]
        # Y-up files: +90 deg about X takes file +Y (up) to world +Z, as kinematics.hpp does.
        self.world_from_file = q_axis("X", 0.5 * math.pi) if up_axis == "Y" else (1.0, 0.0, 0.0, 0.0)
        self.driven_by = {s: k for k, s in enumerate(self.joint_segment)}
        self.rest_global = []
        for j, r in enumerate(rest):
            r = tuple(r)
            p = self.parents[j]
            self.rest_global.append(r if p < 0 else q_mul(self.rest_global[p], r))

    @staticmethod
    def from_skeleton(msg):
        """The body of a decoded imupose.skeleton_t, or None when it carries none."""
        if msg.num_segments == 0:
            return None
        return Body(msg.segment_names, msg.segment_parent, msg.segment_offset, msg.segment_rest_rotation,
                    msg.body_joint_segment, msg.body_joint_order, msg.dof_joint, msg.dof_component,
                    msg.up_axis, msg.end_site_segment, msg.end_site_offset)

    def joint_rotations(self, angles):
        euler = [[0.0, 0.0, 0.0] for _ in self.joint_segment]
        for i, a in enumerate(angles):
            euler[self.dof_joint[i]][self.dof_component[i]] = a
        out = []
        for k, order in enumerate(self.joint_order):
            q = (1.0, 0.0, 0.0, 0.0)
            for c in range(3):
                q = q_mul(q, q_axis(order[c], euler[k][c]))
            out.append(q)
        return out

    def pose(self, angles):
        """(positions, rotations): per segment its origin (Z-up world, metres) and frame -> world."""
        if len(angles) != len(self.dof_joint):
            raise ValueError(f"{len(angles)} angles for a body with {len(self.dof_joint)} dofs")
        a = self.joint_rotations(angles)
        w = []
        rot = []
        pos = []
        for j, p in enumerate(self.parents):
            w_parent = w[p] if p >= 0 else (1.0, 0.0, 0.0, 0.0)
            k = self.driven_by.get(j)
            w.append(q_mul(w_parent, a[k]) if k is not None else w_parent)
            rot.append(q_mul(self.world_from_file, q_mul(w[j], self.rest_global[j])))
            pos.append((0.0, 0.0, 0.0) if p < 0 else v_add(pos[p], q_rotate(rot[p], self.offsets[j])))
        return pos, rot

    def positions(self, angles):
        return self.pose(angles)[0]

    def end_site_positions(self, angles):
        pos, rot = self.pose(angles)
        return [v_add(pos[s], q_rotate(rot[s], o)) for s, o in zip(self.end_site_segment, self.end_site_offset)]

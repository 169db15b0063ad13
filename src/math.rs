//! The project's math types and the one conversion boundary to parry's glam types.
//!
//! Conventions (docs/design.md §2): SI units, right-handed world frame with z up. A [`Twist`] is
//! `[v; ω]` — the moving part's reference-point velocity (m/s) and angular velocity (rad/s), world
//! axes. A [`Wrench`] is `[f; m]` — force (N) and moment about the reference point (N·m), world axes.

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3, Vector6};

/// `[v; ω]`: linear velocity of the moving part's reference point and angular velocity, world axes.
pub type Twist = Vector6<f64>;
/// `[f; m]`: force on the moving part and its moment about the reference point, world axes.
pub type Wrench = Vector6<f64>;
/// A rigid pose: the part's local frame expressed in the world frame.
pub type Pose = Isometry3<f64>;
/// A free vector (a direction, displacement, velocity or force); unit and frame as its use
/// states, world axes unless said otherwise.
pub type Vec3 = Vector3<f64>;
/// A point (m), in the frame its use states: world unless said otherwise.
pub type Pt3 = Point3<f64>;

/// A pose from a position (m) and a rotation vector (axis · angle, rad).
pub fn pose_from(position: Vec3, rotation: Vec3) -> Pose {
    Isometry3::from_parts(
        Translation3::from(position),
        UnitQuaternion::from_scaled_axis(rotation),
    )
}

/// `[f; ρ × f]`, `ρ = point − reference`: force `f` at `point` as a wrench about `reference`.
pub fn force_wrench(point: &Pt3, f: &Vec3, reference: &Pt3) -> Wrench {
    let m = (point - reference).cross(f);
    Vector6::new(f.x, f.y, f.z, m.x, m.y, m.z)
}

/// Two unit tangents completing the unit normal `n` to a right-handed orthonormal frame
/// `(t₁, t₂, n)`: `t₁` is orthogonal to `n` and to the world axis least aligned with it.
pub fn tangents(n: &Vec3) -> (Vec3, Vec3) {
    let a = n.abs();
    let axis = if a.x <= a.y && a.x <= a.z {
        Vector3::x()
    } else if a.y <= a.z {
        Vector3::y()
    } else {
        Vector3::z()
    };
    let t1 = axis.cross(n).normalize();
    (t1, n.cross(&t1))
}

/// The conversions to parry3d-f64's glam types, kept in one place.
pub mod to_parry {
    use super::{Pose, Vec3};
    use parry3d_f64::math::{Pose as PPose, Rotation as PRot, Vector as PVec};

    /// `v` as parry's vector, component for component.
    pub fn vector(v: &Vec3) -> PVec {
        PVec::new(v.x, v.y, v.z)
    }

    /// `p` as parry's pose: the same translation and unit quaternion, so both map a local point
    /// to the same world point.
    pub fn pose(p: &Pose) -> PPose {
        let q = p.rotation.quaternion();
        PPose::from_parts(
            vector(&p.translation.vector),
            PRot::from_xyzw(q.i, q.j, q.k, q.w),
        )
    }

    /// A parry vector back as ours, component for component.
    pub fn from_vector(v: PVec) -> Vec3 {
        Vec3::new(v.x, v.y, v.z)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parry_pose_transforms_points_like_nalgebra() {
        let p = pose_from(Vec3::new(0.1, -0.2, 0.3), Vec3::new(0.3, -0.5, 0.7));
        let x = Pt3::new(0.4, 0.5, -0.6);
        let a = p * x;
        let b = to_parry::pose(&p) * to_parry::vector(&x.coords);
        assert!((a.coords - to_parry::from_vector(b)).norm() < 1e-12);
    }
}

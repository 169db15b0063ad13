//! Counter-based randomness (docs/design.md §5): every draw is a pure function of
//! `(seed, sample index, draw number)` made of 32-bit integer operations only, so the WGSL twin
//! reproduces the integer outputs bit for bit and any sample can be regenerated from its index.
//!
//! The hash is `pcg4d` (Jarzynski & Olano, "Hash Functions for GPU Rendering", JCGT 2020) of
//! `(seed, index_lo, index_hi, draw)`. Uniforms keep the top 24 bits, so they are exact in `f32`.
//! The distributions are computed in `f64` here and in `f32` on the GPU.

use crate::math::Vec3;
use nalgebra::Vector6;
use std::f64::consts::TAU;

/// Draw numbers of one sample.
pub mod draw {
    /// The start-position error `δp` (world axes, `p = p₀ + δp`): uniform in the 3-ball of radius
    /// `uncertainty.position` (m).
    pub const POSITION: u32 = 0;
    /// The start-orientation error `ω`, a rotation vector in world axes (`R = exp(ω)·R₀`):
    /// uniform in the 3-ball of radius `uncertainty.orientation` (rad).
    pub const ORIENTATION: u32 = 1;
    /// The commanded direction: uniform on the cap of half-angle `uncertainty.velocity` (rad)
    /// about `motion.direction`.
    pub const DIRECTION: u32 = 2;
    /// The sensor error uses two draws: `SENSOR` and `SENSOR + 1`.
    pub const SENSOR: u32 = 3;
}

/// The `pcg4d` hash: four 32-bit words to four, wrapping arithmetic throughout.
pub fn pcg4d([mut x, mut y, mut z, mut w]: [u32; 4]) -> [u32; 4] {
    let lcg = |v: u32| v.wrapping_mul(1664525).wrapping_add(1013904223);
    (x, y, z, w) = (lcg(x), lcg(y), lcg(z), lcg(w));
    let mix = |x: &mut u32, y: &mut u32, z: &mut u32, w: &mut u32| {
        *x = x.wrapping_add(y.wrapping_mul(*w));
        *y = y.wrapping_add(z.wrapping_mul(*x));
        *z = z.wrapping_add(x.wrapping_mul(*y));
        *w = w.wrapping_add(y.wrapping_mul(*z));
    };
    mix(&mut x, &mut y, &mut z, &mut w);
    (x, y, z, w) = (x ^ x >> 16, y ^ y >> 16, z ^ z >> 16, w ^ w >> 16);
    mix(&mut x, &mut y, &mut z, &mut w);
    [x, y, z, w]
}

/// Four random words for draw `draw` of sample `index` under `seed`.
pub fn words(seed: u32, index: u64, draw: u32) -> [u32; 4] {
    pcg4d([seed, index as u32, (index >> 32) as u32, draw])
}

/// Uniform in `[0, 1)` from the top 24 bits: `k · 2⁻²⁴`.
pub fn unit(x: u32) -> f64 {
    (x >> 8) as f64 * (1.0 / 16_777_216.0)
}

/// Uniform in `(0, 1]`: `(k + 1) · 2⁻²⁴`, safe under a logarithm.
pub fn unit_open(x: u32) -> f64 {
    ((x >> 8) + 1) as f64 * (1.0 / 16_777_216.0)
}

/// Uniform in the 3-ball of `radius`: direction from `cos θ` and `φ` uniform, radius `r·∛u`.
pub fn ball3(u: [u32; 4], radius: f64) -> Vec3 {
    let a = unit(u[0]);
    let z = 1.0 - 2.0 * a;
    let phi = TAU * unit(u[1]);
    // 1 − z² = 4a(1 − a), without the cancellation near the poles (the WGSL twin is f32).
    let s = 2.0 * (a * (1.0 - a)).sqrt();
    let r = radius * unit(u[2]).cbrt();
    Vec3::new(s * phi.cos(), s * phi.sin(), z) * r
}

/// Uniform on the spherical cap of half-angle `half_angle` (rad) about the unit vector `axis`:
/// `cos θ` uniform in `[cos α, 1]`, written `1 − u·2sin²(α/2)` to keep small caps exact.
pub fn cap(u: [u32; 4], axis: &Vec3, half_angle: f64) -> Vec3 {
    let h = (half_angle / 2.0).sin();
    let x = unit(u[0]) * 2.0 * h * h;
    let cos_t = 1.0 - x;
    // sin θ from 1 − cos θ = x directly: √(1 − cos²θ) loses half the digits of a small cap in f32.
    let sin_t = (x * (2.0 - x)).sqrt();
    let phi = TAU * unit(u[1]);
    let (b1, b2) = orthonormal_basis(axis);
    b1 * (sin_t * phi.cos()) + b2 * (sin_t * phi.sin()) + axis * cos_t
}

/// Two unit vectors completing `n` (unit) to a right-handed orthonormal basis, branch-free but
/// for the sign (Duff et al., "Building an Orthonormal Basis, Revisited", JCGT 2017).
pub fn orthonormal_basis(n: &Vec3) -> (Vec3, Vec3) {
    let sign = 1.0f64.copysign(n.z);
    let a = -1.0 / (sign + n.z);
    let b = n.x * n.y * a;
    (
        Vec3::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x),
        Vec3::new(b, sign + n.y * n.y * a, -n.y),
    )
}

/// Uniform in the 6-ball of `radius`: the first six coordinates of a uniform point on the
/// 7-sphere (eight Box–Muller normals, normalised), which needs no radius draw.
pub fn ball6(u: [u32; 4], v: [u32; 4], radius: f64) -> Vector6<f64> {
    let pairs = [(u[0], u[1]), (u[2], u[3]), (v[0], v[1]), (v[2], v[3])];
    let mut g = [0.0; 8];
    for (k, &(a, b)) in pairs.iter().enumerate() {
        let r = (-2.0 * unit_open(a).ln()).sqrt();
        let t = TAU * unit(b);
        g[2 * k] = r * t.cos();
        g[2 * k + 1] = r * t.sin();
    }
    let norm = g.iter().map(|x| x * x).sum::<f64>().sqrt();
    Vector6::from_fn(|i, _| g[i] / norm * radius)
}

/// xorshift64*, uniform in [−1, 1): the unit tests' random inputs (not the sampler's draws).
#[cfg(test)]
pub(crate) fn test_uniform(s: &mut u64) -> f64 {
    *s ^= *s >> 12;
    *s ^= *s << 25;
    *s ^= *s >> 27;
    (s.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 52) as f64 - 1.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pcg4d_is_a_pure_function_of_its_counter() {
        assert_eq!(words(7, 1 << 40, 2), words(7, 1 << 40, 2));
        assert_ne!(words(7, 1 << 40, 2), words(7, 1 << 40, 3));
        assert_ne!(words(7, 1, 0), words(7, 1 << 32, 0));
        assert_ne!(words(7, 1, 0), words(8, 1, 0));
    }

    #[test]
    fn uniforms_span_their_ranges() {
        assert_eq!(unit(0), 0.0);
        assert_eq!(unit(u32::MAX), 1.0 - 1.0 / 16_777_216.0);
        assert_eq!(unit_open(u32::MAX), 1.0);
        assert!(unit_open(0) > 0.0);
    }

    #[test]
    fn the_basis_is_orthonormal_for_any_axis() {
        for n in [
            Vec3::z(),
            -Vec3::z(),
            Vec3::x(),
            Vec3::new(0.3, -0.4, 0.1).normalize(),
        ] {
            let (a, b) = orthonormal_basis(&n);
            assert!((a.norm() - 1.0).abs() < 1e-12 && (b.norm() - 1.0).abs() < 1e-12);
            assert!(a.dot(&b).abs() < 1e-12 && a.dot(&n).abs() < 1e-12);
            assert!((a.cross(&b) - n).norm() < 1e-12);
        }
    }
}

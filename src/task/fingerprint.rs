//! The task fingerprint: a digest of everything in a task that decides what its samples become,
//! so that `comply merge` can refuse shard reports of different tasks.
//!
//! It covers the values as written (with defaults filled in) — parts, shapes, poses, motion,
//! uncertainty, contact settings, the goal and `sampling.keep` — and the bytes of every mesh file
//! read. It leaves out the task's `name` and `sampling.samples` and `sampling.seed`, which the
//! command line may override and the report states (merge checks them on their own). Hashing the
//! inputs, not derived floats, keeps it the same on every machine: derived values pass through
//! `sin`/`cos`, which differ between C libraries in the last bit. FNV-1a, 64 bits: it catches
//! mistakes, it is no defence against forgery.

use super::file::*;
use std::collections::HashMap;

const OFFSET: u64 = 0xcbf2_9ce4_8422_2325;
const PRIME: u64 = 0x0000_0100_0000_01b3;

/// FNV-1a (64-bit) of `bytes`.
pub fn digest(bytes: &[u8]) -> u64 {
    let mut h = Fnv(OFFSET);
    h.bytes(bytes);
    h.0
}

struct Fnv(u64);

impl Fnv {
    fn bytes(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 ^= b as u64;
            self.0 = self.0.wrapping_mul(PRIME);
        }
    }

    /// A length-prefixed field, so that no two different sequences of fields hash alike.
    fn field(&mut self, key: &str, value: &[u8]) {
        self.bytes(&(key.len() as u64).to_le_bytes());
        self.bytes(key.as_bytes());
        self.bytes(&(value.len() as u64).to_le_bytes());
        self.bytes(value);
    }

    fn f64(&mut self, key: &str, x: f64) {
        // −0 and +0 are the same number.
        self.field(key, &(x + 0.0).to_bits().to_le_bytes());
    }

    fn vector(&mut self, key: &str, v: Option<&S<[S<f64>; 3]>>) {
        let v = v.map_or([0.0; 3], |v| v.get_ref().each_ref().map(|c| *c.get_ref()));
        for (k, c) in v.iter().enumerate() {
            self.f64(&format!("{key}[{k}]"), *c);
        }
    }

    fn str(&mut self, key: &str, s: &str) {
        self.field(key, s.trim().as_bytes());
    }

    fn pose(&mut self, key: &str, p: &PoseFile) {
        self.vector(&format!("{key}.position"), p.position.as_ref());
        self.vector(&format!("{key}.rotation"), p.rotation.as_ref());
    }

    fn shape(&mut self, key: &str, s: &ShapeFile, meshes: &HashMap<String, u64>) {
        if let Some(b) = &s.box_ {
            self.vector(&format!("{key}.box"), Some(b));
        }
        if let Some(m) = &s.mesh {
            self.str(&format!("{key}.mesh"), m.get_ref());
            let units = s.units.as_ref().map_or("m", |u| u.get_ref().as_str());
            self.str(&format!("{key}.units"), units);
            let d = meshes.get(key).copied().unwrap_or(0);
            self.field(&format!("{key}.mesh.bytes"), &d.to_le_bytes());
            // Hashed only when given, so that tasks without it keep their fingerprints.
            if let Some(how) = &s.decompose {
                self.str(&format!("{key}.decompose"), how.get_ref());
            }
        }
    }
}

/// The fingerprint of a validated task file, `fnv1a64:` and 16 hex digits; `meshes` holds the
/// digests of the mesh files by shape key.
pub(super) fn of(f: &TaskFile, meshes: &HashMap<String, u64>) -> String {
    let mut h = Fnv(OFFSET);
    h.str("moving.name", f.moving.name.get_ref());
    h.shape("moving.shape", f.moving.shape.get_ref(), meshes);
    h.pose("moving.pose", &f.moving.pose);
    // Hashed only when given, so that tasks without it keep their fingerprints.
    if let Some(r) = &f.moving.reference {
        h.vector("moving.reference", Some(r));
    }
    for (i, part) in f.fixed.get_ref().iter().enumerate() {
        let key = format!("fixed[{i}]");
        h.str(&format!("{key}.name"), part.name.get_ref());
        h.pose(&format!("{key}.pose"), &part.pose);
        if let Some(s) = &part.shape {
            h.shape(&format!("{key}.shape"), s.get_ref(), meshes);
        }
        for (j, piece) in part.pieces.iter().flat_map(|p| p.get_ref()).enumerate() {
            let pkey = format!("{key}.pieces[{j}]");
            h.str(&format!("{pkey}.name"), piece.name.get_ref());
            h.shape(&format!("{pkey}.shape"), piece.shape.get_ref(), meshes);
            h.pose(&format!("{pkey}.pose"), &piece.pose);
        }
    }
    h.vector("motion.direction", Some(&f.motion.direction));
    h.f64("motion.travel", *f.motion.travel.get_ref());
    let u = &f.uncertainty;
    h.f64("uncertainty.position", *u.position.get_ref());
    h.f64("uncertainty.orientation", *u.orientation.get_ref());
    h.f64("uncertainty.velocity", *u.velocity.get_ref());
    h.f64("uncertainty.force", *u.force.get_ref());
    let c = &f.contact;
    h.f64("contact.tolerance", *c.tolerance.get_ref());
    h.f64("contact.applied_force", *c.applied_force.get_ref());
    h.f64("contact.length_scale", *c.length_scale.get_ref());
    // Hashed only when given and not zero, so frictionless tasks keep the fingerprints (and the
    // maps) they had before the key existed.
    if let Some(mu) = c.friction.as_ref().filter(|mu| *mu.get_ref() != 0.0) {
        h.f64("contact.friction", *mu.get_ref());
    }
    // Likewise the crease angle, when given and not the default 20°.
    let default_crease = crate::geometry::DEFAULT_CREASE_ANGLE.to_degrees();
    if let Some(a) = c
        .crease_angle
        .as_ref()
        .filter(|a| (*a.get_ref() - default_crease).abs() > 1e-12)
    {
        h.f64("contact.crease_angle", *a.get_ref());
    }
    if let Some(g) = &f.goal {
        for (i, l) in g.contacts.iter().flat_map(|c| c.get_ref()).enumerate() {
            h.str(&format!("goal.contacts[{i}]"), l.get_ref());
        }
        if let Some(p) = &g.pose {
            h.pose("goal.pose", p.get_ref());
        }
        if let Some(t) = &g.track {
            h.vector("goal.track", Some(t));
        }
    }
    let keep = f.sampling.as_ref().and_then(|s| s.keep.as_ref()).map_or(
        super::Sampling::default().keep as u64,
        |k| match *k.get_ref() {
            super::file::Integer::Int(i) => i as u64,
            // Refused by validation before any fingerprint is taken.
            super::file::Integer::Float(x) => x.to_bits(),
        },
    );
    h.field("sampling.keep", &keep.to_le_bytes());
    format!("fnv1a64:{:016x}", h.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv1a_matches_its_reference_values() {
        assert_eq!(digest(b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(digest(b"a"), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(digest(b"foobar"), 0x8594_4171_f739_67e8);
    }
}

//! Any bytes as a Wavefront OBJ file: a repaired mesh or a `MeshError`, never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;

#[path = "mesh_common.rs"]
mod mesh_common;

fuzz_target!(|data: &[u8]| {
    if let Ok((mesh, _repair)) = comply::geometry::mesh::read_obj(data) {
        mesh_common::exercise(mesh);
    }
});

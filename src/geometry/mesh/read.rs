//! Reading meshes from bytes: STL, binary or ASCII (stl_io), and Wavefront OBJ (tobj). Readers
//! take bytes, not paths, so that the fuzz targets drive exactly the code the task loader runs.
//! Each returns the mesh [repaired](TriangleMesh::repaired), as files from CAD exporters need,
//! with what the repair changed.

use super::{MeshError, Repair, TriangleMesh};
use std::io::Cursor;
use std::path::Path;

/// A mesh file format, chosen by the file's extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MeshFormat {
    /// STL, binary or ASCII (`.stl`).
    Stl,
    /// Wavefront OBJ (`.obj`).
    Obj,
}

impl MeshFormat {
    /// `.stl` or `.obj`, in any case.
    pub fn of(path: &Path) -> Option<Self> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "stl" => Some(MeshFormat::Stl),
            "obj" => Some(MeshFormat::Obj),
            _ => None,
        }
    }

    /// The format's name as messages write it: `STL` or `OBJ`.
    pub fn name(self) -> &'static str {
        match self {
            MeshFormat::Stl => "STL",
            MeshFormat::Obj => "OBJ",
        }
    }
}

/// Reads a mesh in `format` from `bytes`, in the file's own units, and repairs it.
pub fn read_mesh(bytes: &[u8], format: MeshFormat) -> Result<(TriangleMesh, Repair), MeshError> {
    match format {
        MeshFormat::Stl => read_stl(bytes),
        MeshFormat::Obj => read_obj(bytes),
    }
}

fn unreadable(format: &'static str, why: impl ToString) -> MeshError {
    MeshError::Unreadable {
        format,
        why: why.to_string(),
    }
}

/// Binary STL: an 80-byte header of free text, a little-endian `u32` triangle count, then 50
/// bytes per triangle. ASCII STL starts `solid `. A binary file whose header happens to start with
/// `solid ` (some CAD exporters write that) is recognised by its size.
pub fn read_stl(bytes: &[u8]) -> Result<(TriangleMesh, Repair), MeshError> {
    let binary_size = bytes
        .get(80..84)
        .map(|c| 84 + 50 * u32::from_le_bytes([c[0], c[1], c[2], c[3]]) as u64);
    let ascii = bytes.starts_with(b"solid ") && binary_size != Some(bytes.len() as u64);
    let mut data = bytes.to_vec();
    if !ascii {
        match binary_size {
            None => {
                return Err(unreadable(
                    "STL",
                    format!(
                        "{} bytes is too short for a binary STL header (84 bytes) and it does not start with `solid `",
                        bytes.len()
                    ),
                ));
            }
            Some(size) if (bytes.len() as u64) < size => {
                let count = (size - 84) / 50;
                return Err(unreadable(
                    "STL",
                    format!(
                        "as binary STL its header announces {count} triangles ({size} bytes) but the file has {} bytes (truncated, or not an STL file)",
                        bytes.len()
                    ),
                ));
            }
            Some(_) => {
                // stl_io takes a header starting with `solid ` for ASCII; the header is free
                // text, so it is blanked for the reader.
                data[..80].fill(b' ');
            }
        }
    }
    let mesh = stl_io::read_stl(&mut Cursor::new(data)).map_err(|e| unreadable("STL", e))?;
    let points = mesh
        .vertices
        .iter()
        .map(|v| v.0.map(|c| c as f64))
        .collect();
    let triangles = mesh.faces.iter().map(|f| f.vertices).collect();
    TriangleMesh::repaired(points, triangles)
}

/// The statements of an OBJ file that make its geometry — `v`, `f`, `o`, `g` — with each face
/// vertex's texture-coordinate and normal references cut (`7/3/2` → `7`), and `\`-continued
/// lines joined. Everything else is left out, so tobj never parses what comply does not use
/// (its texture-coordinate indexing overflows on absurd indices).
fn obj_geometry(bytes: &[u8]) -> Vec<u8> {
    let mut joined: Vec<u8> = Vec::with_capacity(bytes.len());
    let mut lines = bytes.split(|&b| b == b'\n').peekable();
    let mut out = Vec::with_capacity(bytes.len());
    while let Some(line) = lines.next() {
        let line = line.strip_suffix(b"\r").unwrap_or(line);
        if let Some(head) = line.strip_suffix(b"\\") {
            joined.extend_from_slice(head);
            joined.push(b' ');
            if lines.peek().is_some() {
                continue;
            }
        } else {
            joined.extend_from_slice(line);
        }
        let text = joined.trim_ascii_start();
        let mut words = text
            .split(|b| b.is_ascii_whitespace())
            .filter(|w| !w.is_empty());
        match words.next() {
            Some(b"v") | Some(b"o") | Some(b"g") => out.extend_from_slice(text),
            Some(b"f") => {
                out.push(b'f');
                for w in words {
                    out.push(b' ');
                    out.extend_from_slice(w.split(|&b| b == b'/').next().unwrap_or(w));
                }
            }
            _ => {}
        }
        out.push(b'\n');
        joined.clear();
    }
    out
}

/// Wavefront OBJ: the `v` and `f` lines of every object and group (polygons fanned into
/// triangles); normals, texture coordinates, materials, points and lines are ignored.
pub fn read_obj(bytes: &[u8]) -> Result<(TriangleMesh, Repair), MeshError> {
    let bytes = &obj_geometry(bytes)[..];
    // Options behind tobj features that another crate might enable keep their defaults.
    #[allow(clippy::needless_update)]
    let options = tobj::LoadOptions {
        triangulate: true,
        single_index: false,
        ignore_points: true,
        ignore_lines: true,
        ..Default::default()
    };
    let (models, _) = tobj::load_obj_buf(&mut Cursor::new(bytes), &options, |_| {
        Err(tobj::LoadError::OpenFileFailed)
    })
    .map_err(|e| unreadable("OBJ", e))?;
    let mut points: Vec<[f64; 3]> = Vec::new();
    let mut triangles = Vec::new();
    for model in &models {
        let m = &model.mesh;
        let base = points.len();
        points.extend(m.positions.chunks_exact(3).map(|c| [c[0], c[1], c[2]]));
        let n = points.len() - base;
        for t in m.indices.chunks_exact(3) {
            let t = [t[0] as usize, t[1] as usize, t[2] as usize];
            if t.iter().any(|&i| i >= n) {
                return Err(unreadable(
                    "OBJ",
                    "a face names a vertex that does not exist",
                ));
            }
            triangles.push(t.map(|i| base + i));
        }
    }
    TriangleMesh::repaired(points, triangles)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn binary_cube(header: &[u8]) -> Vec<u8> {
        let (p, t) = crate::geometry::mesh::tests::cube();
        let tris: Vec<stl_io::Triangle> = t
            .iter()
            .map(|t| stl_io::Triangle {
                normal: stl_io::Normal::new([0.0; 3]),
                vertices: t.map(|i| stl_io::Vertex::new(p[i].map(|c| c as f32))),
            })
            .collect();
        let mut out = Vec::new();
        stl_io::write_stl(&mut out, tris.iter()).unwrap();
        out[..header.len()].copy_from_slice(header);
        out
    }

    #[test]
    fn binary_stl_with_a_solid_header_is_read_as_binary() {
        let (m, _) = read_stl(&binary_cube(b"solid exported by a CAD tool")).unwrap();
        assert_eq!((m.vertices.len(), m.triangles.len()), (8, 12));
    }

    #[test]
    fn truncated_and_tiny_stl_files_say_so() {
        let full = binary_cube(b"");
        let e = read_stl(&full[..full.len() - 7]).unwrap_err().to_string();
        assert!(e.contains("announces 12 triangles"), "{e}");
        let e = read_stl(b"\x00\x01").unwrap_err().to_string();
        assert!(e.contains("too short"), "{e}");
    }

    #[test]
    fn ascii_stl_and_obj_read_the_same_cube() {
        let stl = b"solid cube\n".iter().copied().chain(
            {
                let (p, t) = crate::geometry::mesh::tests::cube();
                let mut s = String::new();
                for t in t {
                    s += "facet normal 0 0 0\nouter loop\n";
                    for i in t {
                        s += &format!("vertex {} {} {}\n", p[i][0], p[i][1], p[i][2]);
                    }
                    s += "endloop\nendfacet\n";
                }
                s + "endsolid cube\n"
            }
            .into_bytes(),
        );
        let (a, _) = read_stl(&stl.collect::<Vec<u8>>()).unwrap();
        let (p, t) = crate::geometry::mesh::tests::cube();
        let mut obj = String::new();
        for v in &p {
            obj += &format!("v {} {} {}\n", v[0], v[1], v[2]);
        }
        for t in &t {
            obj += &format!("f {} {} {}\n", t[0] + 1, t[1] + 1, t[2] + 1);
        }
        let (b, _) = read_obj(obj.as_bytes()).unwrap();
        assert_eq!(a.vertices, b.vertices);
        assert!((a.volume() - 1.0).abs() < 1e-12 && (b.volume() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn obj_texture_and_normal_references_are_cut_before_tobj_sees_them() {
        let obj = b"mtllib x.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 \\\n 1\nvt 0 0\nvn 0 0 1\n\
            usemtl m\nf 1/1/1 3/99999999999999999999/1 2//1\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";
        let (m, _) = read_obj(obj).unwrap();
        assert_eq!((m.vertices.len(), m.triangles.len()), (4, 4));
        assert!((m.volume() - 1.0 / 6.0).abs() < 1e-12);
    }

    #[test]
    fn an_empty_obj_holds_no_triangles() {
        assert_eq!(read_obj(b""), Err(MeshError::Empty));
        assert_eq!(read_obj(b"# nothing\nv 0 0 0\n"), Err(MeshError::Empty));
    }
}

//! Reading an input file with a bound: a path that is not a regular file (`/dev/zero`, a FIFO, a
//! socket — or a link to one) is refused before it is opened, and a file larger than the limit
//! for its kind is refused by its size, so no input can make comply read without end, block on
//! a FIFO, or take memory out of proportion to a real task.

use std::io::Read;
use std::path::Path;

/// The largest task file (TOML) read: 4 MiB.
pub const MAX_TASK_BYTES: u64 = 4 << 20;
/// The largest mesh file (STL, OBJ) read: 256 MiB (five million binary STL triangles).
pub const MAX_MESH_BYTES: u64 = 256 << 20;
/// The largest report (JSON) read: 256 MiB.
pub const MAX_REPORT_BYTES: u64 = 256 << 20;
/// The largest `.cmap` file read: 512 MiB.
pub const MAX_MAP_BYTES: u64 = 512 << 20;

/// The bytes of the regular file at `path` (links followed), at most `limit` of them; `what`
/// names the kind of file in the error ("a task file").
pub fn read_bounded(path: &Path, limit: u64, what: &str) -> std::io::Result<Vec<u8>> {
    let meta = std::fs::metadata(path)?;
    if meta.is_dir() {
        return Err(std::io::Error::new(
            std::io::ErrorKind::IsADirectory,
            "it is a folder",
        ));
    }
    if !meta.is_file() {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            format!("it is not a regular file (a device, FIFO or socket), and {what} must be one"),
        ));
    }
    let too_large = |size: u64| {
        std::io::Error::new(
            std::io::ErrorKind::FileTooLarge,
            format!(
                "it is {}, more than the {} {what} may be",
                bytes(size),
                bytes(limit)
            ),
        )
    };
    if meta.len() > limit {
        return Err(too_large(meta.len()));
    }
    let mut data = Vec::with_capacity(meta.len() as usize);
    std::fs::File::open(path)?
        .take(limit + 1)
        .read_to_end(&mut data)?;
    if data.len() as u64 > limit {
        return Err(too_large(data.len() as u64));
    }
    Ok(data)
}

/// A byte count as people read it: `512 MiB`, `1.5 GiB`, `300 bytes`.
fn bytes(n: u64) -> String {
    const UNITS: [&str; 4] = ["KiB", "MiB", "GiB", "TiB"];
    if n < 1024 {
        return format!("{n} bytes");
    }
    let mut x = n as f64 / 1024.0;
    let mut unit = 0;
    while x >= 1024.0 && unit + 1 < UNITS.len() {
        x /= 1024.0;
        unit += 1;
    }
    if x.fract() == 0.0 {
        format!("{x:.0} {}", UNITS[unit])
    } else {
        format!("{x:.1} {}", UNITS[unit])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_read_as_people_say_them() {
        assert_eq!(bytes(300), "300 bytes");
        assert_eq!(bytes(MAX_MAP_BYTES), "512 MiB");
        assert_eq!(bytes(3 << 29), "1.5 GiB");
    }
}

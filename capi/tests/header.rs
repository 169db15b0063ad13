//! `include/comply.h` is what cbindgen makes of `src/lib.rs` today: a change to the ABI that is
//! not regenerated into the checked-in header fails here. `COMPLY_BLESS=1` rewrites the header.

use std::path::Path;

#[test]
fn the_checked_in_header_is_what_cbindgen_generates() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let config = cbindgen::Config::from_file(dir.join("cbindgen.toml")).expect("cbindgen.toml");
    let mut generated = Vec::new();
    cbindgen::Builder::new()
        .with_config(config)
        .with_src(dir.join("src/lib.rs"))
        .generate()
        .expect("cbindgen reads src/lib.rs")
        .write(&mut generated);
    let header = dir.join("../include/comply.h");
    if std::env::var_os("COMPLY_BLESS").is_some() {
        std::fs::write(&header, &generated).expect("include/comply.h is writable");
    }
    let checked_in = std::fs::read(&header).unwrap_or_default();
    assert!(
        checked_in == generated,
        "include/comply.h differs from what cbindgen generates from capi/src/lib.rs; regenerate it with `COMPLY_BLESS=1 cargo test --release -p comply-c --test header` and commit it.\n--- generated ---\n{}",
        String::from_utf8_lossy(&generated)
    );
}

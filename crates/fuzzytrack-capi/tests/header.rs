//! The committed header `include/fuzzytrack.h` is what cbindgen makes of `src/` today.
//! Regenerate it with `FT_BLESS=1 cargo test -p fuzzytrack-capi --test header`.

use std::path::Path;

#[test]
fn committed_header_is_current() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let config = cbindgen::Config::from_file(dir.join("cbindgen.toml")).expect("cbindgen.toml");
    let mut generated = Vec::new();
    cbindgen::Builder::new()
        .with_config(config)
        .with_src(dir.join("src/lib.rs"))
        .with_src(dir.join("src/error.rs"))
        .with_src(dir.join("src/controller.rs"))
        .with_src(dir.join("src/fis.rs"))
        .with_src(dir.join("src/robot.rs"))
        .generate()
        .expect("cbindgen parses src/")
        .write(&mut generated);
    let generated = String::from_utf8(generated).expect("UTF-8");
    let path = dir.join("include/fuzzytrack.h");
    if std::env::var_os("FT_BLESS").is_some() {
        std::fs::write(&path, &generated).expect("write the header");
    }
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        committed == generated,
        "include/fuzzytrack.h is not current: regenerate it with \
         FT_BLESS=1 cargo test -p fuzzytrack-capi --test header"
    );
}

#[test]
fn every_source_file_is_given_to_cbindgen() {
    // with_src takes files one by one: a new module must be added above, or its functions
    // would silently be missing from the header.
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    files.sort();
    assert_eq!(
        files,
        ["controller.rs", "error.rs", "fis.rs", "lib.rs", "robot.rs"]
    );
}

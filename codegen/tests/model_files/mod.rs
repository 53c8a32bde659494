//! The model files the snapshot tests of the code generator visit.

use std::path::{Path, PathBuf};

/// The `.plant` files directly in `models/<directory>` (`""` for `models/` itself), sorted by
/// name, the order the snapshot tests visit them in.
pub fn plant_files(directory: &str) -> Vec<PathBuf> {
    let directory = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../models")
        .join(directory);
    let mut files: Vec<PathBuf> = std::fs::read_dir(&directory)
        .unwrap_or_else(|error| panic!("{}: {error}", directory.display()))
        .map(|entry| entry.expect("directory entry").path())
        .filter(|path| {
            path.extension()
                .is_some_and(|extension| extension == "plant")
        })
        .collect();
    files.sort();
    files
}

/// The file name of `path`, the suffix of its snapshots (`<test>@<file name>.snap`).
pub fn file_name(path: &Path) -> String {
    path.file_name()
        .map(|name| name.to_string_lossy().into_owned())
        .unwrap_or_default()
}

//! The crates whose integration tests are one binary (`plantc-tests`, `plantc-runtime`,
//! `plantc-identify`: `autotests = false` and `tests/main.rs`, ARCHITECTURE.md "Build times")
//! run a test file only if `tests/main.rs` declares it; a file added beside the others but not
//! declared there would never run. This test fails on such a file.

use std::path::Path;

/// The test directories holding one binary's modules, relative to the workspace root.
const ONE_BINARY_DIRECTORIES: [&str; 3] = ["tests/tests", "runtime/tests", "identify/tests"];

#[test]
fn every_test_file_is_a_module_of_its_crate_s_one_test_binary() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    for directory in ONE_BINARY_DIRECTORIES {
        let folder = root.join(directory);
        let main = std::fs::read_to_string(folder.join("main.rs"))
            .unwrap_or_else(|error| panic!("{directory}/main.rs: {error}"));
        let declared: Vec<&str> = main
            .lines()
            .filter_map(|line| line.trim().strip_prefix("mod "))
            .filter_map(|rest| rest.strip_suffix(';'))
            .collect();
        let mut modules = 0;
        for entry in std::fs::read_dir(&folder).expect("the test directory") {
            let path = entry.expect("a directory entry").path();
            let name = path
                .file_stem()
                .map(|stem| stem.to_string_lossy().into_owned())
                .unwrap_or_default();
            let is_module = if path.is_dir() {
                path.join("mod.rs").is_file()
            } else {
                path.extension().is_some_and(|extension| extension == "rs") && name != "main"
            };
            if is_module {
                modules += 1;
                assert!(
                    declared.contains(&name.as_str()),
                    "{directory}/{name} is not declared in {directory}/main.rs (add `mod {name};`), \
                     so its tests never run"
                );
            }
        }
        assert_eq!(
            modules,
            declared.len(),
            "{directory}/main.rs declares a module that is not a file beside it"
        );
    }
}

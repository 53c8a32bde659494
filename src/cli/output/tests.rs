use std::path::{Path, PathBuf};

use super::*;

fn previous_if_marked(directory: &Path) -> bool {
    directory.join("MARK").is_file()
}

fn policy(force: bool) -> Policy<'static> {
    Policy {
        what: "test output",
        is_previous: previous_if_marked,
        force,
        inputs: &[],
    }
}

/// The entries of `directory`, sorted.
fn listing(directory: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(directory)
        .expect("listing")
        .map(|entry| {
            entry
                .expect("entry")
                .file_name()
                .to_string_lossy()
                .into_owned()
        })
        .collect();
    names.sort();
    names
}

fn write_set(
    destination: &Path,
    files: &[(&str, &str)],
    force: bool,
) -> Result<PathBuf, OutputError> {
    let set = OutputSet::directory(destination, &policy(force))?;
    for (name, contents) in files {
        set.write(name, contents.as_bytes())?;
    }
    set.commit()
}

/// The pid of a process that has exited (and, on any sane system, not been reused yet).
fn dead_pid() -> u32 {
    let mut child = std::process::Command::new("true")
        .spawn()
        .expect("spawn `true`");
    let pid = child.id();
    child.wait().expect("wait");
    pid
}

#[test]
fn a_new_set_appears_whole_and_leaves_nothing_beside_it() {
    let root = tempfile::tempdir().expect("temp dir");
    let out = root.path().join("out");
    let set = OutputSet::directory(&out, &policy(false)).expect("open");
    set.write("MARK", b"").expect("write");
    set.write("src/lib.rs", b"fn f() {}").expect("nested write");
    assert!(
        !out.exists(),
        "nothing at the destination before the commit"
    );
    set.commit().expect("commit");
    assert_eq!(listing(&out), ["MARK", "src"]);
    assert_eq!(listing(root.path()), ["out"]);
}

#[test]
fn a_previous_output_is_replaced_in_one_step_and_a_foreign_one_only_with_force() {
    let root = tempfile::tempdir().expect("temp dir");
    let out = root.path().join("out");
    write_set(&out, &[("MARK", ""), ("old.txt", "old")], false).expect("first");
    write_set(&out, &[("MARK", ""), ("new.txt", "new")], false).expect("replaces its own");
    assert_eq!(listing(&out), ["MARK", "new.txt"]);
    assert_eq!(listing(root.path()), ["out"]);

    let foreign = root.path().join("foreign");
    std::fs::create_dir(&foreign).expect("mkdir");
    std::fs::write(foreign.join("notes.txt"), "mine").expect("write");
    let refused = write_set(&foreign, &[("MARK", "")], false).expect_err("foreign");
    assert!(refused.to_string().contains("--force"), "{refused}");
    assert_eq!(listing(&foreign), ["notes.txt"]);
    write_set(&foreign, &[("MARK", "")], true).expect("forced");
    assert_eq!(listing(&foreign), ["MARK"]);
    assert_eq!(listing(root.path()), ["foreign", "out"]);
}

#[test]
fn a_set_dropped_before_its_commit_leaves_the_destination_as_it_was() {
    let root = tempfile::tempdir().expect("temp dir");
    let out = root.path().join("out");
    write_set(&out, &[("MARK", ""), ("kept.txt", "kept")], false).expect("first");
    {
        let set = OutputSet::directory(&out, &policy(false)).expect("open");
        set.write("MARK", b"").expect("write");
        set.write("half.txt", b"half").expect("write");
        // An error in the command: the set goes out of scope uncommitted.
    }
    assert_eq!(listing(&out), ["MARK", "kept.txt"]);
    assert_eq!(listing(root.path()), ["out"]);
}

#[test]
fn leftovers_of_killed_runs_are_cleaned_and_a_retired_output_restored() {
    let root = tempfile::tempdir().expect("temp dir");
    let out = root.path().join("out");
    let dead = dead_pid();
    // A run killed between retiring the previous output and renaming its new one in.
    let retired = root.path().join(format!(".out.plantc-retired-{dead}"));
    std::fs::create_dir(&retired).expect("mkdir");
    std::fs::write(retired.join("MARK"), "").expect("write");
    std::fs::write(retired.join("previous.txt"), "previous").expect("write");
    let staging = root.path().join(format!(".out.plantc-staging-{dead}"));
    std::fs::create_dir(&staging).expect("mkdir");
    std::fs::write(staging.join("partial.txt"), "par").expect("write");
    // A live run's staging directory (this test's parent process) is left alone.
    let live = root.path().join(format!(
        ".out.plantc-staging-{}",
        std::os::unix::process::parent_id()
    ));
    std::fs::create_dir(&live).expect("mkdir");
    // Another destination's leftovers are not this set's business.
    let other = root.path().join(format!(".other.plantc-staging-{dead}"));
    std::fs::create_dir(&other).expect("mkdir");

    let set = OutputSet::directory(&out, &policy(false)).expect("open");
    assert_eq!(
        listing(&out),
        ["MARK", "previous.txt"],
        "the previous output is back in place"
    );
    assert!(!staging.exists() && !retired.exists());
    assert!(live.exists() && other.exists());
    drop(set);

    // With an output in place, a retired copy is stale and deleted.
    std::fs::create_dir(&retired).expect("mkdir");
    write_set(&out, &[("MARK", "")], false).expect("replace");
    assert!(!retired.exists());
    assert_eq!(listing(&out), ["MARK"]);
}

#[test]
fn a_symbolic_link_is_followed_even_when_dangling() {
    let root = tempfile::tempdir().expect("temp dir");
    let target = root.path().join("real");
    let link = root.path().join("link");
    std::os::unix::fs::symlink("real", &link).expect("symlink");
    write_set(&link, &[("MARK", "")], false).expect("through a dangling link");
    assert!(std::fs::symlink_metadata(&link).expect("link").is_symlink());
    assert_eq!(listing(&target), ["MARK"]);
    write_set(&link, &[("MARK", ""), ("two", "")], false).expect("through a live link");
    assert_eq!(listing(&target), ["MARK", "two"]);
    assert_eq!(listing(root.path()), ["link", "real"]);
}

#[test]
fn refuses_the_current_directory_its_ancestors_the_root_and_an_input_holder() {
    for path in [".", "..", "/"] {
        let error = OutputSet::directory(Path::new(path), &policy(true)).expect_err(path);
        assert!(
            error
                .to_string()
                .starts_with(&format!("cannot write {path}: ")),
            "{error}"
        );
    }
    let root = tempfile::tempdir().expect("temp dir");
    let out = root.path().join("out");
    std::fs::create_dir(&out).expect("mkdir");
    let model = out.join("model.plant");
    std::fs::write(&model, "chain").expect("write");
    let inputs = [model.as_path()];
    let holding = Policy {
        inputs: &inputs,
        ..policy(true)
    };
    let error = OutputSet::directory(&out, &holding).expect_err("holds the model");
    assert!(error.to_string().contains("holds the input"), "{error}");
    assert!(model.is_file());
}

#[test]
fn a_single_file_replaces_its_predecessor_atomically() {
    let root = tempfile::tempdir().expect("temp dir");
    let file = root.path().join("model.plant");
    let marked = |path: &Path| std::fs::read_to_string(path).is_ok_and(|t| t.starts_with("//"));
    let policy = Policy {
        what: "test file",
        is_previous: marked,
        force: false,
        inputs: &[],
    };
    write_file(&file, &policy, b"// one").expect("first");
    write_file(&file, &policy, b"// two").expect("second");
    assert_eq!(std::fs::read_to_string(&file).expect("read"), "// two");
    std::fs::write(&file, "hand-written").expect("write");
    assert!(write_file(&file, &policy, b"// three").is_err());
    assert_eq!(listing(root.path()), ["model.plant"]);
}

#[test]
fn paths_outside_the_set_are_refused() {
    let root = tempfile::tempdir().expect("temp dir");
    let set = OutputSet::directory(&root.path().join("out"), &policy(false)).expect("open");
    for bad in ["../escape", "/etc/passwd", "", "a/../../b"] {
        assert!(set.write(bad, b"x").is_err(), "{bad}");
    }
    assert!(!root.path().join("escape").exists());
}

#[test]
fn io_errors_read_plainly() {
    use std::io::{Error, ErrorKind};
    assert_eq!(
        plain_io_error(&Error::from(ErrorKind::StorageFull)),
        "no space is left on the device"
    );
    assert_eq!(
        plain_io_error(&Error::from(ErrorKind::ReadOnlyFilesystem)),
        "the file system is read-only"
    );
    assert_eq!(
        plain_io_error(&Error::from_raw_os_error(28)),
        "no space is left on the device"
    );
    let other = plain_io_error(&Error::from_raw_os_error(5));
    assert!(!other.contains("os error"), "{other}");
}

#[test]
fn tidied_numbers_are_integers_when_whole_and_never_negative_zero() {
    let mut value = serde_json::json!({
        "joint": 2.0,
        "pitch": -0.0,
        "gain": 0.5,
        "counts": [16384.0, 1e300],
        "nested": { "settled": 1.0, "name": "m3" }
    });
    tidy_numbers(&mut value);
    assert_eq!(
        serde_json::to_string(&value).expect("json"),
        r#"{"counts":[16384,1e+300],"gain":0.5,"joint":2,"nested":{"name":"m3","settled":1},"pitch":0}"#
    );
}

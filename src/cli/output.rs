//! Output sets: every command's files appear as one complete set, or not at all.
//!
//! A command that writes files (`generate -o DIR`, `simulate -o DIR`, `demo -o DIR`, or a
//! single `-o FILE`) opens an [`OutputSet`] for its destination *before* it does its work,
//! writes every file into it, and [`commit`](OutputSet::commit)s it. Until the commit nothing
//! at the destination changes; the commit is one rename; a set that is dropped uncommitted (an
//! error, an early return) removes what it wrote.
//!
//! How, for a destination `parent/NAME`:
//!
//! * The files are written into a staging entry next to the destination,
//!   `parent/.NAME.plantc-staging-PID`, on the same file system, so the final rename cannot
//!   turn into a copy. Each file is flushed to disk before the commit.
//! * Commit: when nothing is at the destination (or a file replaces a file), one `rename`.
//!   When a directory is replaced, one `renameat2(RENAME_EXCHANGE)` swaps the staging entry
//!   and the destination atomically (Linux); the old output, now under the staging name, is
//!   then deleted. Where the exchange is not available the old output is first renamed to
//!   `parent/.NAME.plantc-retired-PID` and the staging entry renamed into place; a process
//!   killed between those two renames leaves the previous output under the retired name.
//! * Leftovers: opening a set for `parent/NAME` removes the staging entries that processes no
//!   longer running left for the same `NAME` (a killed run), and puts a retired previous
//!   output back at `NAME` when nothing is there (or deletes it when something is).
//! * What may be replaced: a missing destination, an empty directory, or a previous output of
//!   the same command (the command's [`Policy::is_previous`] recognises it); anything else
//!   only with `--force` ([`Policy::force`]). Never the current directory or one of its
//!   ancestors, the file system root, or a directory holding one of the command's inputs
//!   ([`Policy::inputs`]), which replacing would delete.
//! * A symbolic link at the destination is followed (also a dangling one): the output goes
//!   where it points, and the link stays.
//! * Errors are one plain sentence that names the path and says whether anything changed
//!   ([`OutputError`]); I/O failures read "no space is left on the device", "the file system
//!   is read-only", "permission denied" ([`plain_io_error`]).

use std::ffi::OsString;
use std::fs::File;
use std::io::{self, Write as _};
use std::path::{Component, Path, PathBuf};

/// What a command may replace at its destination.
#[derive(Debug, Clone, Copy)]
pub struct Policy<'a> {
    /// What the command writes, for messages: `"plantc generate output"`.
    pub what: &'a str,
    /// Recognises a previous output of the same command at the (existing) destination.
    pub is_previous: fn(&Path) -> bool,
    /// Replace whatever is at the destination (`--force`).
    pub force: bool,
    /// Files the command reads; a destination that holds one of them is refused.
    pub inputs: &'a [&'a Path],
}

/// What an entry of an existing output directory is to the command about to replace it.
pub enum Found {
    /// A file only this command writes, and written by it: the directory holds its results.
    Ours,
    /// A file this command may have written (a figure, a leftover of a killed run).
    Allowed,
    /// Anything else: the directory is not this command's to replace.
    Foreign,
}

/// True when every entry of `directory` is one the command may have written and at least one
/// is [`Found::Ours`] (by `classify`, given the entry's name and path).
pub fn holds_only_results(directory: &Path, classify: impl Fn(&str, &Path) -> Found) -> bool {
    let Ok(entries) = std::fs::read_dir(directory) else {
        return false;
    };
    let mut ours = false;
    for entry in entries {
        let Ok(entry) = entry else { return false };
        match classify(&entry.file_name().to_string_lossy(), &entry.path()) {
            Found::Ours => ours = true,
            Found::Allowed => {}
            Found::Foreign => return false,
        }
    }
    ours
}

/// Tidies the numbers of a JSON report for reading: a whole number of magnitude below 2⁵³
/// (where every integer is exact) is written as an integer (`2`, not `2.0`), and a negative
/// zero as `0`. Readers that take numbers as floats see the same values.
pub fn tidy_numbers(value: &mut serde_json::Value) {
    use serde_json::Value;
    match value {
        Value::Number(number) => {
            if let Some(float) = number.as_f64().filter(|_| number.is_f64()) {
                const EXACT: f64 = 9_007_199_254_740_992.0;
                if float == float.trunc() && float.abs() < EXACT {
                    *value = Value::from(float as i64);
                }
            }
        }
        Value::Array(items) => items.iter_mut().for_each(tidy_numbers),
        Value::Object(fields) => fields.values_mut().for_each(tidy_numbers),
        Value::Null | Value::Bool(_) | Value::String(_) => {}
    }
}

/// True when `path` is a JSON object with the field `key` (how a command recognises the
/// summary or report it wrote).
pub fn json_has_field(path: &Path, key: &str) -> bool {
    std::fs::read_to_string(path)
        .ok()
        .and_then(|text| serde_json::from_str::<serde_json::Value>(&text).ok())
        .is_some_and(|value| value.get(key).is_some())
}

/// Why an output set could not be opened, written or committed: one plain sentence.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct OutputError(String);

impl std::fmt::Display for OutputError {
    fn fmt(&self, formatter: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        formatter.write_str(&self.0)
    }
}

impl std::error::Error for OutputError {}

/// The reason of an I/O error in plain words, without the `(os error N)` suffix.
pub fn plain_io_error(error: &io::Error) -> String {
    use io::ErrorKind as Kind;
    match error.kind() {
        Kind::StorageFull => "no space is left on the device".into(),
        Kind::QuotaExceeded => "the disk quota is used up".into(),
        Kind::ReadOnlyFilesystem => "the file system is read-only".into(),
        Kind::PermissionDenied => "permission denied".into(),
        Kind::NotFound => "no such file or directory".into(),
        Kind::FileTooLarge => "the file is too large for the file system".into(),
        Kind::InvalidFilename => "the name is too long or invalid here".into(),
        _ => {
            let text = error.to_string();
            match text.find(" (os error") {
                Some(cut) => text[..cut].to_owned(),
                None => text,
            }
        }
    }
}

/// Whether the destination is a directory of files or one file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Shape {
    Directory,
    File,
}

/// Files being written for one destination; see the module docs.
#[derive(Debug)]
pub struct OutputSet {
    /// The destination with symbolic links resolved.
    destination: PathBuf,
    /// The destination as the user wrote it, for messages.
    shown: String,
    /// The staging directory (or file) next to `destination`.
    staging: PathBuf,
    shape: Shape,
    /// Whether something was at the destination when the set was opened.
    replaces: bool,
    committed: bool,
}

/// Most symbolic links followed at the destination (as the Linux kernel's `ELOOP` limit).
const MAX_SYMLINKS: usize = 40;
/// Longest destination name kept in a staging name; the name length limit is 255 bytes.
const MAX_NAME_IN_STAGING: usize = 200;
const STAGING: &str = ".plantc-staging-";
const RETIRED: &str = ".plantc-retired-";

impl OutputSet {
    /// Opens a set that will become the directory `destination`.
    pub fn directory(destination: &Path, policy: &Policy<'_>) -> Result<Self, OutputError> {
        Self::open(destination, policy, Shape::Directory)
    }

    /// Opens a set that will become the single file `destination`; write it with
    /// [`OutputSet::write_file`].
    pub fn file(destination: &Path, policy: &Policy<'_>) -> Result<Self, OutputError> {
        Self::open(destination, policy, Shape::File)
    }

    fn open(destination: &Path, policy: &Policy<'_>, shape: Shape) -> Result<Self, OutputError> {
        let shown = destination.display().to_string();
        let fail = |reason: String| OutputError(format!("cannot write {shown}: {reason}"));
        let resolved = resolve(destination).map_err(fail)?;
        let (parent, name) = split(&resolved)
            .ok_or_else(|| fail("it names no file or directory that can be replaced".into()))?;
        refuse_enclosing(&resolved, policy).map_err(fail)?;
        std::fs::create_dir_all(&parent).map_err(|error| {
            fail(format!(
                "cannot create {}: {}",
                parent.display(),
                plain_io_error(&error)
            ))
        })?;
        clean_leftovers(&parent, &name, &resolved);
        let replaces = check_replaceable(&resolved, shape, policy)
            .map_err(|reason| OutputError(format!("{shown} {reason}")))?;
        let staging = parent.join(entry_name(&name, STAGING, std::process::id()));
        remove_entry(&staging).map_err(|error| fail(plain_io_error(&error)))?;
        if shape == Shape::Directory {
            std::fs::create_dir(&staging).map_err(|error| {
                fail(format!(
                    "cannot create files in {}: {}",
                    parent.display(),
                    plain_io_error(&error)
                ))
            })?;
        }
        Ok(OutputSet {
            destination: resolved,
            shown,
            staging,
            shape,
            replaces,
            committed: false,
        })
    }

    /// Where the set is being written: the staging directory (or file). A command that hands
    /// a path to another writer (a nested set, a renderer) joins its relative path to this.
    pub fn staging_path(&self) -> &Path {
        &self.staging
    }

    /// The final destination (symbolic links resolved).
    pub fn destination(&self) -> &Path {
        &self.destination
    }

    /// Writes `contents` to `relative` inside a directory set, creating folders as needed.
    pub fn write(&self, relative: impl AsRef<Path>, contents: &[u8]) -> Result<(), OutputError> {
        let relative = relative.as_ref();
        let safe = self.shape == Shape::Directory
            && relative
                .components()
                .all(|component| matches!(component, Component::Normal(_)));
        if !safe || relative.as_os_str().is_empty() {
            return Err(OutputError(format!(
                "cannot write {}: `{}` is not a file name inside the output",
                self.shown,
                relative.display()
            )));
        }
        let path = self.staging.join(relative);
        if let Some(folder) = path.parent() {
            std::fs::create_dir_all(folder).map_err(|error| self.write_error(relative, &error))?;
        }
        write_synced(&path, contents).map_err(|error| self.write_error(relative, &error))
    }

    /// Writes the contents of a single-file set.
    pub fn write_file(&self, contents: &[u8]) -> Result<(), OutputError> {
        if self.shape != Shape::File {
            return Err(OutputError(format!(
                "cannot write {}: it is a directory of files",
                self.shown
            )));
        }
        write_synced(&self.staging, contents)
            .map_err(|error| self.write_error(Path::new(""), &error))
    }

    fn write_error(&self, relative: &Path, error: &io::Error) -> OutputError {
        let file = if relative.as_os_str().is_empty() {
            self.shown.clone()
        } else {
            Path::new(&self.shown).join(relative).display().to_string()
        };
        OutputError(format!(
            "cannot write {file}: {}; {}",
            plain_io_error(error),
            self.unchanged()
        ))
    }

    fn unchanged(&self) -> String {
        if self.replaces {
            format!("{} is unchanged", self.shown)
        } else {
            "nothing was written".into()
        }
    }

    /// Puts the set in place with one rename; see the module docs. Returns the destination.
    pub fn commit(mut self) -> Result<PathBuf, OutputError> {
        if self.shape == Shape::Directory {
            sync_directory(&self.staging).map_err(|error| self.commit_error(&error))?;
        }
        let existing = std::fs::symlink_metadata(&self.destination).ok();
        let result = match existing {
            None => std::fs::rename(&self.staging, &self.destination),
            Some(metadata)
                if self.shape == Shape::File && !metadata.is_dir() && !metadata.is_symlink() =>
            {
                std::fs::rename(&self.staging, &self.destination)
            }
            Some(_) => self.replace_existing(),
        };
        result.map_err(|error| self.commit_error(&error))?;
        self.committed = true;
        // After an exchange the staging name holds the previous output; after a rename it is
        // gone. A failure to delete is left for the next run to clean.
        let _ = remove_entry(&self.staging);
        if let Some(parent) = self.destination.parent() {
            let _ = sync_directory(parent);
        }
        Ok(self.destination.clone())
    }

    fn commit_error(&self, error: &io::Error) -> OutputError {
        OutputError(format!(
            "cannot put {} in place: {}; {}",
            self.shown,
            plain_io_error(error),
            self.unchanged()
        ))
    }

    /// Swaps the staging entry with the existing destination, or (without an atomic
    /// exchange) retires the destination and renames the staging entry into place.
    fn replace_existing(&self) -> io::Result<()> {
        match exchange(&self.staging, &self.destination) {
            Ok(()) => return Ok(()),
            Err(error) if error.kind() != io::ErrorKind::Unsupported => return Err(error),
            Err(_) => {}
        }
        let (parent, name) = split(&self.destination).ok_or(io::ErrorKind::InvalidInput)?;
        let retired = parent.join(entry_name(&name, RETIRED, std::process::id()));
        remove_entry(&retired)?;
        std::fs::rename(&self.destination, &retired)?;
        if let Err(error) = std::fs::rename(&self.staging, &self.destination) {
            // Put the previous output back; if even that fails, the next run restores it.
            let _ = std::fs::rename(&retired, &self.destination);
            return Err(error);
        }
        let _ = remove_entry(&retired);
        Ok(())
    }
}

impl Drop for OutputSet {
    fn drop(&mut self) {
        if !self.committed {
            let _ = remove_entry(&self.staging);
        }
    }
}

/// Stages and commits a single file in one call.
pub fn write_file(
    destination: &Path,
    policy: &Policy<'_>,
    contents: &[u8],
) -> Result<PathBuf, OutputError> {
    let set = OutputSet::file(destination, policy)?;
    set.write_file(contents)?;
    set.commit()
}

fn write_synced(path: &Path, contents: &[u8]) -> io::Result<()> {
    let mut file = File::create(path)?;
    file.write_all(contents)?;
    file.sync_all()
}

fn sync_directory(path: &Path) -> io::Result<()> {
    // Directories can be opened and synced on Unix; elsewhere this is not possible and the
    // file system orders the metadata itself.
    if cfg!(unix) {
        File::open(path)?.sync_all()
    } else {
        Ok(())
    }
}

/// Follows symbolic links at `destination` (dangling ones too) and makes the result absolute
/// with `.` and `..` resolved.
fn resolve(destination: &Path) -> Result<PathBuf, String> {
    let mut path = destination.to_path_buf();
    for _ in 0..MAX_SYMLINKS {
        match std::fs::symlink_metadata(&path) {
            Ok(metadata) if metadata.is_symlink() => {
                let target = std::fs::read_link(&path).map_err(|error| plain_io_error(&error))?;
                path = match path.parent() {
                    Some(parent) => parent.join(target),
                    None => target,
                };
            }
            _ => return absolute(&path),
        }
    }
    Err(format!(
        "more than {MAX_SYMLINKS} symbolic links lead to it"
    ))
}

/// `path` absolute and normalised: the existing part canonicalised, the rest appended.
fn absolute(path: &Path) -> Result<PathBuf, String> {
    let path = std::path::absolute(path).map_err(|error| plain_io_error(&error))?;
    if let Ok(canonical) = std::fs::canonicalize(&path) {
        return Ok(canonical);
    }
    // The destination does not exist: canonicalise its deepest existing ancestor.
    let mut missing = Vec::new();
    let mut existing = path.as_path();
    loop {
        if let Ok(canonical) = std::fs::canonicalize(existing) {
            let mut result = canonical;
            for component in missing.iter().rev() {
                match component {
                    Component::ParentDir => {
                        result.pop();
                    }
                    Component::CurDir => {}
                    other => result.push(other.as_os_str()),
                }
            }
            return Ok(result);
        }
        let Some(last) = existing.components().next_back() else {
            return Ok(path.clone());
        };
        missing.push(last);
        match existing.parent() {
            Some(parent) => existing = parent,
            None => return Ok(path.clone()),
        }
    }
}

/// The parent directory and the file name of an absolute normalised path.
fn split(path: &Path) -> Option<(PathBuf, OsString)> {
    Some((
        path.parent()?.to_path_buf(),
        path.file_name()?.to_os_string(),
    ))
}

fn refuse_enclosing(destination: &Path, policy: &Policy<'_>) -> Result<(), String> {
    if let Ok(current) = std::env::current_dir().and_then(std::fs::canonicalize)
        && current.starts_with(destination)
    {
        return Err(
            "it is the current directory or encloses it, and replacing it would delete it; \
             run plantc from elsewhere or choose another output"
                .into(),
        );
    }
    for input in policy.inputs {
        if let Ok(input) = std::fs::canonicalize(input)
            && input.starts_with(destination)
        {
            return Err(format!(
                "it holds the input {}, which replacing it would delete; choose another output",
                input.display()
            ));
        }
    }
    Ok(())
}

/// `Ok(true)` when the set replaces something, `Ok(false)` when the destination is free;
/// `Err` completes "DIR …" with why it may not be replaced.
fn check_replaceable(
    destination: &Path,
    shape: Shape,
    policy: &Policy<'_>,
) -> Result<bool, String> {
    let Ok(metadata) = std::fs::metadata(destination) else {
        return Ok(false);
    };
    if policy.force {
        return Ok(true);
    }
    let empty_directory = metadata.is_dir()
        && std::fs::read_dir(destination)
            .map_err(|error| format!("cannot be read: {}", plain_io_error(&error)))?
            .next()
            .is_none();
    let same_shape = metadata.is_dir() == (shape == Shape::Directory);
    if empty_directory || (same_shape && (policy.is_previous)(destination)) {
        return Ok(true);
    }
    let kind = if metadata.is_dir() {
        "directory"
    } else {
        "file"
    };
    Err(format!(
        "is a {kind} that is not a previous {}; refusing to replace it \
         (pass --force to replace it and everything in it)",
        policy.what
    ))
}

/// `.NAME<marker>PID`, with `NAME` shortened so the whole stays a legal file name.
fn entry_name(name: &std::ffi::OsStr, marker: &str, pid: u32) -> OsString {
    let mut entry = OsString::from(".");
    entry.push(short_name(name));
    entry.push(format!("{marker}{pid}"));
    entry
}

fn short_name(name: &std::ffi::OsStr) -> OsString {
    let text = name.to_string_lossy();
    if text.len() <= MAX_NAME_IN_STAGING {
        return name.to_os_string();
    }
    let mut cut = MAX_NAME_IN_STAGING;
    while !text.is_char_boundary(cut) {
        cut -= 1;
    }
    OsString::from(&text[..cut])
}

/// Removes the leftovers of dead processes for `parent/name`; see the module docs.
fn clean_leftovers(parent: &Path, name: &std::ffi::OsStr, destination: &Path) {
    let Ok(entries) = std::fs::read_dir(parent) else {
        return;
    };
    let prefix = format!(".{}", short_name(name).to_string_lossy());
    let exact = short_name(name) == name;
    for entry in entries.flatten() {
        let entry_name = entry.file_name();
        let entry_name = entry_name.to_string_lossy();
        let Some(rest) = entry_name.strip_prefix(&prefix) else {
            continue;
        };
        let (retired, pid) = if let Some(pid) = rest.strip_prefix(STAGING) {
            (false, pid)
        } else if let Some(pid) = rest.strip_prefix(RETIRED) {
            (true, pid)
        } else {
            continue;
        };
        let Ok(pid) = pid.parse::<u32>() else {
            continue;
        };
        if pid != std::process::id() && process_is_running(pid) {
            continue;
        }
        let path = entry.path();
        if retired && exact && std::fs::symlink_metadata(destination).is_err() {
            // The run died between retiring the previous output and renaming the new one in.
            if std::fs::rename(&path, destination).is_ok() {
                continue;
            }
        }
        let _ = remove_entry(&path);
    }
}

/// Removes a file, symbolic link or directory tree; a missing entry is not an error.
fn remove_entry(path: &Path) -> io::Result<()> {
    match std::fs::symlink_metadata(path) {
        Err(error) if error.kind() == io::ErrorKind::NotFound => Ok(()),
        Err(error) => Err(error),
        Ok(metadata) if metadata.is_dir() => std::fs::remove_dir_all(path),
        Ok(_) => std::fs::remove_file(path),
    }
}

#[cfg(unix)]
fn process_is_running(pid: u32) -> bool {
    let Some(pid) = i32::try_from(pid)
        .ok()
        .and_then(rustix::process::Pid::from_raw)
    else {
        return false;
    };
    // `kill(pid, 0)`: no such process is ESRCH; EPERM means it exists but is someone else's.
    !matches!(
        rustix::process::test_kill_process(pid),
        Err(rustix::io::Errno::SRCH)
    )
}

#[cfg(not(unix))]
fn process_is_running(_pid: u32) -> bool {
    // Without a portable liveness test a leftover is assumed to belong to a live run; it is
    // never deleted under a running process.
    true
}

/// Swaps `from` and `to` atomically; `ErrorKind::Unsupported` when the kernel or the file
/// system cannot.
#[cfg(any(target_os = "linux", target_os = "android"))]
fn exchange(from: &Path, to: &Path) -> io::Result<()> {
    use rustix::fs::{CWD, RenameFlags, renameat_with};
    use rustix::io::Errno;
    match renameat_with(CWD, from, CWD, to, RenameFlags::EXCHANGE) {
        Ok(()) => Ok(()),
        Err(Errno::INVAL | Errno::NOSYS | Errno::OPNOTSUPP) => {
            Err(io::ErrorKind::Unsupported.into())
        }
        Err(errno) => Err(errno.into()),
    }
}

/// Without `renameat2` there is no atomic exchange.
#[cfg(not(any(target_os = "linux", target_os = "android")))]
fn exchange(_from: &Path, _to: &Path) -> io::Result<()> {
    Err(io::ErrorKind::Unsupported.into())
}

#[cfg(test)]
mod tests;

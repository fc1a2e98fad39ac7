//! File identity and path display, shared by the input loaders and the output writers.
//!
//! - [`same_file`]: whether two paths name one file (through symlinks, `..` and hard links),
//!   so that no command writes over one of its inputs;
//! - [`display_path`] and [`normalize`]: `experiments/../models/m.yaml` shown as
//!   `models/m.yaml`;
//! - [`check_input_file`]: what an input path is when it is not a regular file (a directory, a
//!   FIFO, a device, a symlink loop, missing), for an error message that says so.

use std::path::{Path, PathBuf};

/// The file `path` names, through symlinks and `..`: its canonical path when it exists, else
/// the canonical path of its nearest existing ancestor joined with the rest.
fn canonical(path: &Path) -> Option<PathBuf> {
    if let Ok(p) = std::fs::canonicalize(path) {
        return Some(p);
    }
    let mut rest = Vec::new();
    let mut at = path;
    loop {
        rest.push(at.file_name()?.to_os_string());
        at = at.parent()?;
        let base = if at.as_os_str().is_empty() {
            Path::new(".")
        } else {
            at
        };
        if let Ok(mut p) = std::fs::canonicalize(base) {
            p.extend(rest.iter().rev());
            return Some(p);
        }
    }
}

/// Whether `a` and `b` are the same file: the same canonical path, or (for two existing files)
/// the same device and inode (a hard link).
pub fn same_file(a: &Path, b: &Path) -> bool {
    if let (Some(x), Some(y)) = (canonical(a), canonical(b)) {
        if x == y {
            return true;
        }
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt as _;
        if let (Ok(x), Ok(y)) = (std::fs::metadata(a), std::fs::metadata(b)) {
            return x.dev() == y.dev() && x.ino() == y.ino();
        }
    }
    false
}

/// `path` with `.` dropped and `dir/..` folded, lexically (no file system access).
pub fn lexical(path: &Path) -> PathBuf {
    use std::path::Component;
    let mut parts: Vec<Component> = Vec::new();
    for c in path.components() {
        match c {
            Component::CurDir => {}
            Component::ParentDir if matches!(parts.last(), Some(Component::Normal(_))) => {
                parts.pop();
            }
            c => parts.push(c),
        }
    }
    if parts.is_empty() {
        return PathBuf::from(".");
    }
    parts.iter().collect()
}

/// `path` with `dir/..` folded when that names the same file (it does not when `dir` is a
/// symlink), else `path` unchanged: the form shown in messages and recorded in outputs.
pub fn normalize(path: &Path) -> PathBuf {
    let folded = lexical(path);
    if folded == path {
        return folded;
    }
    match (canonical(path), canonical(&folded)) {
        (Some(a), Some(b)) if a == b => folded,
        _ => path.to_path_buf(),
    }
}

/// A path for messages (see [`normalize`]).
pub fn display_path(path: &Path) -> String {
    normalize(path).display().to_string()
}

/// Check that `path` is a readable regular file (symlinks followed); when it is not, say what
/// it is: missing, a directory, a FIFO, a socket, a device, or a symlink loop.
pub fn check_input_file(path: &Path) -> Result<(), String> {
    match std::fs::metadata(path) {
        Ok(m) if m.is_file() => Ok(()),
        Ok(m) if m.is_dir() => Err("is a directory, not a file".into()),
        Ok(m) => Err(format!("is {}, not a regular file", special_kind(&m))),
        Err(e) => Err(match e.kind() {
            std::io::ErrorKind::NotFound => match std::fs::symlink_metadata(path) {
                Ok(l) if l.file_type().is_symlink() => {
                    "is a symlink to a file that does not exist".into()
                }
                _ => "not found".into(),
            },
            _ if e.raw_os_error() == Some(ELOOP) => "is a symlink loop".into(),
            _ => format!("cannot be read: {e}"),
        }),
    }
}

/// `ELOOP` (too many levels of symbolic links).
#[cfg(target_os = "macos")]
const ELOOP: i32 = 62;
/// `ELOOP` (too many levels of symbolic links).
#[cfg(not(target_os = "macos"))]
const ELOOP: i32 = 40;

#[cfg(unix)]
fn special_kind(m: &std::fs::Metadata) -> &'static str {
    use std::os::unix::fs::FileTypeExt as _;
    let t = m.file_type();
    if t.is_fifo() {
        "a FIFO (named pipe)"
    } else if t.is_socket() {
        "a socket"
    } else if t.is_block_device() || t.is_char_device() {
        "a device"
    } else {
        "a special file"
    }
}

#[cfg(not(unix))]
fn special_kind(_: &std::fs::Metadata) -> &'static str {
    "a special file"
}

/// Read an input file whole, at most `limit` bytes (a documented memory bound: larger files are
/// refused before they are read). Errors say what the path is when it is not a regular file.
pub fn read_input(path: &Path, limit: u64) -> Result<Vec<u8>, String> {
    use std::io::Read as _;
    check_input_file(path)?;
    let file = std::fs::File::open(path).map_err(|e| format!("cannot be read: {e}"))?;
    let mut bytes = Vec::new();
    file.take(limit + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| format!("cannot be read: {e}"))?;
    if bytes.len() as u64 > limit {
        return Err(format!(
            "is larger than {} MiB, the limit for an input file",
            limit >> 20
        ));
    }
    Ok(bytes)
}

/// Largest input file read (bytes): YAML, CSV and .osim files are read whole.
pub const MAX_INPUT_BYTES: u64 = 64 << 20;

//! Atomic file output: every file is written to a temporary file in the same directory, then renamed over the target.
//!
//! A reader therefore never sees a half-written report, and an interrupted run leaves the previous file intact.

use std::fs;
use std::io::Write;
use std::path::Path;

use crate::error::BenchError;

/// Writes `bytes` to `path` atomically, creating the parent directory if needed.
///
/// # Errors
/// [`BenchError::Io`] if the directory, the temporary file or the rename fails.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), BenchError> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => std::path::PathBuf::from("."),
    };
    fs::create_dir_all(&dir).map_err(|e| BenchError::io(&dir, e))?;
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    let tmp = dir.join(format!(".{name}.tmp-{}", std::process::id()));
    let result = (|| {
        let mut f = fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        fs::rename(&tmp, path)
    })();
    if let Err(e) = result {
        let _ = fs::remove_file(&tmp);
        return Err(BenchError::io(path, e));
    }
    Ok(())
}

/// Serializes `value` as pretty JSON (with a final newline) and writes it atomically.
///
/// # Errors
/// [`BenchError::Format`] if serialization fails, [`BenchError::Io`] if writing fails.
pub fn write_json<T: serde::Serialize>(path: &Path, value: &T) -> Result<(), BenchError> {
    let mut text = serde_json::to_string_pretty(value)
        .map_err(|e| BenchError::format(path, "cannot serialize as JSON", e))?;
    text.push('\n');
    write_atomic(path, text.as_bytes())
}

/// Reads a file to a string.
///
/// # Errors
/// [`BenchError::Io`] if the file cannot be read.
pub fn read_text(path: &Path) -> Result<String, BenchError> {
    fs::read_to_string(path).map_err(|e| BenchError::io(path, e))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn atomic_write_replaces_and_leaves_no_temporary() {
        let dir_guard = tempfile::Builder::new()
            .prefix("cl-bench-io-")
            .tempdir()
            .unwrap();
        let dir = dir_guard.path().join("scratch");
        let path = dir.join("sub").join("a.txt");
        write_atomic(&path, b"one").unwrap();
        write_atomic(&path, b"two").unwrap();
        assert_eq!(fs::read_to_string(&path).unwrap(), "two");
        let names: Vec<_> = fs::read_dir(path.parent().unwrap())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names.len(), 1, "{names:?}");
    }
}

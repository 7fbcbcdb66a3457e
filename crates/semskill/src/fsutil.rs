//! File policy: every output is written to a temporary sibling and renamed into place.

use anyhow::{Context, Result};
use std::path::{Path, PathBuf};

/// Writes `contents` to `path` atomically: a temporary file in the same directory, fsync'd,
/// then renamed over the target, so a reader never sees half a file and a failure leaves the
/// previous file intact.
pub fn write_file_atomically(path: &Path, contents: &[u8]) -> Result<()> {
    use std::io::Write;
    let parent = parent_dir(path);
    std::fs::create_dir_all(&parent)
        .with_context(|| format!("{}: cannot create directory", parent.display()))?;
    let mut tmp = tempfile::Builder::new()
        .prefix(".semskill-tmp-")
        .tempfile_in(&parent)
        .with_context(|| format!("{}: cannot create a temporary file", parent.display()))?;
    tmp.write_all(contents)
        .and_then(|_| tmp.as_file().sync_all())
        .with_context(|| format!("{}: cannot write", path.display()))?;
    tmp.persist(path)
        .map_err(|e| e.error)
        .with_context(|| format!("{}: cannot rename into place", path.display()))?;
    Ok(())
}

/// Replaces directory `dir` by one holding exactly `files` (relative path → contents).
///
/// Everything is first written into a temporary sibling directory; only when all files are
/// written is the old directory moved aside and the new one renamed into place, so an existing
/// `dir` is never left half updated. (Linux has no portable atomic directory exchange; the
/// window between the two renames leaves either the old or the new directory under a
/// temporary name, never a mixture.)
pub fn replace_dir_atomically(dir: &Path, files: &[(PathBuf, Vec<u8>)]) -> Result<()> {
    let parent = parent_dir(dir);
    std::fs::create_dir_all(&parent)
        .with_context(|| format!("{}: cannot create directory", parent.display()))?;
    let staging = tempfile::Builder::new()
        .prefix(".semskill-staging-")
        .tempdir_in(&parent)
        .with_context(|| format!("{}: cannot create a staging directory", parent.display()))?;
    for (relative, contents) in files {
        let target = staging.path().join(relative);
        if let Some(p) = target.parent() {
            std::fs::create_dir_all(p)
                .with_context(|| format!("{}: cannot create directory", p.display()))?;
        }
        std::fs::write(&target, contents)
            .with_context(|| format!("{}: cannot write", target.display()))?;
    }
    if dir.exists() {
        if !dir.is_dir() {
            anyhow::bail!("{}: exists and is not a directory", dir.display());
        }
        let aside = tempfile::Builder::new()
            .prefix(".semskill-old-")
            .tempdir_in(&parent)
            .with_context(|| format!("{}: cannot create a temporary name", parent.display()))?;
        let aside_path = aside.path().join("old");
        std::fs::rename(dir, &aside_path)
            .with_context(|| format!("{}: cannot move the old directory aside", dir.display()))?;
        if let Err(e) = std::fs::rename(staging.path(), dir) {
            // Put the old directory back: nothing learned before may be lost.
            let _ = std::fs::rename(&aside_path, dir);
            return Err(e).with_context(|| format!("{}: cannot rename into place", dir.display()));
        }
        drop(aside);
    } else {
        let staging_path = staging.keep();
        if let Err(e) = std::fs::rename(&staging_path, dir) {
            let _ = std::fs::remove_dir_all(&staging_path);
            return Err(e).with_context(|| format!("{}: cannot rename into place", dir.display()));
        }
    }
    Ok(())
}

fn parent_dir(path: &Path) -> PathBuf {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn replacing_a_directory_keeps_only_the_new_files() {
        let root = tempfile::tempdir().unwrap();
        let dir = root.path().join("out");
        replace_dir_atomically(&dir, &[("a.txt".into(), b"1".to_vec())]).unwrap();
        replace_dir_atomically(&dir, &[("b/c.txt".into(), b"2".to_vec())]).unwrap();
        assert!(!dir.join("a.txt").exists());
        assert_eq!(std::fs::read(dir.join("b/c.txt")).unwrap(), b"2");
        let leftovers: Vec<_> = std::fs::read_dir(root.path()).unwrap().collect();
        assert_eq!(leftovers.len(), 1, "no staging directories left behind");
    }

    #[test]
    fn atomic_file_write_replaces_contents() {
        let root = tempfile::tempdir().unwrap();
        let f = root.path().join("x.pddl");
        write_file_atomically(&f, b"old").unwrap();
        write_file_atomically(&f, b"new").unwrap();
        assert_eq!(std::fs::read(&f).unwrap(), b"new");
    }
}

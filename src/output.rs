//! A run's output files, all or nothing: each file is written into a staging directory
//! inside the output directory (`<out>/.pgdsl-staging-<pid>-<k>/`, on the same file system)
//! and moved to its name in `<out>` only once every file of the run is written. A failure in
//! a later reading, controller or figure therefore writes nothing: the staging directory is
//! removed when the [`Staged`] is dropped uncommitted. If a move fails part-way (the disk, a
//! permission), the error lists the files already in place.

use std::io;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

/// Why the outputs could not be put in place.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    #[error("{}: cannot create the staging directory: {source}", path.display())]
    Staging { path: PathBuf, source: io::Error },
    #[error("{}: is a directory, cannot write the output file there; nothing was written", path.display())]
    Occupied { path: PathBuf },
    #[error("{}: cannot write: {source}; written before the failure: {}", path.display(), list(written))]
    Partial {
        path: PathBuf,
        source: io::Error,
        written: Vec<PathBuf>,
    },
}

fn list(paths: &[PathBuf]) -> String {
    if paths.is_empty() {
        return "none".into();
    }
    let names: Vec<String> = paths.iter().map(|p| p.display().to_string()).collect();
    names.join(", ")
}

/// Files staged for an output directory; see the module doc.
#[derive(Debug)]
pub struct Staged {
    out: PathBuf,
    staging: PathBuf,
    /// File names, in the order staged.
    names: Vec<String>,
}

impl Staged {
    /// A fresh staging directory in `out` (which must exist).
    pub fn new(out: &Path) -> Result<Self, OutputError> {
        static COUNT: AtomicUsize = AtomicUsize::new(0);
        let k = COUNT.fetch_add(1, Ordering::Relaxed);
        let staging = out.join(format!(".pgdsl-staging-{}-{k}", std::process::id()));
        std::fs::create_dir(&staging).map_err(|source| OutputError::Staging {
            path: staging.clone(),
            source,
        })?;
        Ok(Staged {
            out: out.to_path_buf(),
            staging,
            names: Vec::new(),
        })
    }

    /// Where to write the output file `name` (a plain file name) until the commit.
    pub fn path(&mut self, name: &str) -> PathBuf {
        if !self.names.iter().any(|n| n == name) {
            self.names.push(name.to_string());
        }
        self.staging.join(name)
    }

    /// The staging directory (files written there directly must also be named by
    /// [`Staged::path`] to be moved).
    pub fn staging_dir(&self) -> &Path {
        &self.staging
    }

    /// Where `name` will be after the commit.
    pub fn final_path(&self, name: &str) -> PathBuf {
        self.out.join(name)
    }

    /// The final path of a staged path (as returned by [`Staged::path`]).
    pub fn final_of(&self, staged: &Path) -> PathBuf {
        staged
            .strip_prefix(&self.staging)
            .map_or_else(|_| staged.to_path_buf(), |rel| self.out.join(rel))
    }

    /// Moves every staged file to its name in the output directory; returns their paths.
    /// Nothing is moved if a destination is a directory.
    pub fn commit(self) -> Result<Vec<PathBuf>, OutputError> {
        let targets: Vec<PathBuf> = self.names.iter().map(|n| self.out.join(n)).collect();
        if let Some(path) = targets.iter().find(|p| p.is_dir()) {
            return Err(OutputError::Occupied { path: path.clone() });
        }
        let mut written = Vec::new();
        for (name, target) in self.names.iter().zip(&targets) {
            if let Err(source) = std::fs::rename(self.staging.join(name), target) {
                return Err(OutputError::Partial {
                    path: target.clone(),
                    source,
                    written,
                });
            }
            written.push(target.clone());
        }
        Ok(written)
    }
}

impl Drop for Staged {
    fn drop(&mut self) {
        // Committed: the empty directory; uncommitted (an error on the way) or after a
        // partial commit: the staged files too.
        let _ = std::fs::remove_dir_all(&self.staging);
    }
}

#[cfg(test)]
mod tests {
    use super::{OutputError, Staged};

    fn scratch(name: &str) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("pgdsl-output-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    fn names(dir: &std::path::Path) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn an_uncommitted_run_leaves_nothing() {
        let dir = scratch("uncommitted");
        {
            let mut staged = Staged::new(&dir).unwrap();
            std::fs::write(staged.path("a.csv"), "1").unwrap();
            // An error on the way: the Staged is dropped.
        }
        assert!(names(&dir).is_empty(), "{:?}", names(&dir));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_commit_moves_every_file_and_removes_the_staging_directory() {
        let dir = scratch("committed");
        std::fs::write(dir.join("a.csv"), "old").unwrap();
        let mut staged = Staged::new(&dir).unwrap();
        std::fs::write(staged.path("a.csv"), "new").unwrap();
        std::fs::write(staged.path("b.png"), "2").unwrap();
        assert_eq!(
            staged.final_of(&staged.staging_dir().join("b.png")),
            dir.join("b.png")
        );
        let written = staged.commit().unwrap();
        assert_eq!(written, [dir.join("a.csv"), dir.join("b.png")]);
        assert_eq!(names(&dir), ["a.csv", "b.png"]);
        assert_eq!(std::fs::read_to_string(dir.join("a.csv")).unwrap(), "new");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_directory_in_the_way_moves_nothing() {
        let dir = scratch("occupied");
        std::fs::create_dir(dir.join("b.png")).unwrap();
        let mut staged = Staged::new(&dir).unwrap();
        std::fs::write(staged.path("a.csv"), "1").unwrap();
        std::fs::write(staged.path("b.png"), "2").unwrap();
        let e = staged.commit().unwrap_err();
        assert!(
            matches!(&e, OutputError::Occupied { path } if path.ends_with("b.png")),
            "{e}"
        );
        assert_eq!(names(&dir), ["b.png"]);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}

//! Checkpoints: the complete state of a run in one file, written atomically, versioned and
//! checksummed.
//!
//! File layout: the magic bytes `TUMBLECK`, the format version (u32, little-endian), the
//! payload's length (u64) and its FNV-1a 64 checksum (u64), then the payload: a
//! [`Checkpoint`] in postcard: the simulation's state, then each plug-in's own state
//! ([`SavedState`]: a versioned blob per plug-in name, which only that plug-in reads). A file
//! is written to a temporary name in the same folder, flushed to disk and renamed, so a crash
//! leaves either the old checkpoint or the new one, never half of one. [`CheckpointDir`]
//! keeps the last two. This module names no plug-in: a new one adds no field here.

pub use crate::base::saved::{SavedState, StateError};
pub use crate::engine::error::CheckpointError;
use crate::engine::sim::SimulationState;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Bumped whenever the container's layout changes; older files are refused with a clear
/// error. (A plug-in's own layout has its own version: [`SavedState::put`].)
pub const FORMAT_VERSION: u32 = 6;
const MAGIC: &[u8; 8] = b"TUMBLECK";
const HEADER: usize = 8 + 4 + 8 + 8;

/// Everything a resumed run needs.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct Checkpoint {
    pub simulation: SimulationState,
    /// Each plug-in's state (observers, modifiers), by its name.
    pub plugins: SavedState,
}

/// FNV-1a, 64 bits: detects torn or flipped bytes (not an adversary).
fn checksum(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ b as u64).wrapping_mul(0x0100_0000_01b3)
    })
}

/// The bytes of a checkpoint file.
pub fn encode(checkpoint: &Checkpoint) -> Vec<u8> {
    // Serialising numbers, strings and vectors into memory cannot fail.
    let payload = postcard::to_stdvec(checkpoint).unwrap_or_default();
    let mut out = Vec::with_capacity(HEADER + payload.len());
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(&checksum(&payload).to_le_bytes());
    out.extend_from_slice(&payload);
    out
}

/// Reads a checkpoint from the bytes of `path`'s file.
pub fn decode(bytes: &[u8], path: &Path) -> Result<Checkpoint, CheckpointError> {
    let corrupt = |reason: String| CheckpointError::Corrupt {
        path: path.to_path_buf(),
        reason,
    };
    if bytes.len() < 8 || &bytes[..8] != MAGIC {
        return Err(CheckpointError::NotACheckpoint {
            path: path.to_path_buf(),
        });
    }
    if bytes.len() < HEADER {
        return Err(corrupt(format!(
            "{} bytes, shorter than the header",
            bytes.len()
        )));
    }
    let word = |a: usize, b: usize| -> [u8; 8] {
        let mut w = [0u8; 8];
        w[..b - a].copy_from_slice(&bytes[a..b]);
        w
    };
    let version = u32::from_le_bytes([bytes[8], bytes[9], bytes[10], bytes[11]]);
    if version != FORMAT_VERSION {
        return Err(CheckpointError::Version {
            path: path.to_path_buf(),
            found: version,
            reads: FORMAT_VERSION,
        });
    }
    let length = u64::from_le_bytes(word(12, 20));
    let sum = u64::from_le_bytes(word(20, 28));
    let payload = &bytes[HEADER..];
    if payload.len() as u64 != length {
        return Err(corrupt(format!(
            "{} payload bytes, the header says {length}: truncated",
            payload.len()
        )));
    }
    if checksum(payload) != sum {
        return Err(corrupt("checksum mismatch".into()));
    }
    postcard::from_bytes(payload).map_err(|e| corrupt(format!("cannot decode: {e}")))
}

/// Reads the checkpoint file at `path`.
pub fn read(path: &Path) -> Result<Checkpoint, CheckpointError> {
    let bytes = std::fs::read(path).map_err(|source| CheckpointError::Io {
        action: "read",
        path: path.to_path_buf(),
        source,
    })?;
    decode(&bytes, path)
}

/// Writes `checkpoint` to `path` atomically (temporary file, fsync, rename, fsync of the
/// folder).
pub fn write(path: &Path, checkpoint: &Checkpoint) -> Result<(), CheckpointError> {
    let io = |source| CheckpointError::Io {
        action: "write",
        path: path.to_path_buf(),
        source,
    };
    let tmp = path.with_extension("tmp");
    {
        let mut f = std::fs::File::create(&tmp).map_err(io)?;
        f.write_all(&encode(checkpoint)).map_err(io)?;
        f.sync_all().map_err(io)?;
    }
    std::fs::rename(&tmp, path).map_err(io)?;
    if let Some(dir) = path.parent()
        && let Ok(d) = std::fs::File::open(dir)
    {
        let _ = d.sync_all();
    }
    Ok(())
}

/// A run's checkpoint folder (`OUT/checkpoints`): `step-NNNNNNNNNNNN.tck`, the last two kept.
pub struct CheckpointDir {
    dir: PathBuf,
}

impl CheckpointDir {
    pub fn new(out: &Path) -> Self {
        Self {
            dir: out.join("checkpoints"),
        }
    }

    pub fn path(&self) -> &Path {
        &self.dir
    }

    /// The checkpoint files, oldest first.
    pub fn list(&self) -> Vec<PathBuf> {
        let mut files: Vec<PathBuf> = std::fs::read_dir(&self.dir)
            .into_iter()
            .flatten()
            .flatten()
            .map(|e| e.path())
            .filter(|p| {
                p.extension().is_some_and(|e| e == "tck")
                    && p.file_name()
                        .and_then(|n| n.to_str())
                        .is_some_and(|n| n.starts_with("step-"))
            })
            .collect();
        files.sort();
        files
    }

    /// Writes the checkpoint of `step` and deletes all but the last two.
    pub fn save(&self, step: u64, checkpoint: &Checkpoint) -> Result<PathBuf, CheckpointError> {
        std::fs::create_dir_all(&self.dir).map_err(|source| CheckpointError::Io {
            action: "create the folder of",
            path: self.dir.clone(),
            source,
        })?;
        let path = self.dir.join(format!("step-{step:012}.tck"));
        write(&path, checkpoint)?;
        let files = self.list();
        for old in &files[..files.len().saturating_sub(2)] {
            let _ = std::fs::remove_file(old);
        }
        Ok(path)
    }

    /// The newest readable checkpoint and its path. A damaged newest one is skipped for the
    /// one before (its error is returned with it, to be reported); with none readable, the
    /// newest one's error.
    pub fn latest(
        &self,
    ) -> Result<(PathBuf, Checkpoint, Option<CheckpointError>), CheckpointError> {
        let files = self.list();
        let mut skipped = None;
        for path in files.iter().rev() {
            match read(path) {
                Ok(c) => return Ok((path.clone(), c, skipped)),
                Err(e) if skipped.is_none() => skipped = Some(e),
                Err(_) => {}
            }
        }
        Err(skipped.unwrap_or(CheckpointError::None {
            dir: self.dir.clone(),
        }))
    }
}

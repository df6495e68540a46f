//! Writers of run outputs: the observable time series and particle tables (CSV), particle
//! snapshots and contact networks (VTK XML PolyData with ParaView `.pvd` series).

pub mod cadence;
pub mod checkpoint;
pub mod contacts;
pub mod csv;
pub mod vtk;

use std::io::Write;
use std::path::Path;

/// Writes `bytes` to `path` atomically: a temporary file in the same folder, flushed to disk,
/// then renamed over the target, so a reader (or a crash) never sees a half-written file.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let tmp = path.with_extension(format!(
        "{}.tmp",
        path.extension().and_then(|e| e.to_str()).unwrap_or("")
    ));
    {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
    }
    std::fs::rename(&tmp, path)
}

/// Writes each `(name, text)` into `dir` (made if missing) with [`write_atomic`]; an error
/// names the file.
pub fn write_files<N: AsRef<Path>>(
    dir: &Path,
    files: impl IntoIterator<Item = (N, String)>,
) -> Result<(), crate::error::RunError> {
    use crate::error::RunError;
    std::fs::create_dir_all(dir).map_err(|e| RunError::io(dir, e))?;
    for (name, text) in files {
        let path = dir.join(name);
        write_atomic(&path, text.as_bytes()).map_err(|e| RunError::io(&path, e))?;
    }
    Ok(())
}

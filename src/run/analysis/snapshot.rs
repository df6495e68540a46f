//! Reading a run's particle snapshots back: `particles.pvd` and the `vtk/particles_*.vtp` it
//! lists (as written by [`crate::io::output::vtk`]).

use super::AnalysisError;
use crate::Vec3;
use std::path::{Path, PathBuf};
use vtkio::model::{Attribute, DataSet, Piece};

/// One particle snapshot (points in id order).
#[derive(Clone, Debug, Default)]
pub struct Snapshot {
    pub t: f64,
    pub position: Vec<Vec3>,
    pub velocity: Vec<Vec3>,
    pub radius: Vec<f64>,
    pub tag: Vec<u32>,
    /// Each particle's material index, and its numbers of particle and wall contacts (empty
    /// for snapshots written before they were).
    pub material: Vec<u16>,
    pub coordination: Vec<u32>,
    pub wall_contacts: Vec<u32>,
}

/// The particle snapshots listed in `dir/particles.pvd`, as `(t, file)` in time order.
pub fn list(dir: &Path) -> Result<Vec<(f64, PathBuf)>, AnalysisError> {
    let pvd = dir.join("particles.pvd");
    let text = match std::fs::read_to_string(&pvd) {
        Ok(text) => text,
        // A run without snapshots (`vtk_every = 0`) has no index: none to list.
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(e) => return Err(AnalysisError::io(&pvd, e)),
    };
    let attr = |line: &str, key: &str| -> Option<String> {
        let start = line.find(&format!("{key}=\""))? + key.len() + 2;
        let len = line[start..].find('"')?;
        Some(line[start..start + len].to_string())
    };
    let mut out = Vec::new();
    for (k, line) in text.lines().enumerate() {
        if !line.contains("<DataSet") || attr(line, "part").as_deref() != Some("0") {
            continue;
        }
        let bad = |what: &str| AnalysisError::Format {
            file: pvd.clone(),
            line: k + 1,
            problem: what.to_string(),
        };
        let t: f64 = attr(line, "timestep")
            .and_then(|t| t.parse().ok())
            .ok_or_else(|| bad("no readable timestep"))?;
        let file = attr(line, "file").ok_or_else(|| bad("no file"))?;
        out.push((t, dir.join(file)));
    }
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    Ok(out)
}

/// Reads one `particles_*.vtp` snapshot taken at time `t`.
pub fn read(path: &Path, t: f64) -> Result<Snapshot, AnalysisError> {
    let bad = |problem: String| AnalysisError::Format {
        file: path.to_path_buf(),
        line: 0,
        problem,
    };
    let vtk = vtkio::Vtk::import(path).map_err(|e| bad(format!("not readable as VTK: {e}")))?;
    let DataSet::PolyData { pieces, .. } = vtk.data else {
        return Err(bad("not PolyData".into()));
    };
    let Some(Piece::Inline(piece)) = pieces.into_iter().next() else {
        return Err(bad("no inline piece".into()));
    };
    let triples = |v: Vec<f64>| -> Vec<Vec3> {
        v.chunks_exact(3)
            .map(|c| Vec3::new(c[0], c[1], c[2]))
            .collect()
    };
    let position = triples(
        piece
            .points
            .cast_into::<f64>()
            .ok_or_else(|| bad("points are not numbers".into()))?,
    );
    let mut snapshot = Snapshot {
        t,
        ..Default::default()
    };
    for attribute in piece.data.point {
        let Attribute::DataArray(a) = attribute else {
            continue;
        };
        match a.name.as_str() {
            "radius" => snapshot.radius = a.data.cast_into().unwrap_or_default(),
            "velocity" => snapshot.velocity = triples(a.data.cast_into().unwrap_or_default()),
            "tag" => snapshot.tag = a.data.cast_into().unwrap_or_default(),
            "material" => snapshot.material = a.data.cast_into().unwrap_or_default(),
            "coordination" => snapshot.coordination = a.data.cast_into().unwrap_or_default(),
            "wall_contacts" => snapshot.wall_contacts = a.data.cast_into().unwrap_or_default(),
            _ => {}
        }
    }
    let n = position.len();
    if snapshot.radius.len() != n || snapshot.velocity.len() != n || snapshot.tag.len() != n {
        return Err(bad(format!(
            "expected radius, velocity and tag for each of the {n} points"
        )));
    }
    snapshot.position = position;
    Ok(snapshot)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::particles::Particles;

    #[test]
    fn reads_back_what_the_writer_wrote() {
        let dir = std::env::temp_dir().join(format!("tumble-snapshot-{}", std::process::id()));
        std::fs::create_dir_all(dir.join("vtk")).unwrap();
        let mut p = Particles::default();
        for k in 0..5 {
            let init = crate::engine::particles::ParticleInit {
                position: Vec3::new(0.1 * k as f64, -0.2, 0.3),
                velocity: Vec3::new(1.0, 2.0, k as f64),
                angular_velocity: Vec3::ZERO,
                radius: 0.005 + 1e-4 * k as f64,
                material: 0,
                tag: (k % 2) as u32,
            };
            p.push(&init, 2500.0);
        }
        let file = dir.join("vtk/particles_000000.vtp");
        let contacts = crate::io::output::contacts::ParticleContacts::new(&p, None);
        crate::io::output::vtk::write_vtp(&file, &p, &contacts).unwrap();
        let s = read(&file, 0.5).unwrap();
        assert_eq!(s.position, p.position);
        assert_eq!(s.velocity, p.velocity);
        assert_eq!(s.radius, p.radius);
        assert_eq!(s.tag, p.tag);
        assert_eq!(s.material, p.material);
        assert_eq!(s.coordination, vec![0; 5]);
        assert_eq!(s.wall_contacts, vec![0; 5]);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}

//! VTK XML PolyData particle snapshots (`.vtp`, written with `vtkio`) and the ParaView series
//! file (`.pvd`) that lists them with their times.

use crate::kinematics::Pose;
use crate::particles::Particles;
use crate::wall::{Shape, Wall};
use std::path::{Path, PathBuf};
use vtkio::model::{
    Attribute, Attributes, ByteOrder, DataArray, DataSet, ElementType, IOBuffer, PolyDataPiece,
    Version, VertexNumbers, Vtk,
};

/// Writes numbered snapshots into a folder and keeps the `.pvd` index current. Each
/// snapshot has the particles (part 0) and every mesh wall at its pose (parts 1, 2, ...).
pub struct SnapshotSeries {
    dir: PathBuf,
    pvd: PathBuf,
    /// `(time, part, file)`.
    entries: Vec<(f64, usize, String)>,
    snapshots: usize,
}

impl SnapshotSeries {
    /// Snapshots go to `dir/vtk/particles_NNNNNN.vtp`, the index to `dir/particles.pvd`.
    pub fn create(dir: &Path) -> std::io::Result<Self> {
        let vtk = dir.join("vtk");
        std::fs::create_dir_all(&vtk)?;
        Ok(Self {
            dir: vtk,
            pvd: dir.join("particles.pvd"),
            entries: Vec::new(),
            snapshots: 0,
        })
    }

    /// Continues the series of an interrupted run from its state at a checkpoint
    /// ([`SnapshotSeries::state`]); the index is rewritten at the next snapshot.
    pub fn resume(
        dir: &Path,
        entries: Vec<(f64, usize, String)>,
        snapshots: usize,
    ) -> std::io::Result<Self> {
        let mut s = Self::create(dir)?;
        s.entries = entries;
        s.snapshots = snapshots;
        s.write_index()?;
        Ok(s)
    }

    /// The index entries and the snapshot count, for a checkpoint.
    pub fn state(&self) -> (Vec<(f64, usize, String)>, usize) {
        (self.entries.clone(), self.snapshots)
    }

    /// Writes the particles and the mesh walls (posed for time `t`) and rewrites the index.
    pub fn write(&mut self, p: &Particles, walls: &[Wall], t: f64) -> std::io::Result<PathBuf> {
        let k = self.snapshots;
        self.snapshots += 1;
        let name = format!("particles_{k:06}.vtp");
        let path = self.dir.join(&name);
        write_vtp(&path, p)?;
        self.entries.push((t, 0, format!("vtk/{name}")));
        let mut part = 0;
        for w in walls {
            if let Shape::Mesh(m) = &w.shape {
                part += 1;
                let name = format!("wall_{}_{k:06}.vtp", w.name);
                let pose = Pose::at(&w.motion, t);
                let points: Vec<f64> = m
                    .vertices()
                    .iter()
                    .flat_map(|v| pose.to_world(*v).to_array())
                    .collect();
                write_mesh_vtp(&self.dir.join(&name), points, m.indices())?;
                self.entries.push((t, part, format!("vtk/{name}")));
            }
        }
        self.write_index()?;
        Ok(path)
    }

    /// Rewrites the `.pvd` index from the entries.
    fn write_index(&self) -> std::io::Result<()> {
        let mut xml = String::from(
            "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <Collection>\n",
        );
        for (t, part, file) in &self.entries {
            xml.push_str(&format!(
                "    <DataSet timestep=\"{t}\" group=\"\" part=\"{part}\" file=\"{file}\"/>\n"
            ));
        }
        xml.push_str("  </Collection>\n</VTKFile>\n");
        super::write_atomic(&self.pvd, xml.as_bytes())
    }
}

fn scalars(name: &str, data: IOBuffer) -> Attribute {
    Attribute::DataArray(DataArray {
        name: name.into(),
        elem: ElementType::Scalars {
            num_comp: 1,
            lookup_table: None,
        },
        data,
    })
}

fn vectors(name: &str, v: &[crate::Vec3]) -> Attribute {
    Attribute::DataArray(DataArray {
        name: name.into(),
        elem: ElementType::Vectors,
        data: IOBuffer::F64(v.iter().flat_map(|x| x.to_array()).collect()),
    })
}

/// A wall mesh as XML PolyData (triangles).
fn write_mesh_vtp(path: &Path, points: Vec<f64>, triangles: &[[u32; 3]]) -> std::io::Result<()> {
    let piece = PolyDataPiece {
        points: IOBuffer::F64(points),
        polys: Some(VertexNumbers::XML {
            connectivity: triangles.iter().flat_map(|t| t.map(u64::from)).collect(),
            offsets: (1..=triangles.len() as u64).map(|k| 3 * k).collect(),
        }),
        ..Default::default()
    };
    encode(path, piece)
}

fn encode(path: &Path, piece: PolyDataPiece) -> std::io::Result<()> {
    let vtk = Vtk {
        version: Version::new_xml(1, 0),
        byte_order: ByteOrder::LittleEndian,
        title: String::from("tumble"),
        file_path: None,
        data: DataSet::inline(piece),
    };
    let mut bytes = Vec::new();
    vtk.write_xml(&mut bytes)
        .map_err(|e| std::io::Error::other(format!("VTK encoding failed: {e}")))?;
    super::write_atomic(path, &bytes)
}

/// One particle snapshot as XML PolyData: a vertex per sphere with `radius`, `velocity`,
/// `angular_velocity`, `tag` and `id` point data (use ParaView's Glyph filter with
/// `radius` as scale, factor 2 for a sphere of unit diameter). Points are in id order, so a
/// particle keeps its point index from one snapshot to the next.
pub fn write_vtp(path: &Path, p: &Particles) -> std::io::Result<()> {
    let n = p.len();
    let order = p.by_id();
    let pick = |v: &[crate::Vec3]| -> Vec<crate::Vec3> { order.iter().map(|&i| v[i]).collect() };
    let points: Vec<f64> = order
        .iter()
        .flat_map(|&i| p.position[i].to_array())
        .collect();
    let piece = PolyDataPiece {
        points: IOBuffer::F64(points),
        verts: Some(VertexNumbers::XML {
            connectivity: (0..n as u64).collect(),
            offsets: (1..=n as u64).collect(),
        }),
        data: Attributes {
            point: vec![
                scalars(
                    "radius",
                    IOBuffer::F64(order.iter().map(|&i| p.radius[i]).collect()),
                ),
                vectors("velocity", &pick(&p.velocity)),
                vectors("angular_velocity", &pick(&p.angular_velocity)),
                scalars(
                    "tag",
                    IOBuffer::U32(order.iter().map(|&i| p.tag[i]).collect()),
                ),
                scalars(
                    "id",
                    IOBuffer::U64(order.iter().map(|&i| p.id[i]).collect()),
                ),
            ],
            cell: Vec::new(),
        },
        ..Default::default()
    };
    encode(path, piece)
}

//! VTK XML PolyData particle snapshots (`.vtp`, written with `vtkio`) and the ParaView series
//! file (`.pvd`) that lists them with their times.

use super::contacts::{ContactLine, ParticleContacts};
use crate::engine::kinematics::Pose;
use crate::engine::particles::Particles;
use crate::engine::wall::mesh::CellArray;
use crate::engine::wall::{Shape, Wall};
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

    /// Writes the particles (with what their contacts add up to) and the mesh walls (posed for
    /// time `t`, with the cell data `cells` gives for a wall index, if any) and rewrites the
    /// index.
    pub fn write(
        &mut self,
        p: &Particles,
        contacts: &ParticleContacts,
        walls: &[Wall],
        t: f64,
        cells: &dyn Fn(usize) -> Vec<CellArray>,
    ) -> std::io::Result<PathBuf> {
        let k = self.snapshots;
        self.snapshots += 1;
        let name = format!("particles_{k:06}.vtp");
        let path = self.dir.join(&name);
        write_vtp(&path, p, contacts)?;
        self.entries.push((t, 0, format!("vtk/{name}")));
        let mut part = 0;
        for (index, w) in walls.iter().enumerate() {
            if let Shape::Mesh(m) = &w.shape {
                part += 1;
                let name = format!("wall_{}_{k:06}.vtp", w.name);
                let pose = Pose::at(&w.motion, t);
                let points: Vec<f64> = m
                    .vertices()
                    .iter()
                    .flat_map(|v| pose.to_world(*v).to_array())
                    .collect();
                write_mesh_vtp(&self.dir.join(&name), points, m.indices(), cells(index))?;
                self.entries.push((t, part, format!("vtk/{name}")));
            }
        }
        self.write_index()?;
        Ok(path)
    }

    /// Rewrites the `.pvd` index from the entries.
    fn write_index(&self) -> std::io::Result<()> {
        write_pvd(&self.pvd, &self.entries)
    }
}

/// Writes a ParaView collection of `(time, part, file)` entries.
fn write_pvd(path: &Path, entries: &[(f64, usize, String)]) -> std::io::Result<()> {
    let mut xml = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <Collection>\n",
    );
    for (t, part, file) in entries {
        xml.push_str(&format!(
            "    <DataSet timestep=\"{t}\" group=\"\" part=\"{part}\" file=\"{file}\"/>\n"
        ));
    }
    xml.push_str("  </Collection>\n</VTKFile>\n");
    crate::base::files::write_atomic(path, xml.as_bytes())
}

/// Contact networks, numbered, in `dir/vtk/contacts_NNNNNN.vtp`, indexed by `dir/contacts.pvd`.
pub struct NetworkSeries {
    dir: PathBuf,
    pvd: PathBuf,
    /// `(time, 0, file)`.
    entries: Vec<(f64, usize, String)>,
}

impl NetworkSeries {
    /// Continues from the index entries of a checkpoint (none for a fresh run).
    pub fn new(dir: &Path, entries: Vec<(f64, usize, String)>) -> std::io::Result<Self> {
        let vtk = dir.join("vtk");
        std::fs::create_dir_all(&vtk)?;
        let s = Self {
            dir: vtk,
            pvd: dir.join("contacts.pvd"),
            entries,
        };
        write_pvd(&s.pvd, &s.entries)?;
        Ok(s)
    }

    pub fn entries(&self) -> &[(f64, usize, String)] {
        &self.entries
    }

    /// Writes the network of time `t` and rewrites the index.
    pub fn write(&mut self, lines: &[ContactLine], t: f64) -> std::io::Result<PathBuf> {
        let name = format!("contacts_{:06}.vtp", self.entries.len());
        let path = self.dir.join(&name);
        write_network_vtp(&path, lines)?;
        self.entries.push((t, 0, format!("vtk/{name}")));
        write_pvd(&self.pvd, &self.entries)?;
        Ok(path)
    }
}

/// A contact network as XML PolyData: a line per contact from the particle's centre to the
/// partner's centre (or the contact point on a wall), with cell data `force` (on the
/// particle), `normal_force` (positive in compression), `tangential_force`, `overlap`, `id`,
/// `partner_id` (-1 for a wall) and `wall` (-1 for a particle pair).
pub fn write_network_vtp(path: &Path, lines: &[ContactLine]) -> std::io::Result<()> {
    let n = lines.len() as u64;
    let points: Vec<f64> = lines
        .iter()
        .flat_map(|c| c.from.to_array().into_iter().chain(c.to.to_array()))
        .collect();
    let forces: Vec<crate::Vec3> = lines.iter().map(|c| c.force).collect();
    let column = |f: fn(&ContactLine) -> f64| IOBuffer::F64(lines.iter().map(f).collect());
    let index = |f: fn(&ContactLine) -> i64| IOBuffer::I64(lines.iter().map(f).collect());
    let piece = PolyDataPiece {
        points: IOBuffer::F64(points),
        lines: Some(VertexNumbers::XML {
            connectivity: (0..2 * n).collect(),
            offsets: (1..=n).map(|k| 2 * k).collect(),
        }),
        data: Attributes {
            point: Vec::new(),
            cell: vec![
                vectors("force", &forces),
                scalars("normal_force", column(|c| c.normal_force)),
                scalars("tangential_force", column(|c| c.tangential_force)),
                scalars("overlap", column(|c| c.overlap)),
                scalars("id", index(|c| c.id as i64)),
                scalars(
                    "partner_id",
                    index(|c| c.partner_id.map_or(-1, |j| j as i64)),
                ),
                scalars("wall", index(|c| c.wall.map_or(-1, |w| w as i64))),
            ],
        },
        ..Default::default()
    };
    encode(path, piece)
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

/// A wall mesh as XML PolyData (triangles), with cell data.
fn write_mesh_vtp(
    path: &Path,
    points: Vec<f64>,
    triangles: &[[u32; 3]],
    cells: Vec<CellArray>,
) -> std::io::Result<()> {
    let cell = cells
        .into_iter()
        .map(|c| {
            let elem = if c.components == 3 {
                ElementType::Vectors
            } else {
                ElementType::Scalars {
                    num_comp: c.components,
                    lookup_table: None,
                }
            };
            Attribute::DataArray(DataArray {
                name: c.name,
                elem,
                data: IOBuffer::F64(c.values),
            })
        })
        .collect();
    let piece = PolyDataPiece {
        points: IOBuffer::F64(points),
        polys: Some(VertexNumbers::XML {
            connectivity: triangles.iter().flat_map(|t| t.map(u64::from)).collect(),
            offsets: (1..=triangles.len() as u64).map(|k| 3 * k).collect(),
        }),
        data: Attributes {
            point: Vec::new(),
            cell,
        },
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
    crate::base::files::write_atomic(path, &bytes)
}

/// One particle snapshot as XML PolyData: a vertex per sphere with `radius`, `velocity`,
/// `angular_velocity`, `tag`, `id`, `material` (the index of its `[[material]]` in the case
/// file, from 0), `contact_force` (N), `coordination` and `wall_contacts` point data (use
/// ParaView's Glyph filter with `radius` as scale, factor 2 for a sphere of unit diameter).
/// Points are in id order, so a particle keeps its point index from one snapshot to the next.
pub fn write_vtp(path: &Path, p: &Particles, contacts: &ParticleContacts) -> std::io::Result<()> {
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
                scalars(
                    "material",
                    IOBuffer::U16(order.iter().map(|&i| p.material[i]).collect()),
                ),
                scalars(
                    "contact_force",
                    IOBuffer::F64(order.iter().map(|&i| contacts.contact_force[i]).collect()),
                ),
                scalars(
                    "coordination",
                    IOBuffer::U32(order.iter().map(|&i| contacts.coordination[i]).collect()),
                ),
                scalars(
                    "wall_contacts",
                    IOBuffer::U32(order.iter().map(|&i| contacts.wall_contacts[i]).collect()),
                ),
            ],
            cell: Vec::new(),
        },
        ..Default::default()
    };
    encode(path, piece)
}

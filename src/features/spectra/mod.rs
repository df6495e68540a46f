//! Collision-energy spectra (`[impact_spectra]`): how many collisions of each normal impact
//! energy a window sees, per kind of contact, in logarithmic bins.
//!
//! A collision is a contact that begins: two particles that touch at a force evaluation and
//! did not at the one before, or a particle-wall contact that no contact of the step before
//! handed its history to (SPEC section 7). Its energy is the normal impact energy at first
//! contact,
//!
//! `E = m* v_n^2 / 2`, with `m* = m_i m_j / (m_i + m_j)` (the particle's mass on a wall)
//!
//! and `v_n` the normal approach speed of the two surfaces at the first evaluation that finds
//! them touching: the energy the normal spring and dashpot take up in the collision, the
//! measure of the DEM collision-energy spectra of tumbling mills (Cleary 2001, Int. J. Miner.
//! Process. 63: 79-114, the "normal energy" spectrum; Tavares & de Carvalho 2009, Chem. Eng.
//! Sci. 64: 3766, who feed such spectra to breakage models). The frequency of a bin is its
//! count over the window's length.
//!
//! Contacts are of four kinds: particle-particle; particle-shell and particle-lifter, on the
//! `[output] shell_walls` (a mesh triangle is the shell's when its three vertices lie on the
//! mesh's outer radius about the wall's rotation axis, a lifter's otherwise; an analytic shell
//! wall is all shell; a triangle facing along the axis is an end plate's); and
//! particle-other-wall (end plates and the rest).

pub mod observer;

pub use observer::KIND;

use crate::Vec3;
use crate::engine::kinematics::Motion;
use crate::engine::sim::Simulation;
use crate::engine::wall::{NO_TRIANGLE, Shape, Wall};
use std::collections::BTreeMap;

/// What the case asks for.
#[derive(Clone, Debug, PartialEq)]
pub struct SpectraSpec {
    /// The window `(from, to]`, s.
    pub from: f64,
    pub to: f64,
    /// Logarithmic bins per decade of energy.
    pub bins_per_decade: u32,
}

/// The kinds of contact with a spectrum of their own.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Kind {
    ParticleParticle,
    Shell,
    Lifter,
    OtherWall,
}

impl Kind {
    pub const ALL: [Kind; 4] = [
        Kind::ParticleParticle,
        Kind::Shell,
        Kind::Lifter,
        Kind::OtherWall,
    ];

    /// Its name in the tables.
    pub fn name(self) -> &'static str {
        match self {
            Kind::ParticleParticle => "particle-particle",
            Kind::Shell => "particle-shell",
            Kind::Lifter => "particle-lifter",
            Kind::OtherWall => "particle-other-wall",
        }
    }
}

/// A vertex is on the shell when its distance from the axis is within this fraction of the
/// mesh's largest: far more than an STL's single-precision rounding (1e-7), far less than a
/// lifter's height (the shipped lifter drum's: 10% of the radius).
pub const SHELL_TOLERANCE: f64 = 1e-3;

/// How each wall's contacts are classified.
#[derive(Clone, Debug, PartialEq)]
pub enum WallKinds {
    /// Every contact of the wall is of this kind.
    All(Kind),
    /// Per triangle of a shell mesh: shell or lifter.
    Triangles(Vec<Kind>),
}

/// The kinds of the walls of a scene whose shell walls are `shell_walls`.
pub fn classify(walls: &[Wall], shell_walls: &[usize]) -> Vec<WallKinds> {
    walls
        .iter()
        .enumerate()
        .map(|(w, wall)| {
            if !shell_walls.contains(&w) {
                return WallKinds::All(Kind::OtherWall);
            }
            match (&wall.shape, &wall.motion) {
                (Shape::Mesh(mesh), Motion::Rotating(r)) => WallKinds::Triangles(triangle_kinds(
                    mesh.vertices(),
                    mesh.indices(),
                    r.axis_point,
                    r.axis,
                )),
                _ => WallKinds::All(Kind::Shell),
            }
        })
        .collect()
}

/// A triangle faces along the axis (an end plate meshed with the shell) when its normal is
/// within about 8 degrees of it.
pub const AXIAL_COSINE: f64 = 0.99;

/// The kind of each triangle of a shell mesh (body frame) about the axis through `point`
/// along `axis`: an end plate's (other wall) when it faces along the axis, the shell's when
/// its three vertices lie on the outer radius, a lifter's otherwise.
pub fn triangle_kinds(
    vertices: &[Vec3],
    indices: &[[u32; 3]],
    point: Vec3,
    axis: Vec3,
) -> Vec<Kind> {
    let axis = axis.normalize();
    let radius = |v: Vec3| {
        let d = v - point;
        (d - d.dot(axis) * axis).length()
    };
    let outer = vertices.iter().map(|&v| radius(v)).fold(0.0, f64::max);
    let on_shell = |k: u32| radius(vertices[k as usize]) >= outer * (1.0 - SHELL_TOLERANCE);
    indices
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|k| vertices[k as usize]);
            let normal = (b - a).cross(c - a).normalize_or_zero();
            if normal.dot(axis).abs() > AXIAL_COSINE {
                Kind::OtherWall
            } else if t.iter().all(|&k| on_shell(k)) {
                Kind::Shell
            } else {
                Kind::Lifter
            }
        })
        .collect()
}

/// One kind's histogram.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Histogram {
    /// Collisions per bin `k`: energies in `[edge(k), edge(k + 1))`.
    pub bins: BTreeMap<i32, u64>,
    /// Collisions that began with no approach speed (`v_n <= 0`: a grazing touch).
    pub grazing: u64,
    /// Sum of their energies, J.
    pub energy: f64,
}

impl Histogram {
    pub fn collisions(&self) -> u64 {
        self.grazing + self.bins.values().sum::<u64>()
    }
}

/// The spectra of a window so far.
#[derive(Clone, Debug, PartialEq)]
pub struct Spectra {
    pub bins_per_decade: u32,
    pub kinds: Vec<WallKinds>,
    /// One histogram per [`Kind`], in [`Kind::ALL`] order.
    pub histograms: [Histogram; 4],
    /// Steps summed, and their length.
    pub steps: u64,
    pub dt: f64,
}

/// What a checkpoint keeps of [`Spectra`].
pub type SpectraState = ([Histogram; 4], u64);

impl Spectra {
    pub fn new(kinds: Vec<WallKinds>, bins_per_decade: u32, dt: f64) -> Self {
        Self {
            bins_per_decade,
            kinds,
            histograms: Default::default(),
            steps: 0,
            dt,
        }
    }

    /// The lower edge of bin `k`: `10^(k / b)` J.
    pub fn edge(&self, k: i32) -> f64 {
        10f64.powf(k as f64 / self.bins_per_decade as f64)
    }

    /// The bin of energy `e > 0`: `edge(k) <= e < edge(k + 1)`, with the edges as
    /// [`Spectra::edge`] computes them (the logarithm's rounding corrected).
    pub fn bin(&self, e: f64) -> i32 {
        let mut k = (e.log10() * self.bins_per_decade as f64).floor() as i32;
        while self.edge(k) > e {
            k -= 1;
        }
        while self.edge(k + 1) <= e {
            k += 1;
        }
        k
    }

    /// Counts one collision of `kind` of reduced mass `m` and normal approach speed `v_n`.
    pub fn add(&mut self, kind: Kind, m: f64, v_n: f64) {
        let e = 0.5 * m * v_n * v_n;
        let bin = (v_n > 0.0 && e > 0.0).then(|| self.bin(e));
        let h = &mut self.histograms[kind as usize];
        if let Some(bin) = bin {
            *h.bins.entry(bin).or_insert(0) += 1;
            h.energy += e;
        } else {
            h.grazing += 1;
        }
    }

    /// Counts the collisions of the last force evaluation (one step).
    pub fn add_step(&mut self, sim: &Simulation) {
        let p = sim.particles();
        sim.pair_impacts(|c| {
            let (mi, mj) = (p.mass[c.particle], p.mass[c.partner]);
            self.add(Kind::ParticleParticle, mi * mj / (mi + mj), c.normal_speed);
        });
        sim.wall_contacts(|c| {
            if !c.began {
                return;
            }
            let kind = match &self.kinds[c.wall] {
                WallKinds::All(k) => *k,
                WallKinds::Triangles(t) if c.triangle != NO_TRIANGLE => t[c.triangle as usize],
                WallKinds::Triangles(_) => Kind::Shell,
            };
            // The normal points from the particle to the wall: closing is along it.
            self.add(kind, p.mass[c.particle], c.velocity.dot(c.normal));
        });
        self.steps += 1;
    }

    /// The window's length so far, s.
    pub fn duration(&self) -> f64 {
        self.steps as f64 * self.dt
    }

    pub fn state(&self) -> SpectraState {
        (self.histograms.clone(), self.steps)
    }

    pub fn restore(&mut self, (histograms, steps): &SpectraState) {
        self.histograms = histograms.clone();
        self.steps = *steps;
    }

    /// The table: per kind, a row per bin from the lowest to the highest with a collision
    /// (empty bins between included), with the bin's edges, count, frequency and the frequency
    /// of collisions at least as energetic as its lower edge; the grazing touches as a row
    /// with both edges 0.
    pub fn csv(&self, from: f64, to: f64) -> String {
        let t = self.duration();
        let per_second = |n: u64| if t > 0.0 { n as f64 / t } else { 0.0 };
        let mut out = format!(
            "# collision-energy spectra over t in ({from}, {to}] s ({} steps, {t} s); E = m* v_n^2 \
             / 2 at first contact (docs/liners.md); frequency = collisions / {t} s\n\
             kind,energy_low,energy_high,collisions,frequency,frequency_at_least\n",
            self.steps
        );
        for kind in Kind::ALL {
            let h = &self.histograms[kind as usize];
            let total = h.collisions();
            if h.grazing > 0 {
                let f = per_second(h.grazing);
                out += &format!(
                    "{},0,0,{},{f},{}\n",
                    kind.name(),
                    h.grazing,
                    per_second(total)
                );
            }
            let (Some((&lo, _)), Some((&hi, _))) =
                (h.bins.first_key_value(), h.bins.last_key_value())
            else {
                continue;
            };
            let mut above: u64 = h.bins.values().sum();
            for k in lo..=hi {
                let n = h.bins.get(&k).copied().unwrap_or(0);
                out += &format!(
                    "{},{:e},{:e},{n},{},{}\n",
                    kind.name(),
                    self.edge(k),
                    self.edge(k + 1),
                    per_second(n),
                    per_second(above)
                );
                above -= n;
            }
        }
        out
    }

    /// Per kind: collisions, their frequency, and their mean energy (J).
    pub fn summary(&self) -> String {
        let t = self.duration();
        let mut out = String::from("kind,collisions,frequency,mean_energy,impact_power\n");
        for kind in Kind::ALL {
            let h = &self.histograms[kind as usize];
            let n = h.collisions();
            let mean = if n > 0 { h.energy / n as f64 } else { 0.0 };
            let (f, power) = if t > 0.0 {
                (n as f64 / t, h.energy / t)
            } else {
                (0.0, 0.0)
            };
            out += &format!("{},{n},{f},{mean:e},{power:e}\n", kind.name());
        }
        out
    }
}

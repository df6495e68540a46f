//! Benchmarks behind `tumble bench`: particle-steps per second with the time split between
//! neighbour search, pair forces, wall forces and integration, for the shipped drum cases and
//! for a lifter drum scaled to any number of particles at the same fill.

use crate::Vec3;
use crate::geometry::{DrumSpec, LifterProfile, Lifters};
use crate::particles::ParticleInit;
use crate::scene::Scene;
use crate::sim::PhaseTimes;
use std::fmt::Write;
use std::path::Path;
use std::time::Instant;

/// One timed run.
#[derive(Clone, Debug)]
pub struct BenchResult {
    pub case: String,
    pub threads: usize,
    pub particles: usize,
    pub steps: u64,
    pub seconds: f64,
    /// Mean contacts (all kinds) per particle over the run.
    pub contacts_per_particle: f64,
    pub neighbor_builds: u64,
    pub times: PhaseTimes,
}

impl BenchResult {
    pub fn particle_steps_per_second(&self) -> f64 {
        self.particles as f64 * self.steps as f64 / self.seconds
    }

    pub fn ns_per_particle_step(&self) -> f64 {
        1e9 / self.particle_steps_per_second()
    }

    /// Share of the timed step in each phase: neighbour, pair, wall, integration, other.
    pub fn shares(&self) -> [f64; 5] {
        let t = &self.times;
        let total = t.total.as_secs_f64().max(1e-12);
        let parts = [t.neighbor, t.pair, t.wall, t.integrate].map(|d| d.as_secs_f64() / total);
        [
            parts[0],
            parts[1],
            parts[2],
            parts[3],
            (1.0 - parts.iter().sum::<f64>()).max(0.0),
        ]
    }
}

/// Runs `warmup` untimed steps, then `steps` timed ones, on `threads` threads.
pub fn run(
    case: &str,
    scene: &Scene,
    warmup: u64,
    steps: u64,
    threads: usize,
) -> Result<BenchResult, String> {
    let mut sim = scene.simulation().map_err(|e| e.to_string())?;
    sim.set_threads(threads).map_err(|e| e.to_string())?;
    let (seconds, contacts, samples, builds) = sim.with_threads(|sim| {
        for _ in 0..warmup {
            sim.step();
        }
        let builds = sim.neighbor_builds();
        sim.set_timing(true);
        let (mut contacts, mut samples) = (0.0, 0.0);
        let start = Instant::now();
        for k in 0..steps {
            sim.step();
            if k % 100 == 0 {
                contacts += sim.contact_stats().total() as f64;
                samples += 1.0;
            }
        }
        (start.elapsed().as_secs_f64(), contacts, samples, builds)
    });
    sim.check_health().map_err(|e| e.to_string())?;
    let particles = sim.particles().len();
    Ok(BenchResult {
        case: case.into(),
        threads,
        particles,
        steps,
        seconds,
        contacts_per_particle: contacts / samples / particles as f64,
        neighbor_builds: sim.neighbor_builds() - builds,
        times: sim.phase_times().unwrap_or_default(),
    })
}

/// The lifter drum of the scaling cases: 8 rectangular lifters, length half the diameter,
/// turning at 70% of its critical speed, `n` beads (radius 2.5 mm) on a face-centred cubic
/// lattice whose bed fills 30% of the drum's volume, each bead touching its twelve neighbours
/// (overlaps of about the weight's, so the dense packing is stable from the first step). The
/// shell is a mesh written to `dir`; the caps are analytic.
pub fn scaling_scene(n: usize, dir: &Path) -> Result<Scene, String> {
    let r: f64 = 0.0025;
    // FCC: nearest neighbours at a/sqrt(2) = 2 R (1 - 1e-4); four beads per cube of side a.
    let a = 2.0 * r * (1.0 - 1e-4) * 2f64.sqrt();
    // Drum volume pi D^3 / 8 (L = D/2) holding the bed (a^3/4 per bead) at 30%.
    let diameter = (8.0 * n as f64 * a.powi(3) / 4.0 / (0.3 * std::f64::consts::PI)).cbrt();
    let length = 0.5 * diameter;
    let lifter = (0.04 * diameter).max(2.0 * r);
    let spec = DrumSpec {
        diameter,
        length,
        segments: 180,
        lifters: Some(Lifters {
            count: 8,
            height: lifter,
            width: lifter,
            profile: LifterProfile::Rectangle,
        }),
    };
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let stl = dir.join(format!("scaling-drum-{n}.stl"));
    let triangles = spec.triangles(false).map_err(|e| e.to_string())?;
    crate::wall::stl::write(&stl, &triangles).map_err(|e| format!("{}: {e}", stl.display()))?;
    let radius = 0.5 * diameter;
    let rpm = 0.7 * 60.0 / std::f64::consts::TAU * (9.81 / radius).sqrt();
    let rotation =
        format!("rotation = {{ rpm = {rpm}, axis = [0, 0, 1], axis_point = [0, 0, 0] }}");
    let margin = 0.1 * diameter;
    let text = format!(
        "[simulation]\ndt = 5e-6\nduration = 1\nimpact_velocity = 1.0\nallow_initial_overlap = true\n\
         domain = {{ min = [{lo}, {lo}, {zlo}], max = [{hi}, {hi}, {zhi}] }}\n\n\
         [model]\nnormal = \"ttin\"\ntangential = \"ddt\"\n\n\
         [[material]]\nname = \"beads\"\nyoungs_modulus = 1e8\npoisson = 0.25\ndensity = 2500\n\n\
         [[material]]\nname = \"liner\"\nyoungs_modulus = 1e9\npoisson = 0.3\n\n\
         [[pair]]\nmaterials = [\"beads\", \"beads\"]\nfriction = 0.3\nrestitution = 0.8\n\n\
         [[pair]]\nmaterials = [\"beads\", \"liner\"]\nfriction = 0.5\nrestitution = 0.7\n\n\
         [[wall]]\nname = \"shell\"\nkind = \"mesh\"\nmaterial = \"liner\"\nfile = \"{file}\"\n{rotation}\n\n\
         [[wall]]\nname = \"back\"\nkind = \"disc\"\nmaterial = \"liner\"\ncentre = [0, 0, {zb}]\nnormal = [0, 0, 1]\nradius = {radius}\n{rotation}\n\n\
         [[wall]]\nname = \"front\"\nkind = \"disc\"\nmaterial = \"liner\"\ncentre = [0, 0, {zf}]\nnormal = [0, 0, -1]\nradius = {radius}\n{rotation}\n\n\
         [[particles]]\nmaterial = \"beads\"\nradius = {r}\npositions = [[0, 0, 0]]\n",
        lo = -radius - margin,
        hi = radius + margin,
        zlo = -0.5 * length - margin,
        zhi = 0.5 * length + margin,
        file = stl.display(),
        zb = -0.5 * length,
        zf = 0.5 * length,
    );
    let mut scene =
        crate::config::load_str(&text, &dir.join("scaling.toml")).map_err(|e| e.to_string())?;
    // The lattice: the n lowest sites inside the lifters' circle and between the caps.
    let inner = radius - lifter - 1.5 * r;
    let half = 0.5 * length - 1.5 * r;
    let cells = (inner / a).ceil() as i64 + 1;
    let layers = (half / a).ceil() as i64 + 1;
    let basis = [
        [0.0, 0.0, 0.0],
        [0.5, 0.5, 0.0],
        [0.5, 0.0, 0.5],
        [0.0, 0.5, 0.5],
    ];
    let mut sites: Vec<Vec3> = Vec::new();
    for iy in -cells..=cells {
        for ix in -cells..=cells {
            for iz in -layers..=layers {
                for b in &basis {
                    let p = Vec3::new(ix as f64 + b[0], iy as f64 + b[1], iz as f64 + b[2]) * a;
                    if p.x * p.x + p.y * p.y <= inner * inner && p.z.abs() <= half {
                        sites.push(p);
                    }
                }
            }
        }
    }
    if sites.len() < n {
        return Err(format!(
            "the drum holds only {} lattice sites for {n} beads",
            sites.len()
        ));
    }
    sites.sort_by(|a, b| {
        a.y.total_cmp(&b.y)
            .then(a.x.total_cmp(&b.x))
            .then(a.z.total_cmp(&b.z))
    });
    let material = scene.particles[0].material;
    scene.particles = sites[..n]
        .iter()
        .map(|&position| ParticleInit {
            position,
            velocity: Vec3::ZERO,
            angular_velocity: Vec3::ZERO,
            radius: r,
            material,
            tag: 0,
        })
        .collect();
    Ok(scene)
}

/// The results as a table.
pub fn table(results: &[BenchResult]) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{:<36} {:>7} {:>9} {:>7} {:>12} {:>8} {:>9} {:>8}   {:>5} {:>5} {:>5} {:>5} {:>5}",
        "case",
        "threads",
        "particles",
        "steps",
        "p-steps/s",
        "ns/p-s",
        "contacts",
        "rebuilds",
        "nbr%",
        "pair%",
        "wall%",
        "int%",
        "rest%"
    );
    for r in results {
        let sh = r.shares().map(|x| 100.0 * x);
        let _ = writeln!(
            s,
            "{:<36} {:>7} {:>9} {:>7} {:>12.4e} {:>8.1} {:>9.3} {:>8}   {:>5.1} {:>5.1} {:>5.1} {:>5.1} {:>5.1}",
            r.case,
            r.threads,
            r.particles,
            r.steps,
            r.particle_steps_per_second(),
            r.ns_per_particle_step(),
            r.contacts_per_particle,
            r.neighbor_builds,
            sh[0],
            sh[1],
            sh[2],
            sh[3],
            sh[4]
        );
    }
    s
}

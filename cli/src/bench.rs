//! Benchmarks behind `tumble bench`: particle-steps per second with the time split between
//! neighbour search, pair forces, wall forces and integration, for the shipped drum cases and
//! for a lifter drum scaled to any number of particles at the same fill.

use std::fmt::Write;
use std::path::Path;
use std::time::Instant;
use tumble::Vec3;
use tumble::api::ParticleInit;
use tumble::api::PhaseTimes;
use tumble::api::Scene;
use tumble::api::geometry::{DrumSpec, LifterProfile, Lifters};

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

/// Beads in one slice of the scaling drum.
pub const SLICE_BEADS: usize = 10_000;

/// Bump when the slice's preparation changes, so that an old cached slice is not reused.
const SLICE_VERSION: u32 = 1;

/// Simulated time the poured slice settles with the drum at rest, s.
const SLICE_SETTLE: f64 = 0.25;

/// Simulated time the settled slice then turns, s: about half a revolution, long enough for
/// the cascading flow to establish itself.
const SLICE_TURN: f64 = 0.5;

/// The lifter drum of the scaling cases, built from identical slices along its axis.
///
/// One slice is a drum of length half its diameter with 8 rectangular lifters (4% of the
/// diameter high and wide), turning at 70% of its critical speed, holding
/// [`SLICE_BEADS`] beads of radius 2.5 mm (a bed of about a third of the drum's volume).
/// A drum of `n` beads is `n / SLICE_BEADS` slices long, so every size has the same bed
/// depth, pressure and flow, and the cost per particle-step compares the code, not the physics.
/// The shell is a mesh; the caps are analytic discs.
#[derive(Clone, Copy, Debug)]
pub struct ScalingDrum {
    pub bead_radius: f64,
    pub diameter: f64,
    /// Length of one slice.
    pub slice_length: f64,
    pub lifter: f64,
    /// Angular speed, rad/s.
    pub omega: f64,
}

impl Default for ScalingDrum {
    fn default() -> Self {
        let r: f64 = 0.0025;
        // Sized as the drum that holds the slice's beads on an FCC lattice of touching
        // spheres (a^3 / 4 per bead, a = 2 sqrt(2) R) at 30% of its volume pi D^3 / 8.
        let a = 2.0 * r * 2f64.sqrt();
        let diameter =
            (8.0 * SLICE_BEADS as f64 * a.powi(3) / 4.0 / (0.3 * std::f64::consts::PI)).cbrt();
        Self {
            bead_radius: r,
            diameter,
            slice_length: 0.5 * diameter,
            lifter: 0.04 * diameter,
            omega: 0.7 * (9.81 / (0.5 * diameter)).sqrt(),
        }
    }
}

/// The prepared slice's name in `cache` and its beads' and angle's files.
fn slice_files(cache: &Path) -> (String, std::path::PathBuf, std::path::PathBuf) {
    let name = format!("scaling-slice-v{SLICE_VERSION}-{SLICE_BEADS}");
    let (beads, angle) = (format!("{name}.csv"), format!("{name}.angle"));
    (name, cache.join(beads), cache.join(angle))
}

/// How many slices of `unit` beads make `n` beads, or why `n` is not a drum size.
pub fn whole_slices(n: usize, unit: usize) -> Result<usize, String> {
    if unit == 0 || n == 0 || !n.is_multiple_of(unit) {
        return Err(format!(
            "the scaling drums are whole slices of {unit} beads; {n} is not a multiple of \
             {unit}: give multiples of {unit}, e.g. {unit},{},{}",
            10 * unit,
            100 * unit
        ));
    }
    Ok(n / unit)
}

/// A turned slice of the scaling drum: its beads and the angle the drum had turned when they
/// were saved.
#[derive(Clone, Debug)]
pub struct ScalingSlice {
    pub beads: Vec<ParticleInit>,
    pub angle: f64,
}

impl ScalingDrum {
    /// Writes the shell of a drum `slices` long, turned by `angle` about its axis, to `path`.
    fn write_shell(&self, slices: usize, angle: f64, path: &Path) -> Result<(), String> {
        let spec = DrumSpec {
            diameter: self.diameter,
            length: slices as f64 * self.slice_length,
            segments: 180,
            lifters: Some(Lifters {
                count: 8,
                height: self.lifter,
                width: self.lifter,
                profile: LifterProfile::Rectangle,
            }),
        };
        let turn = tumble::Quat::from_rotation_z(angle);
        let triangles: Vec<[Vec3; 3]> = spec
            .triangles(false)
            .map_err(|e| e.to_string())?
            .into_iter()
            .map(|t| t.map(|v| turn * v))
            .collect();
        tumble::api::wall::stl::write(path, &triangles)
            .map_err(|e| format!("{}: {e}", path.display()))
    }

    /// The case file of a drum `slices` long whose shell is the STL file `stl_name` next to
    /// it, turning from `start`, with the `[[particles]]` table `particles`.
    fn case_text(&self, slices: usize, stl_name: &str, start: f64, particles: &str) -> String {
        let radius = 0.5 * self.diameter;
        let length = slices as f64 * self.slice_length;
        let margin = 0.1 * self.diameter;
        let rpm = self.omega * 60.0 / std::f64::consts::TAU;
        let rotation = format!(
            "rotation = {{ rpm = {rpm}, start = {start}, axis = [0, 0, 1], axis_point = [0, 0, 0] }}"
        );
        format!(
            "[simulation]\ndt = 5e-6\nduration = 1\nimpact_velocity = 2.0\nallow_initial_overlap = true\nseed = 1\n\
             domain = {{ min = [{lo}, {lo}, {zlo}], max = [{hi}, {hi}, {zhi}] }}\n\n\
             [model]\nnormal = \"ttin\"\ntangential = \"ddt\"\n\n\
             [[material]]\nname = \"beads\"\nyoungs_modulus = 1e8\npoisson = 0.25\ndensity = 2500\n\n\
             [[material]]\nname = \"liner\"\nyoungs_modulus = 1e9\npoisson = 0.3\n\n\
             [[pair]]\nmaterials = [\"beads\", \"beads\"]\nfriction = 0.3\nrestitution = 0.8\n\n\
             [[pair]]\nmaterials = [\"beads\", \"liner\"]\nfriction = 0.5\nrestitution = 0.7\n\n\
             [[wall]]\nname = \"shell\"\nkind = \"mesh\"\nmaterial = \"liner\"\nfile = \"{file}\"\n{rotation}\n\n\
             [[wall]]\nname = \"back\"\nkind = \"disc\"\nmaterial = \"liner\"\ncentre = [0, 0, {zb}]\nnormal = [0, 0, 1]\nradius = {radius}\n{rotation}\n\n\
             [[wall]]\nname = \"front\"\nkind = \"disc\"\nmaterial = \"liner\"\ncentre = [0, 0, {zf}]\nnormal = [0, 0, -1]\nradius = {radius}\n{rotation}\n\n\
             [[particles]]\nmaterial = \"beads\"\nradius = {r}\n{particles}\n",
            lo = -radius - margin,
            hi = radius + margin,
            zlo = -0.5 * length - margin,
            zhi = 0.5 * length + margin,
            file = stl_name,
            zb = -0.5 * length,
            zf = 0.5 * length,
            r = self.bead_radius,
        )
    }

    /// The slice prepared in `cache` by [`ScalingDrum::slice`], or why there is none.
    pub fn slice_prepared(&self, cache: &Path) -> Result<ScalingSlice, String> {
        let (_, beads_file, angle_file) = slice_files(cache);
        let text = |path: &Path| {
            std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))
        };
        let beads = tumble::api::output::csv::read_particles(&text(&beads_file)?, |_| Ok(0))
            .map_err(|(line, e)| format!("{}:{line}: {e}", beads_file.display()))?;
        let angle = text(&angle_file)?
            .trim()
            .parse::<f64>()
            .map_err(|e| format!("{}: {e}", angle_file.display()))?;
        if beads.len() != SLICE_BEADS {
            return Err(format!(
                "{}: {} beads, not {SLICE_BEADS}",
                beads_file.display(),
                beads.len()
            ));
        }
        Ok(ScalingSlice { beads, angle })
    }

    /// One slice, poured, settled and turned, read from `cache` or made there (a few minutes
    /// on two threads; `progress` is told the fraction done).
    pub fn slice(
        &self,
        cache: &Path,
        threads: usize,
        mut progress: impl FnMut(f64) + Send,
    ) -> Result<ScalingSlice, String> {
        // A missing or damaged cache is made again.
        if let Ok(slice) = self.slice_prepared(cache) {
            return Ok(slice);
        }
        let (name, beads_file, angle_file) = slice_files(cache);
        std::fs::create_dir_all(cache).map_err(|e| format!("{}: {e}", cache.display()))?;
        let stl = cache.join(format!("{name}.stl"));
        self.write_shell(1, 0.0, &stl)?;
        // Poured at random inside the lifters' circle, clear of the caps.
        let r = self.bead_radius;
        let fill = format!(
            "count = {SLICE_BEADS}\nregion = {{ kind = \"cylinder\", centre = [0, 0, 0], axis = [0, 0, 1], radius = {}, length = {} }}",
            0.5 * self.diameter - self.lifter - 1.5 * r,
            self.slice_length - 3.0 * r
        );
        let text = self.case_text(1, &format!("{name}.stl"), SLICE_SETTLE, &fill);
        let scene = tumble::api::load_str(&text, &cache.join(format!("{name}.toml")))
            .map_err(|e| e.to_string())?;
        let mut sim = scene.simulation().map_err(|e| e.to_string())?;
        sim.set_threads(threads).map_err(|e| e.to_string())?;
        let steps = ((SLICE_SETTLE + SLICE_TURN) / scene.dt).round() as u64;
        sim.with_threads(|sim| {
            for k in 0..steps {
                sim.step();
                if k % 1000 == 0 {
                    progress(k as f64 / steps as f64);
                }
            }
        });
        sim.check_health().map_err(|e| e.to_string())?;
        let angle = sim.drive().map_or(0.0, |d| d.angle(sim.time()));
        tumble::api::output::csv::write_particles(&beads_file, sim.particles(), &[])
            .map_err(|e| format!("{}: {e}", beads_file.display()))?;
        std::fs::write(&angle_file, format!("{angle}\n"))
            .map_err(|e| format!("{}: {e}", angle_file.display()))?;
        // Read back, so that a fresh slice and a cached one are the same numbers.
        self.slice_prepared(cache)
    }

    /// The drum of `n` beads (a multiple of the slice's count): `n / SLICE_BEADS` copies of
    /// `slice` side by side along the axis, the shell turned to where the slice left it and
    /// turning on at the same speed. The shell is written to `dir`. The beads keep their
    /// velocities; the tangential springs of their contacts start from zero.
    pub fn scene(&self, n: usize, slice: &ScalingSlice, dir: &Path) -> Result<Scene, String> {
        let slices = whole_slices(n, slice.beads.len())?;
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        let stl_name = format!("scaling-drum-{slices}.stl");
        self.write_shell(slices, slice.angle, &dir.join(&stl_name))?;
        let text = self.case_text(slices, &stl_name, 0.0, "positions = [[0, 0, 0]]");
        let mut scene =
            tumble::api::load_str(&text, &dir.join("scaling.toml")).map_err(|e| e.to_string())?;
        let material = scene.particles[0].material;
        scene.particles = (0..slices)
            .flat_map(|k| {
                let shift = (k as f64 - 0.5 * (slices - 1) as f64) * self.slice_length;
                slice.beads.iter().map(move |b| ParticleInit {
                    position: b.position + Vec3::new(0.0, 0.0, shift),
                    material,
                    tag: k as u32,
                    ..*b
                })
            })
            .collect();
        // The drum turns on from the slice's angle: its time starts at zero, so the mesh
        // carries the angle and the caps are symmetric.
        Ok(scene)
    }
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A slice of three beads, resting against the back cap, the shell and the front cap.
    fn toy_slice(drum: &ScalingDrum) -> ScalingSlice {
        let (r, l) = (drum.bead_radius, drum.slice_length);
        let bead = |x: f64, y: f64, z: f64| ParticleInit {
            position: Vec3::new(x, y, z),
            velocity: Vec3::new(0.1, 0.0, 0.0),
            angular_velocity: Vec3::ZERO,
            radius: r,
            material: 0,
            tag: 0,
        };
        ScalingSlice {
            beads: vec![
                bead(0.0, -0.05, -0.5 * l + r),
                bead(0.0, -0.5 * drum.diameter + r, 0.0),
                bead(0.01, -0.05, 0.5 * l - r),
            ],
            angle: 0.3,
        }
    }

    #[test]
    fn the_drum_is_the_slice_repeated_along_its_axis() {
        let drum = ScalingDrum::default();
        let slice = toy_slice(&drum);
        let dir = std::env::temp_dir().join(format!("tumble-scaling-{}", std::process::id()));
        let scene = drum.scene(9, &slice, &dir).expect("three slices");
        assert_eq!(scene.particles.len(), 9);
        for (k, copy) in scene.particles.chunks(3).enumerate() {
            let shift = (k as f64 - 1.0) * drum.slice_length;
            for (b, s) in copy.iter().zip(&slice.beads) {
                assert_eq!(b.tag, k as u32);
                assert_eq!(b.velocity, s.velocity);
                assert!((b.position - s.position - Vec3::new(0.0, 0.0, shift)).length() < 1e-15);
            }
        }
        // The copies meet where the slices' caps were: the front bead of one copy and the
        // back bead of the next are one diameter apart, not overlapping.
        let gap = scene.particles[3].position.z - scene.particles[2].position.z;
        assert!((gap - 2.0 * drum.bead_radius).abs() < 1e-12, "{gap}");
        // The caps bound the whole length.
        let length = 3.0 * drum.slice_length;
        let zs: Vec<f64> = scene.particles.iter().map(|b| b.position.z).collect();
        let lo = zs.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = zs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        assert!((lo + 0.5 * length - drum.bead_radius).abs() < 1e-12);
        assert!((hi - 0.5 * length + drum.bead_radius).abs() < 1e-12);
        // The shell is turned to the slice's angle: the trailing foot of lifter 0, at
        // (sqrt(R^2 - w^2/4), -w/2) unturned, is there turned by 0.3 rad and not unturned.
        let tumble::api::wall::Shape::Mesh(shell) = &scene.walls[0].shape else {
            panic!("the shell is a mesh")
        };
        let (r, w) = (0.5 * drum.diameter, drum.lifter);
        let foot = Vec3::new((r * r - 0.25 * w * w).sqrt(), -0.5 * w, 0.5 * length);
        let has = |p: Vec3| shell.vertices().iter().any(|v| (*v - p).length() < 1e-6);
        assert!(has(tumble::Quat::from_rotation_z(0.3) * foot));
        assert!(!has(foot));
        let err = drum.scene(10, &slice, &dir).expect_err("not whole slices");
        assert!(err.contains("not a multiple of 3"), "{err}");
        assert!(err.contains("give multiples of 3"), "{err}");
        let _ = std::fs::remove_dir_all(&dir);
    }
}

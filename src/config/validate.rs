//! From a parsed [`CaseFile`] to a [`Scene`]: every value and cross-reference checked.

use super::problems::{Materials, Problems};
use super::regions::fill_region;
use super::schema::*;
use super::{CaseError, CaseProblem, KeySeg};
use crate::Vec3;
use crate::contact::axes::Elastic;
use crate::contact::part::{self, Axis, ErrorKey, Given, Values};
use crate::contact::select::{self, BuiltLaws, ModelSpec, PairUse, PartNames, build_laws};
use crate::insert::{self, Fill, FillMethod, TagRule};
use crate::kinematics::{Motion, Rotation};
use crate::material::{
    Material, PairTable, effective_mass, effective_radius, rayleigh_time, sphere_inertia,
    sphere_mass,
};
use crate::neighbor::{NeighborList, NeighborSettings};
use crate::output::cadence::Cadence;
use crate::particles::ParticleInit;
use crate::scene::{PartTime, Scene, TimeStepReport};
use crate::sim::Domain;
use crate::wall::{CylinderShell, Disc, MeshShape, Plane, Shape, Wall, WallHit, WallScratch, stl};
use std::collections::HashMap;
use std::path::Path;

/// SPEC section 6: `dt` may be at most this fraction of the Rayleigh time.
pub const MAX_DT_FRACTION_OF_RAYLEIGH: f64 = 0.3;
/// SPEC section 6: an elastic contact at the impact speed must last at least this many steps.
pub const MIN_STEPS_PER_CONTACT: f64 = 20.0;
/// `dt` may be at most this fraction of the shortest critical step the parts declare
/// ([`crate::contact::StepLimits`]): the Rayleigh criterion's fraction, which also keeps a
/// particle stable under up to 11 such springs acting along one line (the frequency grows as
/// the square root of the summed stiffness, `1/sqrt(11) = 0.30`), more than a packing of
/// spheres can put there.
pub const MAX_DT_FRACTION_OF_CRITICAL: f64 = 0.3;
/// Largest distance a particle at the impact speed may move in one step, as a fraction of the
/// smallest radius (tunnelling through thin walls).
pub const MAX_TRAVEL_PER_STEP: f64 = 0.1;

/// The most steps a run may have: 1e12 steps is years of CPU time for one particle.
const MAX_STEPS: f64 = 1e12;

/// Builds and validates the scene of a parsed case file. `text` is the file's text (for line
/// numbers), `file` its path (for messages and relative paths). The stages run in order; a
/// stage that later ones build on stops the validation with every problem found so far.
pub fn build_scene(case: &CaseFile, text: &str, file: &Path) -> Result<Scene, CaseError> {
    let mut pr = Problems::new(text);
    let fail = |list: Vec<CaseProblem>| CaseError {
        file: file.to_path_buf(),
        problems: list,
    };
    let sim = &case.simulation;
    let (gravity, max_overlap_ratio) = simulation_values(&mut pr, sim);
    let materials = Materials::check(&mut pr, case);
    let parts = model_parts(&mut pr, &case.model);
    let model_keys = parts.map(|p| model_values(&mut pr, &case.model, &p));
    let wear = super::liner::wear_parts(&mut pr, &case.model);
    let pairs = pair_entries(&mut pr, case, &materials, parts.as_ref(), &wear);
    let (walls, wall_index, mut warnings) = build_walls(&mut pr, case, file, &materials);
    let (particles, group_of) =
        build_particles(&mut pr, case, file, &materials, &walls, &wall_index);
    let flow = super::flow::build_flow(
        &mut pr,
        &super::flow::FlowContext {
            case,
            materials: &materials,
            walls: &walls,
            wall_index: &wall_index,
        },
    );
    if !pr.list.is_empty() {
        return Err(fail(pr.list));
    }
    // The spheres the factories will make count for the pairs, the step and the neighbours.
    let everyone: Vec<ParticleInit> = particles
        .iter()
        .copied()
        .chain(super::flow::stand_ins(&flow))
        .collect();
    let meeting = pair_uses(&mut pr, &materials.list, &pairs, &everyone, &walls);
    if !pr.list.is_empty() {
        return Err(fail(pr.list));
    }
    let (impact_velocity, estimated) = match sim.impact_velocity {
        Some(v) => (v, false),
        None => (estimate_impact_velocity(gravity, &everyone, &walls), true),
    };
    let (Some(parts), Some(keys)) = (parts, model_keys) else {
        return Err(fail(pr.list));
    };
    let spec = ModelSpec {
        parts,
        clip_tensile: case.model.clip_tensile,
        keys,
        impact_velocity,
    };
    let Some(laws) = force_laws(&mut pr, sim, &spec, &materials.list, &meeting.uses) else {
        return Err(fail(pr.list));
    };
    let time_step = time_step(
        &mut pr,
        sim,
        &laws,
        &materials.list,
        &meeting,
        (impact_velocity, estimated),
    );
    integrator_warnings(sim, &laws, &materials.list, impact_velocity, &mut warnings);
    if !sim.allow_initial_overlap {
        initial_overlaps(&mut pr, &particles, &group_of, &walls);
    }
    let domain = domain(&mut pr, sim, &walls, &particles, &group_of);
    inlets_in_domain(&mut pr, &flow, domain.as_ref());
    mesh_placement(&mut pr, case, &walls, &particles);
    let (shell_walls, end_wall) = output_roles(&mut pr, case, &walls, &wall_index);
    let checkpoint = checkpoint_cadence(&mut pr, case.output.checkpoint_every.as_ref());
    if case.output.contact_network_every > 0 && sim.vtk_every == 0 {
        pr.fix(
            k!["output", "contact_network_every"],
            "the contact network is written with the particle snapshots, and there are none",
            "set [simulation] vtk_every (steps between snapshots) too",
        );
    }
    let liner = super::liner::build_liner(&mut pr, case, &walls, &wall_index);
    let wear = super::liner::build_wear(&mut pr, &wear, liner.as_ref(), &walls, &meeting.uses);
    let campaign =
        super::liner::build_campaign(&mut pr, case, wear.is_some(), liner.as_ref(), &walls);
    let neighbor = neighbor_settings(&mut pr, case, &meeting.radius_min, impact_velocity);
    if !pr.list.is_empty() {
        return Err(fail(pr.list));
    }
    Ok(Scene {
        liner,
        plugins: Vec::new(),
        wear,
        campaign,
        source: file.to_path_buf(),
        source_text: text.to_string(),
        dt: sim.dt,
        duration: sim.duration,
        integrator: sim.integrator,
        gravity,
        output_every: sim.output_every,
        vtk_every: sim.vtk_every,
        checkpoint,
        contact_network_every: case.output.contact_network_every,
        seed: sim.seed,
        model: spec,
        materials: materials.list,
        pair_uses: meeting.uses,
        laws,
        particles,
        walls,
        neighbor,
        domain,
        max_overlap_ratio,
        end_wall,
        shell_walls,
        time_step,
        warnings,
        notes: pr.notes,
        flow,
    })
}

/// Every factory's region lies inside the domain (a sphere inserted outside would stop the
/// run).
fn inlets_in_domain(pr: &mut Problems, flow: &crate::flow::Flow, domain: Option<&Domain>) {
    let Some(d) = domain else { return };
    for (i, f) in flow.factories.iter().enumerate() {
        let (lo, hi) = f.region.bounds();
        if !(d.contains(lo) && d.contains(hi)) {
            pr.fix(
                k!["factory", i, "region"],
                format!(
                    "the region reaches {:?} .. {:?}, outside the domain {:?} .. {:?}",
                    lo.to_array(),
                    hi.to_array(),
                    d.min.to_array(),
                    d.max.to_array()
                ),
                "move the inlet inside the walls, or widen [simulation] domain",
            );
        }
    }
}

/// `[simulation]`: the step, the duration, the output interval, gravity, the impact speed and
/// the overlap limit. Returns gravity and the overlap limit.
fn simulation_values(pr: &mut Problems, sim: &SimulationSection) -> (Vec3, f64) {
    pr.positive(k!["simulation", "dt"], sim.dt, "dt");
    pr.positive(k!["simulation", "duration"], sim.duration, "duration");
    let steps = sim.duration / sim.dt;
    if sim.dt > 0.0 && sim.duration > 0.0 && (steps.is_nan() || steps > MAX_STEPS) {
        pr.fix(
            k!["simulation", "dt"],
            format!(
                "duration / dt = {steps:.3e} steps, more than any run can take ({MAX_STEPS:.0e})"
            ),
            "raise dt to the stable limit `tumble check` reports, or shorten duration",
        );
    }
    if sim.output_every == 0 {
        pr.fix(
            k!["simulation", "output_every"],
            "output_every must be at least 1 step",
            "set output_every = 1000 (steps between timeseries rows)",
        );
    }
    let gravity = Vec3::from_array(sim.gravity);
    if !gravity.is_finite() {
        pr.fix(
            k!["simulation", "gravity"],
            "gravity must be finite",
            "gravity = [0, -9.81, 0]",
        );
    }
    if let Some(v) = sim.impact_velocity {
        pr.positive(k!["simulation", "impact_velocity"], v, "impact_velocity");
    }
    let max_overlap_ratio = sim.max_overlap_ratio.unwrap_or(0.3);
    if !(max_overlap_ratio > 0.0 && max_overlap_ratio <= 1.0) {
        pr.fix(
            k!["simulation", "max_overlap_ratio"],
            format!("max_overlap_ratio must be in (0, 1], got {max_overlap_ratio}"),
            "leave it out (default 0.3)",
        );
    }

    (gravity, max_overlap_ratio)
}

/// `[[pair]]`: each pair's entry index and the selected parts' keys, by material pair.
fn pair_entries(
    pr: &mut Problems,
    case: &CaseFile,
    materials: &Materials,
    parts: Option<&PartNames>,
    wear: &[usize],
) -> PairTable<Option<(usize, Values)>> {
    let n_mat = materials.list.len();
    let mut pairs: PairTable<Option<(usize, Values)>> = PairTable::new(n_mat, None);
    for (i, p) in case.pairs.iter().enumerate() {
        let a = materials.lookup(pr, k!["pair", i, "materials"], &p.materials[0]);
        let b = materials.lookup(pr, k!["pair", i, "materials"], &p.materials[1]);
        let values = parts.map(|parts| pair_values(pr, i, &p.keys, parts, wear));
        if let (Some(a), Some(b)) = (a, b) {
            if pairs.get(a as usize, b as usize).is_some() {
                pr.fix(
                    k!["pair", i, "materials"],
                    format!("pair {:?} is defined twice", p.materials),
                    "keep one [[pair]] per pair of materials",
                );
            }
            pairs.set(
                a as usize,
                b as usize,
                Some((i, values.unwrap_or_default())),
            );
        }
    }

    pairs
}

/// `[[wall]]`: shapes, materials and motions, with the wall index by name and the warnings
/// the shapes raise.
fn build_walls<'a>(
    pr: &mut Problems,
    case: &'a CaseFile,
    file: &Path,
    materials: &Materials,
) -> (Vec<Wall>, HashMap<&'a str, usize>, Vec<String>) {
    let mut warnings = Vec::new();
    let mut walls = Vec::new();
    let mut wall_index: HashMap<&str, usize> = HashMap::new();
    for (i, w) in case.walls.iter().enumerate() {
        if wall_index.insert(w.name.as_str(), i).is_some() {
            pr.fix(
                k!["wall", i, "name"],
                format!("wall name \"{}\" is used twice", w.name),
                "give each [[wall]] its own name",
            );
        }
        let material = materials.lookup(pr, k!["wall", i, "material"], &w.material);
        if let (Some(shape), Some(material)) = (wall_shape(pr, i, w, file, &mut warnings), material)
        {
            let motion = wall_motion(pr, i, w, &shape);
            walls.push(Wall::new(w.name.clone(), shape, material, motion));
        }
    }
    for w in walls.iter_mut() {
        w.set_time(0.0);
    }

    (walls, wall_index, warnings)
}

/// `[[particles]]`: every group's spheres, with the group each came from.
fn build_particles(
    pr: &mut Problems,
    case: &CaseFile,
    file: &Path,
    materials: &Materials,
    walls: &[Wall],
    wall_index: &HashMap<&str, usize>,
) -> (Vec<ParticleInit>, Vec<usize>) {
    let sim = &case.simulation;
    let mut particles: Vec<ParticleInit> = Vec::new();
    let mut group_of: Vec<usize> = Vec::new();
    for (g, group) in case.particles.iter().enumerate() {
        let key = || k!["particles", g, "material"];
        let material = match &group.material {
            Some(name) => {
                let Some(material) = materials.lookup(pr, key(), name) else {
                    continue;
                };
                if let Some((problem, fix)) =
                    unfit_for_particles(&materials.list[material as usize])
                {
                    pr.fix(key(), problem, fix);
                }
                Some(material)
            }
            // Each row of the file names its material.
            None if group.file.is_some() => None,
            None => {
                pr.fix(
                    key(),
                    "missing `material`",
                    "name the [[material]] the spheres are made of",
                );
                continue;
            }
        };
        let added = particle_group(
            pr, g, group, material, materials, sim.seed, &particles, walls, wall_index, case, file,
        );
        group_of.extend(std::iter::repeat_n(g, added.len()));
        particles.extend(added);
    }
    (particles, group_of)
}

/// Why spheres cannot be made of `m` (the problem and its fix), if they cannot.
fn unfit_for_particles(m: &Material) -> Option<(String, &'static str)> {
    if m.youngs_modulus.is_none() {
        Some((
            format!(
                "particles cannot be made of the rigid material \"{}\"",
                m.name
            ),
            "give the material a youngs_modulus",
        ))
    } else if m.density.is_none() {
        Some((
            format!("material \"{}\" has no density", m.name),
            "add density (kg/m^3) to its [[material]]",
        ))
    } else {
        None
    }
}

/// The material pairs that can meet (particle-particle and particle-wall), each with its
/// nominal and smallest sizes and the counts and smallest radii of the particle materials.
struct Meeting {
    uses: PairTable<Option<PairUse>>,
    /// Each pair at the smallest radii.
    min_sizes: Vec<SmallestPair>,
    count_of: Vec<usize>,
    radius_min: Vec<f64>,
}

/// A pair that can meet, at its materials' smallest radii.
struct SmallestPair {
    materials: (usize, usize),
    r_eff: f64,
    m_eff: f64,
    /// Ai et al.'s rolling inertia ([`crate::contact::axes::Impact::inertia`]).
    inertia: f64,
}

/// The moment of a sphere about a point of its surface, `I + m R^2`.
fn inertia_about_contact(r: f64, m: f64) -> f64 {
    sphere_inertia(m, r) + m * r * r
}

/// Two moments about the contact acting in series, `1/(1/a + 1/b)`.
fn in_series(a: f64, b: f64) -> f64 {
    a * b / (a + b)
}

/// Which pairs meet, and are they all defined?
fn pair_uses(
    pr: &mut Problems,
    materials: &[Material],
    pairs: &PairTable<Option<(usize, Values)>>,
    particles: &[ParticleInit],
    walls: &[Wall],
) -> Meeting {
    let n_mat = materials.len();
    let mut count_of = vec![0usize; n_mat];
    let mut radius_sum = vec![0.0; n_mat];
    let mut radius_min = vec![f64::INFINITY; n_mat];
    for p in particles {
        count_of[p.material as usize] += 1;
        radius_sum[p.material as usize] += p.radius;
        radius_min[p.material as usize] = radius_min[p.material as usize].min(p.radius);
    }
    let mut wall_materials: Vec<usize> = walls.iter().map(|w| w.material as usize).collect();
    wall_materials.sort_unstable();
    wall_materials.dedup();
    let mut uses: PairTable<Option<PairUse>> = PairTable::new(n_mat, None);
    let mut min_sizes: Vec<SmallestPair> = Vec::new();
    let nominal = |a: usize| -> (f64, f64) {
        let r = radius_sum[a] / count_of[a] as f64;
        (r, sphere_mass(materials[a].density.unwrap_or(f64::NAN), r))
    };
    let smallest = |a: usize| -> (f64, f64) {
        let r = radius_min[a];
        (r, sphere_mass(materials[a].density.unwrap_or(f64::NAN), r))
    };
    let missing = |pr: &mut Problems, a: usize, b: usize, what: &str| {
        pr.fix(
            k!["pair"],
            format!(
                "no [[pair]] for materials \"{}\" and \"{}\", which meet ({what})",
                materials[a].name, materials[b].name
            ),
            format!(
                "add [[pair]] materials = [\"{}\", \"{}\"] with friction and restitution",
                materials[a].name, materials[b].name
            ),
        );
    };
    for a in 0..n_mat {
        for b in a..n_mat {
            let meet = if a == b {
                count_of[a] >= 2
            } else {
                count_of[a] > 0 && count_of[b] > 0
            };
            if !meet {
                continue;
            }
            let Some((entry, keys)) = pairs.get(a, b).clone() else {
                missing(pr, a, b, "particle-particle");
                continue;
            };
            let ((ra, ma), (rb, mb)) = (nominal(a), nominal(b));
            uses.set(
                a,
                b,
                Some(PairUse {
                    keys,
                    r_eff: effective_radius(ra, rb),
                    m_eff: effective_mass(ma, mb),
                    inertia: in_series(
                        inertia_about_contact(ra, ma),
                        inertia_about_contact(rb, mb),
                    ),
                    entry,
                }),
            );
            let ((ra, ma), (rb, mb)) = (smallest(a), smallest(b));
            min_sizes.push(SmallestPair {
                materials: (a, b),
                r_eff: effective_radius(ra, rb),
                m_eff: effective_mass(ma, mb),
                inertia: in_series(inertia_about_contact(ra, ma), inertia_about_contact(rb, mb)),
            });
        }
    }
    for a in (0..n_mat).filter(|&a| count_of[a] > 0) {
        for &w in &wall_materials {
            // A pair already in use (an earlier wall, or particles of the wall's own material)
            // keeps its entry: one law per material pair.
            if uses.get(a, w).is_some() {
                continue;
            }
            let Some((entry, keys)) = pairs.get(a, w).clone() else {
                missing(pr, a, w, "particle-wall");
                continue;
            };
            let (ra, ma) = nominal(a);
            uses.set(
                a,
                w,
                Some(PairUse {
                    keys,
                    r_eff: ra,
                    m_eff: ma,
                    inertia: inertia_about_contact(ra, ma),
                    entry,
                }),
            );
            let (ra, ma) = smallest(a);
            min_sizes.push(SmallestPair {
                materials: (a, w),
                r_eff: ra,
                m_eff: ma,
                inertia: inertia_about_contact(ra, ma),
            });
        }
    }
    Meeting {
        uses,
        min_sizes,
        count_of,
        radius_min,
    }
}

/// The contact laws of every pair that can meet, built once; a part's error names its key.
fn force_laws(
    pr: &mut Problems,
    sim: &SimulationSection,
    spec: &ModelSpec,
    materials: &[Material],
    uses: &PairTable<Option<PairUse>>,
) -> Option<BuiltLaws> {
    match build_laws(spec, materials, uses, Some((sim.integrator, sim.dt))) {
        Ok(laws) => Some(laws),
        Err(e) => {
            let key = match (&e.error.key, e.entry) {
                (ErrorKey::Model(key), _) => k!["model", *key],
                (ErrorKey::Pair(key), Some(i)) => k!["pair", i, *key],
                (ErrorKey::Pair(_), None) => k!["pair"],
            };
            pr.add(key, e.to_string(), e.error.fix.clone());
            None
        }
    }
}

/// The time-step limits of SPEC section 6 (Rayleigh time, contact time) and the tunnelling
/// limit, checked against `dt` unless `allow_large_dt`.
fn time_step(
    pr: &mut Problems,
    sim: &SimulationSection,
    laws: &BuiltLaws,
    materials: &[Material],
    meeting: &Meeting,
    (impact_velocity, estimated): (f64, bool),
) -> TimeStepReport {
    let (rayleigh, contact_time, critical) = time_scales(laws, materials, meeting, impact_velocity);
    let limit = (contact_time / MIN_STEPS_PER_CONTACT)
        .min(rayleigh.map_or(f64::INFINITY, |t| MAX_DT_FRACTION_OF_RAYLEIGH * t))
        .min(critical.map_or(f64::INFINITY, |c| MAX_DT_FRACTION_OF_CRITICAL * c.time));
    if sim.dt > limit && !sim.allow_large_dt {
        let rayleigh_text = rayleigh.map_or("not used (linear spring)".to_string(), |t| {
            format!("{t:.4e} s")
        });
        let part_text = critical.map_or(String::new(), |c| {
            format!(
                ", shortest critical step of a part h_c = {:.4e} s ({}; limit {MAX_DT_FRACTION_OF_CRITICAL} h_c)",
                c.time,
                c.describe(materials),
            )
        });
        pr.fix(
            k!["simulation", "dt"],
            format!(
                "dt = {:.4e} s is above the stable limit {limit:.4e} s: Rayleigh time t_R = {rayleigh_text} \
                 (limit {MAX_DT_FRACTION_OF_RAYLEIGH} t_R), shortest elastic contact time t_c = {contact_time:.4e} s at an impact speed of \
                 {impact_velocity:.3} m/s{} (limit t_c/{MIN_STEPS_PER_CONTACT}){part_text}",
                sim.dt,
                if estimated { " (estimated; set [simulation] impact_velocity)" } else { "" }
            ),
            format!("set dt <= {limit:.3e}, lower youngs_modulus, or set allow_large_dt = true if you know better"),
        );
    }
    let radius_min = &meeting.radius_min;
    // Tunnelling: a particle must not move a good part of its radius in one step, or it can
    // pass through a thin wall (a mesh sheet) between two force evaluations.
    let r_smallest = radius_min.iter().copied().fold(f64::INFINITY, f64::min);
    let travel = impact_velocity * sim.dt;
    if travel > MAX_TRAVEL_PER_STEP * r_smallest && !sim.allow_large_dt {
        pr.fix(
            k!["simulation", "dt"],
            format!(
                "at {impact_velocity:.3} m/s a particle moves {travel:.3e} m per step, {} radii of the smallest \
                 sphere ({r_smallest:.3e} m; limit {:.0}% of a radius): it could pass through a thin wall without \
                 touching it",
                match travel / r_smallest {
                    x if x < 1e4 => format!("{x:.3}"),
                    x => format!("{x:.3e}"),
                },
                100.0 * MAX_TRAVEL_PER_STEP
            ),
            format!(
                "set dt <= {:.3e}, or allow_large_dt = true if no wall is thin",
                MAX_TRAVEL_PER_STEP * r_smallest / impact_velocity
            ),
        );
    }

    TimeStepReport {
        rayleigh,
        contact_time,
        critical,
        limit,
        impact_velocity,
        impact_velocity_estimated: estimated,
    }
}

/// The integrator's own restitution error (e.g. forward Euler adding energy), as warnings.
fn integrator_warnings(
    sim: &SimulationSection,
    laws: &BuiltLaws,
    materials: &[Material],
    impact_velocity: f64,
    warnings: &mut Vec<String>,
) {
    for summary in &laws.summaries {
        let Some(e_dt) = summary.restitution_at_dt else {
            continue;
        };
        let e = summary.realised_restitution;
        let (a, b) = summary.materials;
        let pair = format!("{} - {}", materials[a].name, materials[b].name);
        if (e_dt - e).abs() > 0.01 * e {
            // Suggest velocity Verlet only to a case that does not already use it.
            let or_verlet = if sim.integrator == crate::integrate::Integrator::VelocityVerlet {
                ""
            } else {
                " or integrator = \"velocity_verlet\""
            };
            warnings.push(format!(
                "pair {pair}: an isolated impact at {impact_velocity:.3} m/s rebounds with e = {e_dt:.4} when integrated \
                 with {:?} at dt = {:.3e} s, against e = {e:.4} for the exact contact law{}. \
                 Fix: a smaller dt (the contact lasts {:.1} steps){or_verlet}",
                sim.integrator,
                sim.dt,
                if e_dt > 1.0 { ": every collision gains energy" } else { "" },
                summary.steps.contact_time / sim.dt
            ));
        }
    }
}

/// The domain: given, or derived from the walls; every particle must start inside it.
fn domain(
    pr: &mut Problems,
    sim: &SimulationSection,
    walls: &[Wall],
    particles: &[ParticleInit],
    group_of: &[usize],
) -> Option<Domain> {
    let domain = match &sim.domain {
        Some(d) => {
            let (min, max) = (Vec3::from_array(d.min), Vec3::from_array(d.max));
            if !(min.cmplt(max).all() && min.is_finite() && max.is_finite()) {
                pr.fix(
                    k!["simulation", "domain"],
                    "domain min must be below max on every axis",
                    "domain = { min = [x0, y0, z0], max = [x1, y1, z1] }",
                );
            }
            Some(Domain { min, max })
        }
        None => derived_domain(
            walls,
            particles.iter().map(|p| p.radius).fold(0.0, f64::max),
        ),
    };
    if let Some(d) = &domain
        && let Some((i, p)) = particles
            .iter()
            .enumerate()
            .find(|(_, p)| !d.contains(p.position))
    {
        pr.fix(
            k!["particles", group_of[i]],
            format!(
                "a sphere starts at {:?}, outside the domain {:?} .. {:?}",
                p.position.to_array(),
                d.min.to_array(),
                d.max.to_array()
            ),
            "move it inside the walls, or widen [simulation] domain",
        );
    }

    domain
}

/// Meshes against the particles: a unit mix-up or a misplaced mesh.
fn mesh_placement(pr: &mut Problems, case: &CaseFile, walls: &[Wall], particles: &[ParticleInit]) {
    if !particles.is_empty() {
        let r_max = particles.iter().map(|p| p.radius).fold(0.0, f64::max);
        let (mut lo, mut hi) = (Vec3::splat(f64::INFINITY), Vec3::splat(f64::NEG_INFINITY));
        for p in particles {
            lo = lo.min(p.position - Vec3::splat(p.radius));
            hi = hi.max(p.position + Vec3::splat(p.radius));
        }
        for (i, w) in walls.iter().enumerate() {
            let Shape::Mesh(m) = &w.shape else { continue };
            if case.walls[i].allow_unusual_scale {
                continue;
            }
            let across = m.info().size() / (2.0 * r_max);
            if across > 1e4 {
                pr.fix(
                    k!["wall", i, "scale"],
                    format!("the mesh is {across:.3e} particle diameters across ({:.4e} m): a unit mix-up?", m.info().size()),
                    "if the STL is in millimetres set scale = 0.001 (or allow_unusual_scale = true if it is right)",
                );
            } else if across < 0.5 {
                pr.fix(
                    k!["wall", i, "scale"],
                    format!("the mesh is {across:.3e} particle diameters across ({:.4e} m): a unit mix-up?", m.info().size()),
                    "if the STL is in metres but scaled, check scale (or allow_unusual_scale = true if it is right)",
                );
            } else if let Some((a, b)) = w.swept_bounds() {
                let gap = (a - hi).max(lo - b).max(Vec3::ZERO).length();
                if gap > m.info().size() + (hi - lo).length() {
                    pr.fix(
                        k!["wall", i, "translate"],
                        format!("the mesh lies {gap:.4e} m away from every particle (mesh {:?} .. {:?})", a.to_array(), b.to_array()),
                        "check translate, rotate and scale (or allow_unusual_scale = true if it is right)",
                    );
                }
            }
        }
    }
}

/// `[output] checkpoint_every`: steps, a wall-clock interval, `"auto"` or 0 (absent: auto).
fn checkpoint_cadence(pr: &mut Problems, given: Option<&toml::Value>) -> Cadence {
    let read = match given {
        None => Ok(Cadence::Auto),
        Some(toml::Value::Integer(n)) => u64::try_from(*n)
            .map(Cadence::steps)
            .map_err(|_| format!("{n} steps is negative")),
        Some(toml::Value::String(t)) => Cadence::parse(t),
        Some(other) => Err(format!("{} is a {}", other, other.type_str())),
    };
    read.unwrap_or_else(|why| {
        pr.fix(
            k!["output", "checkpoint_every"],
            format!("{why}: it must be a number of steps, a wall-clock interval or \"auto\""),
            "write e.g. checkpoint_every = 100000 (steps), \"10 min\" (or \"30 s\", \"1 h\"), \
             \"auto\" (the default: a tenth of the run, 10 s to 10 min apart) or 0 (none)",
        );
        Cadence::Auto
    })
}

/// The walls the drum-level observables refer to: `(shell walls, end wall)`.
fn output_roles(
    pr: &mut Problems,
    case: &CaseFile,
    walls: &[Wall],
    wall_index: &HashMap<&str, usize>,
) -> (Vec<usize>, Option<usize>) {
    let shell_walls: Vec<usize> = match &case.output.shell_walls {
        Some(names) => names
            .iter()
            .filter_map(|name| {
                let found = wall_index.get(name.as_str()).copied();
                if found.is_none() {
                    pr.fix(
                        k!["output", "shell_walls"],
                        format!("no wall is named \"{name}\""),
                        format!(
                            "use names from {:?}",
                            case.walls.iter().map(|w| &w.name).collect::<Vec<_>>()
                        ),
                    );
                }
                found
            })
            .collect(),
        None => (0..walls.len())
            .filter(|&w| matches!(walls[w].shape, Shape::Cylinder(_)))
            .collect(),
    };
    let end_wall = match &case.output.end_wall {
        Some(name) => match wall_index.get(name.as_str()) {
            Some(&w) => Some(w),
            None => {
                pr.fix(
                    k!["output", "end_wall"],
                    format!("no wall is named \"{name}\""),
                    format!(
                        "use one of {:?}",
                        case.walls.iter().map(|w| &w.name).collect::<Vec<_>>()
                    ),
                );
                None
            }
        },
        None => walls.iter().position(|w| matches!(w.shape, Shape::Disc(_))),
    };

    (shell_walls, end_wall)
}

/// `[neighbor]`: the skin (default from the impact speed) and the cell size.
fn neighbor_settings(
    pr: &mut Problems,
    case: &CaseFile,
    radius_min: &[f64],
    impact_velocity: f64,
) -> NeighborSettings {
    let sim = &case.simulation;
    let skin = case.neighbor.skin.unwrap_or_else(|| {
        let r = radius_min
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min)
            .min(1.0);
        default_skin(impact_velocity, sim.dt, r)
    });
    if !(skin >= 0.0 && skin.is_finite()) {
        pr.fix(
            k!["neighbor", "skin"],
            format!("skin must be >= 0, got {skin}"),
            "leave it out for the default (200 v dt at the impact speed, within 0.1-0.5 of the smallest radius)",
        );
    }
    if let Some(c) = case.neighbor.cell_size {
        pr.positive(k!["neighbor", "cell_size"], c, "cell_size");
    }
    NeighborSettings {
        skin,
        cell_size: case.neighbor.cell_size,
        sort_interval: case.neighbor.sort_interval,
    }
}

/// Keys each wall kind takes, for the message about a key that does not belong.
fn wall_keys(kind: WallKind) -> &'static [&'static str] {
    match kind {
        WallKind::Plane => &["point", "normal"],
        WallKind::Cylinder => &["centre", "axis", "radius", "length"],
        WallKind::Disc => &["centre", "normal", "radius", "inner_radius"],
        WallKind::Mesh => &[
            "file",
            "scale",
            "rotate",
            "translate",
            "coplanar_degrees",
            "allow_unusual_scale",
        ],
    }
}

fn wall_shape(
    pr: &mut Problems,
    i: usize,
    w: &WallEntry,
    case_file: &Path,
    warnings: &mut Vec<String>,
) -> Option<Shape> {
    let present: [(&str, bool); 13] = [
        ("point", w.point.is_some()),
        ("normal", w.normal.is_some()),
        ("centre", w.centre.is_some()),
        ("axis", w.axis.is_some()),
        ("radius", w.radius.is_some()),
        ("length", w.length.is_some()),
        ("inner_radius", w.inner_radius.is_some()),
        ("file", w.file.is_some()),
        ("scale", w.scale.is_some()),
        ("rotate", w.rotate.is_some()),
        ("translate", w.translate.is_some()),
        ("coplanar_degrees", w.coplanar_degrees.is_some()),
        ("allow_unusual_scale", w.allow_unusual_scale),
    ];
    let allowed = wall_keys(w.kind);
    let kind_name = match w.kind {
        WallKind::Plane => "plane",
        WallKind::Cylinder => "cylinder",
        WallKind::Disc => "disc",
        WallKind::Mesh => "mesh",
    };
    let mut ok = true;
    for (key, is) in present {
        if is && !allowed.contains(&key) {
            pr.fix(
                k!["wall", i, key],
                format!("`{key}` is not a key of a {kind_name} wall"),
                format!("a {kind_name} takes {allowed:?}"),
            );
            ok = false;
        }
    }
    let need = |pr: &mut Problems, v: Option<[f64; 3]>, key: &str| -> Option<[f64; 3]> {
        pr.required(
            k!["wall", i, key],
            v,
            &format!("{key} (a {kind_name} wall takes {allowed:?})"),
        )
    };
    let need_len = |pr: &mut Problems, v: Option<f64>, key: &str| -> Option<f64> {
        let v = pr.required(
            k!["wall", i, key],
            v,
            &format!("{key} (a {kind_name} wall takes {allowed:?})"),
        )?;
        pr.positive(k!["wall", i, key], v, key).then_some(v)
    };
    let shape = match w.kind {
        WallKind::Plane => {
            let point =
                need(pr, w.point, "point").and_then(|p| pr.finite_point(k!["wall", i, "point"], p));
            let normal =
                need(pr, w.normal, "normal").and_then(|n| pr.direction(k!["wall", i, "normal"], n));
            Some(Shape::Plane(Plane {
                point: point?,
                normal: normal?,
            }))
        }
        WallKind::Cylinder => {
            let centre = need(pr, w.centre, "centre")
                .and_then(|p| pr.finite_point(k!["wall", i, "centre"], p));
            let axis =
                need(pr, w.axis, "axis").and_then(|n| pr.direction(k!["wall", i, "axis"], n));
            let radius = need_len(pr, w.radius, "radius");
            let length = need_len(pr, w.length, "length");
            Some(Shape::Cylinder(CylinderShell {
                centre: centre?,
                axis: axis?,
                radius: radius?,
                half_length: 0.5 * length?,
            }))
        }
        WallKind::Disc => {
            let centre = need(pr, w.centre, "centre")
                .and_then(|p| pr.finite_point(k!["wall", i, "centre"], p));
            let normal =
                need(pr, w.normal, "normal").and_then(|n| pr.direction(k!["wall", i, "normal"], n));
            let radius = need_len(pr, w.radius, "radius");
            let inner = w.inner_radius.unwrap_or(0.0);
            if let Some(r) = radius
                && !(inner >= 0.0 && inner < r)
            {
                pr.fix(
                    k!["wall", i, "inner_radius"],
                    format!("inner_radius must lie in [0, radius), got {inner}"),
                    "leave it out for a full disc",
                );
            }
            Some(Shape::Disc(Disc {
                centre: centre?,
                normal: normal?,
                radius: radius?,
                inner_radius: inner,
            }))
        }
        WallKind::Mesh => {
            mesh_shape(pr, i, w, case_file, warnings).map(|m| Shape::Mesh(Box::new(m)))
        }
    };
    if ok { shape } else { None }
}

/// Loads, transforms and checks a mesh wall's STL.
fn mesh_shape(
    pr: &mut Problems,
    i: usize,
    w: &WallEntry,
    case_file: &Path,
    warnings: &mut Vec<String>,
) -> Option<MeshShape> {
    let name = pr.required(
        k!["wall", i, "file"],
        w.file.as_deref(),
        "file (the STL, relative to the case file)",
    )?;
    let path = case_file.parent().unwrap_or(Path::new(".")).join(name);
    let scale = w.scale.unwrap_or(1.0);
    if !pr.positive(k!["wall", i, "scale"], scale, "scale") {
        return None;
    }
    if w.coplanar_degrees.is_some() {
        pr.fix(
            k!["wall", i, "coplanar_degrees"],
            "coplanar_degrees is gone: at a concave crease a sphere's contacts with the two faces \
             now share its contact disc, at any crease angle (docs/physics.md, mesh walls)",
            "delete the key",
        );
        return None;
    }
    let rotation = match &w.rotate {
        Some(r) => {
            let axis = pr.direction(k!["wall", i, "rotate", "axis"], r.axis)?;
            if !r.degrees.is_finite() {
                pr.fix(
                    k!["wall", i, "rotate", "degrees"],
                    "degrees must be finite",
                    "degrees = 90",
                );
                return None;
            }
            crate::Quat::from_axis_angle(axis, r.degrees.to_radians())
        }
        None => crate::Quat::IDENTITY,
    };
    let translate = match w.translate {
        Some(t) => pr.finite_point(k!["wall", i, "translate"], t)?,
        None => Vec3::ZERO,
    };
    let raw = match stl::read(&path) {
        Ok(t) => t,
        Err(e) => {
            let fix = match &e {
                stl::StlError::Io { source, .. } => read_fix(source),
                _ => "export the mesh again as ASCII or binary STL",
            };
            pr.fix(k!["wall", i, "file"], e.to_string(), fix);
            return None;
        }
    };
    let placed: Vec<[Vec3; 3]> = raw
        .iter()
        .map(|t| t.map(|v| rotation * (v * scale) + translate))
        .collect();
    let mesh = match MeshShape::from_triangles(&placed) {
        Ok(m) => m,
        Err(e) => {
            pr.fix(
                k!["wall", i, "file"],
                format!("{}: {e}", path.display()),
                "check the export of the mesh",
            );
            return None;
        }
    };
    let info = mesh.info();
    let wall = &w.name;
    let file = path.display();
    if info.removed_degenerate > 0 {
        warnings.push(format!(
            "wall \"{wall}\" ({file}): {} degenerate (zero-area) triangles removed. Fix: clean the mesh in the CAD export",
            info.removed_degenerate
        ));
    }
    if info.removed_duplicate > 0 {
        warnings.push(format!(
            "wall \"{wall}\" ({file}): {} duplicate triangles removed. Fix: export each surface once",
            info.removed_duplicate
        ));
    }
    if info.non_manifold_edges > 0 {
        warnings.push(format!(
            "wall \"{wall}\" ({file}): {} non-manifold edges (shared by more than two triangles). \
             Contacts stay one per physical contact, but the surface is probably not what was meant. \
             Fix: separate overlapping surfaces into their own walls",
            info.non_manifold_edges
        ));
    }
    if info.unwelded_edges > 0 {
        warnings.push(format!(
            "wall \"{wall}\" ({file}): {} open edges lie on other open edges, their vertices a hair \
             apart but not the same, so the triangles there share no edge: a sphere on such a seam \
             gets an independent contact from each side, where a welded crease shares one contact \
             disc (docs/physics.md, mesh walls). Fix: weld the mesh's vertices in the export",
            info.unwelded_edges
        ));
    }
    if info.inconsistent_edges > 0 {
        warnings.push(format!(
            "wall \"{wall}\" ({file}): {} edges between triangles of opposite winding. Contacts do not \
             depend on winding, but the mesh's inside and outside are ambiguous. Fix: re-orient the \
             triangles consistently",
            info.inconsistent_edges
        ));
    }
    Some(mesh)
}

fn wall_motion(pr: &mut Problems, i: usize, w: &WallEntry, shape: &Shape) -> Motion {
    let Some(r) = &w.rotation else {
        return Motion::Fixed;
    };
    if !r.rpm.is_finite() {
        pr.fix(
            k!["wall", i, "rotation", "rpm"],
            "rpm must be finite",
            "rpm = 20",
        );
    }
    if !(r.start >= 0.0 && r.start.is_finite()) {
        pr.fix(
            k!["wall", i, "rotation", "start"],
            format!("start must be >= 0, got {}", r.start),
            "start = 0 starts at once",
        );
    }
    if !(r.ramp >= 0.0 && r.ramp.is_finite()) {
        pr.fix(
            k!["wall", i, "rotation", "ramp"],
            format!("ramp must be >= 0, got {}", r.ramp),
            "ramp = 0 is a step to full speed",
        );
    }
    let (point, axis) = shape.natural_axis();
    let axis = match (r.axis, shape) {
        (Some(a), _) => pr
            .direction(k!["wall", i, "rotation", "axis"], a)
            .unwrap_or(axis),
        (None, Shape::Cylinder(_)) => axis,
        (None, _) => {
            // A disc's or plane's normal says which side the particles are on, not which way
            // it turns: defaulting to it would turn a drum's two end caps in opposite senses.
            pr.fix(
                k!["wall", i, "rotation"],
                format!(
                    "a rotating {} needs rotation.axis (its normal only says which side the particles are on)",
                    shape.kind()
                ),
                "add axis = [...] to rotation, the same as the drum shell's axis",
            );
            axis
        }
    };
    let axis_point = match r.axis_point {
        Some(p) => pr
            .finite_point(k!["wall", i, "rotation", "axis_point"], p)
            .unwrap_or(point),
        None => point,
    };
    Motion::Rotating(Rotation {
        axis_point,
        axis,
        omega: r.rpm * std::f64::consts::TAU / 60.0,
        start: r.start,
        ramp: r.ramp,
    })
}

#[allow(clippy::too_many_arguments)]
fn particle_group(
    pr: &mut Problems,
    g: usize,
    group: &ParticleGroup,
    material: Option<u16>,
    materials: &Materials,
    scene_seed: u64,
    existing: &[ParticleInit],
    walls: &[Wall],
    wall_index: &HashMap<&str, usize>,
    case: &CaseFile,
    file: &Path,
) -> Vec<ParticleInit> {
    let is_fill = group.count.is_some() || group.region.is_some();
    let is_list = group.positions.is_some();
    let is_file = group.file.is_some();
    if [is_fill, is_list, is_file].iter().filter(|&&b| b).count() != 1 {
        pr.fix(
            k!["particles", g],
            "a [[particles]] group must be exactly one of: a fill (count + region), a list (positions), or a file",
            "give `count` and `region` to fill, `positions` to list spheres, or `file` to read a final.csv",
        );
        return Vec::new();
    }
    keys_of_other_kinds(pr, g, group, is_fill, is_list);
    if is_file {
        return particles_from_file(pr, g, group, material, materials, file);
    }
    // Only a file's spheres may take their materials from the file.
    let Some(material) = material else {
        return Vec::new();
    };
    if is_list {
        listed_particles(pr, g, group, material)
    } else {
        let gravity = Vec3::from_array(case.simulation.gravity);
        let place = Placement {
            scene_seed,
            up: if gravity.length() > 0.0 && gravity.is_finite() {
                -gravity.normalize()
            } else {
                Vec3::Y
            },
            existing,
            walls,
            wall_index,
            case,
        };
        filled_particles(pr, g, group, material, &place)
    }
}

/// Reports the keys of a group that belong to another kind of group (a list's `radii` in a
/// fill, a fill's `seed` in a list).
fn keys_of_other_kinds(
    pr: &mut Problems,
    g: usize,
    group: &ParticleGroup,
    is_fill: bool,
    is_list: bool,
) {
    let fill_only: [(&str, bool); 7] = [
        ("radius_range", group.radius_range.is_some()),
        ("radius_distribution", group.radius_distribution.is_some()),
        ("method", group.method.is_some()),
        ("seed", group.seed.is_some()),
        ("split", group.split.is_some()),
        ("velocity", group.velocity.is_some()),
        ("region", group.region.is_some()),
    ];
    let list_only: [(&str, bool); 4] = [
        ("radii", group.radii.is_some()),
        ("velocities", group.velocities.is_some()),
        ("angular_velocities", group.angular_velocities.is_some()),
        ("tags", group.tags.is_some()),
    ];
    if !is_fill {
        for (key, _) in fill_only.iter().filter(|(_, is)| *is) {
            pr.fix(
                k!["particles", g, *key],
                format!("`{key}` only applies to a fill (count + region)"),
                "remove it, or fill instead of listing",
            );
        }
    }
    if !is_list {
        for (key, _) in list_only.iter().filter(|(_, is)| *is) {
            pr.fix(
                k!["particles", g, *key],
                format!("`{key}` only applies to a list of positions"),
                "remove it",
            );
        }
    }
}

/// A list group: one sphere per position, with its radius, velocities and tag.
fn listed_particles(
    pr: &mut Problems,
    g: usize,
    group: &ParticleGroup,
    material: u16,
) -> Vec<ParticleInit> {
    let positions = group.positions.as_deref().unwrap_or(&[]);
    let Some(radii) = list_radii(pr, g, group, positions.len()) else {
        return Vec::new();
    };
    let tag = group.tag.unwrap_or(0);
    let mut out = Vec::new();
    for (i, pos) in positions.iter().enumerate() {
        let r = radii.get(i).copied().unwrap_or(f64::NAN);
        if !(r > 0.0 && r.is_finite()) {
            let key = if group.radii.is_some() {
                k!["particles", g, "radii", i]
            } else {
                k!["particles", g, "radius"]
            };
            pr.fix(
                key,
                format!("radius must be positive, got {r}"),
                "radii are in metres, e.g. 0.005",
            );
            continue;
        }
        let Some(position) = pr.finite_point(k!["particles", g, "positions", i], *pos) else {
            continue;
        };
        let vec_at = |v: &Option<Vec<[f64; 3]>>| {
            v.as_ref()
                .and_then(|v| v.get(i))
                .map_or(Vec3::ZERO, |a| Vec3::from_array(*a))
        };
        let velocity = vec_at(&group.velocities);
        let angular_velocity = vec_at(&group.angular_velocities);
        if !(velocity.is_finite() && angular_velocity.is_finite()) {
            pr.fix(
                k!["particles", g, "velocities", i],
                "velocities must be finite",
                "give finite numbers",
            );
            continue;
        }
        out.push(ParticleInit {
            position,
            velocity,
            angular_velocity,
            radius: r,
            material,
            tag: group
                .tags
                .as_ref()
                .and_then(|t| t.get(i))
                .copied()
                .unwrap_or(tag),
        });
    }
    out
}

/// A list's radii, one per position, after checking that every per-position array has `n`
/// entries; `None` without `radius` or `radii` (or with both).
fn list_radii(pr: &mut Problems, g: usize, group: &ParticleGroup, n: usize) -> Option<Vec<f64>> {
    if n == 0 {
        pr.fix(
            k!["particles", g, "positions"],
            "positions is empty",
            "list at least one [x, y, z]",
        );
    }
    let lengths = [
        ("radii", group.radii.as_ref().map(Vec::len)),
        ("velocities", group.velocities.as_ref().map(Vec::len)),
        (
            "angular_velocities",
            group.angular_velocities.as_ref().map(Vec::len),
        ),
        ("tags", group.tags.as_ref().map(Vec::len)),
    ];
    for (key, len) in lengths {
        if let Some(len) = len
            && len != n
        {
            pr.fix(
                k!["particles", g, key],
                format!("{key} has {len} entries but positions has {n}"),
                "give one entry per position",
            );
        }
    }
    match (&group.radii, group.radius) {
        (Some(r), None) => Some(r.clone()),
        (None, Some(r)) => Some(vec![r; n]),
        _ => {
            pr.fix(
                k!["particles", g],
                "give either `radius` (one for all) or `radii` (one per position)",
                "add radius = <m>",
            );
            None
        }
    }
}

/// What a fill places its spheres among: the scene's seed, the spheres of earlier groups, the
/// walls (by name) and the case (for regions that name them).
struct Placement<'a> {
    scene_seed: u64,
    /// Against gravity (`+y` without gravity): where a layered fill builds up to.
    up: Vec3,
    existing: &'a [ParticleInit],
    walls: &'a [Wall],
    wall_index: &'a HashMap<&'a str, usize>,
    case: &'a CaseFile,
}

/// A fill group: `count` spheres placed at random in its region.
fn filled_particles(
    pr: &mut Problems,
    g: usize,
    group: &ParticleGroup,
    material: u16,
    place: &Placement,
) -> Vec<ParticleInit> {
    let Some(count) = pr.required(
        k!["particles", g],
        group.count,
        "count (number of spheres to insert)",
    ) else {
        return Vec::new();
    };
    if count == 0 {
        pr.fix(
            k!["particles", g, "count"],
            "count must be at least 1",
            "remove the group or give count >= 1",
        );
        return Vec::new();
    }
    let radius = super::sizes::size_distribution(
        pr,
        k!["particles", g],
        group.radius,
        group.radius_range,
        group.radius_distribution.as_ref(),
    );
    let Some(region_entry) = pr.required(
        k!["particles", g],
        group.region.as_ref(),
        "region (where to insert)",
    ) else {
        return Vec::new();
    };
    let region = fill_region(
        pr,
        k!["particles", g, "region"],
        region_entry,
        (place.walls, place.wall_index, place.case),
        None,
    );
    let tag = group.tag.unwrap_or(0);
    let tags = match &group.split {
        Some(split) => tag_rule(pr, g, split, tag),
        None => TagRule::Fixed(tag),
    };
    let velocity = Vec3::from_array(group.velocity.unwrap_or([0.0; 3]));
    let (Some(radius), Some(region)) = (radius, region) else {
        return Vec::new();
    };
    let method = match group.method {
        Some(FillMethodEntry::Layers) => FillMethod::Layers { up: place.up },
        _ => FillMethod::Random,
    };
    let request = Fill {
        count,
        radius,
        method,
        region,
        material,
        tags,
        velocity,
        seed: group
            .seed
            .unwrap_or(place.scene_seed.wrapping_add(g as u64)),
    };
    match insert::fill(&request, place.existing, place.walls) {
        Ok(p) => {
            if let FillMethod::Layers { up } = method
                && let Some(phi) = insert::solid_fraction_below_top(&region, &p, up)
            {
                pr.notes.push(format!(
                    "particles[{g}]: {} spheres filled in layers, solid fraction {phi:.3} below the top of the highest (before settling)",
                    p.len()
                ));
            }
            p
        }
        Err(e) => {
            pr.add(k!["particles", g, "count"], e.to_string(), None);
            Vec::new()
        }
    }
}

/// How a fill's `split` tags its spheres (`tag` for all when the split is invalid).
fn tag_rule(pr: &mut Problems, g: usize, split: &SplitEntry, tag: u32) -> TagRule {
    let Some(normal) = pr.direction(k!["particles", g, "split", "normal"], split.normal) else {
        return TagRule::Fixed(tag);
    };
    match (split.balanced, split.point) {
        (true, None) => TagRule::Balanced {
            normal,
            tags: split.tags,
        },
        (false, Some(p)) => TagRule::Split {
            point: Vec3::from_array(p),
            normal,
            tags: split.tags,
        },
        (true, Some(_)) => {
            pr.fix(
                k!["particles", g, "split", "point"],
                "a balanced split places its own plane",
                "remove `point`, or `balanced`",
            );
            TagRule::Fixed(tag)
        }
        (false, None) => {
            pr.fix(
                k!["particles", g, "split"],
                "a split needs a `point` on its plane",
                "add point = [x, y, z], or balanced = true for equal halves",
            );
            TagRule::Fixed(tag)
        }
    }
}

/// The fix for a file named in the case that cannot be read: a path to check when nothing is
/// there, else permissions.
fn read_fix(e: &std::io::Error) -> &'static str {
    if e.kind() == std::io::ErrorKind::NotFound {
        "no file there: the path is relative to the case file's folder; check the name or give \
         an absolute path"
    } else {
        "check that the file can be read (permissions)"
    }
}

/// Reads spheres from a `final.csv` written by `tumble run`, all of `material` if given, else
/// each of the material its row names.
fn particles_from_file(
    pr: &mut Problems,
    g: usize,
    group: &ParticleGroup,
    material: Option<u16>,
    materials: &Materials,
    case_file: &Path,
) -> Vec<ParticleInit> {
    let name = group.file.as_deref().unwrap_or("");
    let path = case_file.parent().unwrap_or(Path::new(".")).join(name);
    let text = match std::fs::read_to_string(&path) {
        Ok(t) => t,
        Err(e) => {
            pr.fix(
                k!["particles", g, "file"],
                format!("cannot read {}: {e}", path.display()),
                read_fix(&e),
            );
            return Vec::new();
        }
    };
    let resolve = |name: Option<&str>| -> Result<u16, String> {
        if let Some(m) = material {
            return Ok(m);
        }
        let Some(name) = name else {
            return Err(
                "the file has no material column (an older final.csv): give the group a \
                        `material`"
                    .into(),
            );
        };
        let m = materials.index.get(name).copied().ok_or_else(|| {
            format!(
                "unknown material \"{name}\": use one of {:?}, add it as a [[material]], or \
                 give the group a `material`",
                materials.names
            )
        })?;
        match unfit_for_particles(&materials.list[m as usize]) {
            Some((problem, fix)) => Err(format!("{problem}: {fix}")),
            None => Ok(m),
        }
    };
    match crate::output::csv::read_particles(&text, resolve) {
        Ok(p) => p,
        Err((line, msg)) => {
            pr.fix(
                k!["particles", g, "file"],
                format!("{}:{line}: {msg}", path.display()),
                "the file must have the columns of final.csv",
            );
            Vec::new()
        }
    }
}

/// The largest plausible approach speed: twice the fastest initial sphere, the fastest wall
/// surface, and free fall across the scene's height (SPEC section 6).
/// Steps a particle at the impact speed takes to cross half the default skin (and so trigger a
/// rebuild): enough that rebuilds cost little, while a thinner skin keeps fewer pairs in the
/// list.
pub const DEFAULT_SKIN_STEPS: f64 = 100.0;

/// The default Verlet skin: `2 DEFAULT_SKIN_STEPS v dt`, kept between 0.1 and 0.5 of the
/// smallest radius `r`.
pub fn default_skin(impact_velocity: f64, dt: f64, r: f64) -> f64 {
    (2.0 * DEFAULT_SKIN_STEPS * impact_velocity * dt).clamp(0.1 * r, 0.5 * r)
}

fn estimate_impact_velocity(gravity: Vec3, particles: &[ParticleInit], walls: &[Wall]) -> f64 {
    let v_particles = particles
        .iter()
        .map(|p| p.velocity.length())
        .fold(0.0, f64::max)
        * 2.0;
    let mut v_walls: f64 = 0.0;
    let g = gravity.length();
    let down = if g > 0.0 { gravity / g } else { Vec3::ZERO };
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for p in particles {
        let h = p.position.dot(down);
        lo = lo.min(h - p.radius);
        hi = hi.max(h + p.radius);
    }
    for w in walls {
        if let Motion::Rotating(r) = &w.motion {
            v_walls = v_walls.max(r.omega.abs() * w.shape.reach(r.axis_point, r.axis));
        }
        if particles.is_empty() {
            continue;
        }
        let interval = match (&w.shape, w.swept_bounds()) {
            (Shape::Plane(p), _) => {
                (p.normal.dot(down).abs() > 0.99).then(|| (p.point.dot(down), p.point.dot(down)))
            }
            (_, Some((min, max))) => {
                // Projection of the box on the vertical.
                let centre = 0.5 * (min + max);
                let half = 0.5 * (max - min);
                let reach = half.x * down.x.abs() + half.y * down.y.abs() + half.z * down.z.abs();
                Some((centre.dot(down) - reach, centre.dot(down) + reach))
            }
            _ => None,
        };
        if let Some((a, b)) = interval {
            lo = lo.min(a);
            hi = hi.max(b);
        }
    }
    let height = if hi > lo { hi - lo } else { 0.0 };
    let v_fall = (2.0 * g * height).sqrt();
    v_particles.max(v_walls).max(v_fall).max(0.1)
}

/// A box around the space the walls can occupy, with a margin of a few radii, for an analytic
/// drum (a cylinder wall and no infinite plane). Whether meshes enclose the particles is not
/// guessed: with mesh walls `[simulation] domain` is given or there is none.
fn derived_domain(walls: &[Wall], r_max: f64) -> Option<Domain> {
    let drum = walls.iter().any(|w| matches!(w.shape, Shape::Cylinder(_)));
    let open = walls
        .iter()
        .any(|w| matches!(w.shape, Shape::Plane(_) | Shape::Mesh(_)));
    if !drum || open {
        return None;
    }
    let mut lo = Vec3::splat(f64::INFINITY);
    let mut hi = Vec3::splat(f64::NEG_INFINITY);
    for w in walls {
        let (a, b) = w.swept_bounds()?;
        lo = lo.min(a);
        hi = hi.max(b);
    }
    let margin = Vec3::splat(4.0 * r_max + 1e-3 * (hi - lo).max_element());
    Some(Domain {
        min: lo - margin,
        max: hi + margin,
    })
}

fn initial_overlaps(
    pr: &mut Problems,
    particles: &[ParticleInit],
    group_of: &[usize],
    walls: &[Wall],
) {
    let (mut scratch, mut hits): (WallScratch, Vec<WallHit>) = (WallScratch::default(), Vec::new());
    let mut reported = 0;
    for (i, p) in particles.iter().enumerate() {
        for w in walls {
            hits.clear();
            w.contacts(p.position, p.radius, &mut scratch, &mut hits);
            if let Some(h) = hits.first() {
                if reported < 5 {
                    pr.fix(
                        k!["particles", group_of[i]],
                        format!(
                            "a sphere at {:?} (radius {}) starts overlapping wall \"{}\" by {:.3e} m ({:.1}% of its radius)",
                            p.position.to_array(), p.radius, w.name, h.overlap, 100.0 * h.overlap / p.radius
                        ),
                        "move it clear of the wall, or set [simulation] allow_initial_overlap = true",
                    );
                }
                reported += 1;
            }
        }
    }
    let positions: Vec<Vec3> = particles.iter().map(|p| p.position).collect();
    let radii: Vec<f64> = particles.iter().map(|p| p.radius).collect();
    let mut list = NeighborList::new(NeighborSettings::with_skin(0.0));
    list.build(&positions, &radii);
    for i in 0..particles.len() {
        let (_, row) = list.row(i);
        for &j in row {
            let j = j as usize;
            if reported < 5 {
                pr.fix(
                    k!["particles", group_of[i]],
                    format!(
                        "spheres at {:?} and {:?} start overlapping",
                        positions[i].to_array(),
                        positions[j].to_array()
                    ),
                    "move them apart, or set [simulation] allow_initial_overlap = true",
                );
            }
            reported += 1;
        }
    }
    if reported > 5 {
        pr.add(
            k!["particles"],
            format!("... and {} more initial overlaps", reported - 5),
            None,
        );
    }
}

/// The case file's values of a part's keys, as validation reads them.
fn given(
    keys: &std::collections::BTreeMap<String, toml::Value>,
) -> std::collections::BTreeMap<String, Given> {
    keys.iter()
        .map(|(k, v)| {
            let g = match v {
                toml::Value::Float(x) => Given::Number(*x),
                toml::Value::Integer(i) => Given::Number(*i as f64),
                toml::Value::String(t) => Given::Text(t.clone()),
                toml::Value::Boolean(_) => Given::Other("true or false"),
                toml::Value::Array(_) => Given::Other("a list"),
                toml::Value::Table(_) => Given::Other("a table"),
                toml::Value::Datetime(_) => Given::Other("a date"),
            };
            (k.clone(), g)
        })
        .collect()
}

/// The parts `[model]` selects.
fn model_parts(pr: &mut Problems, m: &ModelSection) -> Option<PartNames> {
    match select::select_parts(
        &m.normal,
        m.normal_damping.as_deref(),
        &m.tangential,
        &m.history,
        &m.rolling,
        &m.adhesion,
    ) {
        Ok(parts) => Some(parts),
        Err((axis, message, fix)) => {
            let key = match axis {
                Axis::Damping if m.normal_damping.is_some() => "normal_damping",
                Axis::Damping => "normal",
                other => other.key(),
            };
            pr.fix(k!["model", key], message, fix);
            None
        }
    }
}

/// The `[model]` keys of the selected parts.
fn model_values(pr: &mut Problems, m: &ModelSection, parts: &PartNames) -> Values {
    let declared = parts.declared(false);
    let declared: Vec<(&part::Key, &str)> =
        declared.iter().map(|(k, l)| (*k, l.as_str())).collect();
    resolve_keys(pr, &declared, &m.keys, false, parts, |key| k!["model", key])
}

/// The `[[pair]]` keys of the selected parts for pair entry `i`.
fn pair_values(
    pr: &mut Problems,
    i: usize,
    keys: &std::collections::BTreeMap<String, toml::Value>,
    parts: &PartNames,
    wear: &[usize],
) -> Values {
    let mut declared = parts.declared(true);
    declared.extend(crate::wear::declared(wear));
    let declared: Vec<(&part::Key, &str)> =
        declared.iter().map(|(k, l)| (*k, l.as_str())).collect();
    let (values, problems) = part::resolve(&declared, &given(keys), |key| {
        select::reader_of(key, true, parts).or_else(|| crate::wear::reader_of(key, wear))
    });
    for p in problems {
        pr.fix(k!["pair", i, p.key.as_str()], p.message, p.fix);
    }
    values
}

fn resolve_keys(
    pr: &mut Problems,
    declared: &[(&part::Key, &str)],
    keys: &std::collections::BTreeMap<String, toml::Value>,
    pair: bool,
    parts: &PartNames,
    path: impl Fn(&str) -> Vec<KeySeg>,
) -> Values {
    let (values, problems) = part::resolve(declared, &given(keys), |key| {
        select::reader_of(key, pair, parts)
    });
    for p in problems {
        pr.fix(path(&p.key), p.message, p.fix);
    }
    values
}

/// The Rayleigh time (when a used pair's stiffness is the materials'), the shortest elastic
/// contact time, and the shortest critical step any part declares, over the used pairs at
/// their smallest sizes and the impact speed (SPEC section 6).
fn time_scales(
    laws: &BuiltLaws,
    materials: &[Material],
    meeting: &Meeting,
    impact_velocity: f64,
) -> (Option<f64>, f64, Option<PartTime>) {
    let hertz = meeting.min_sizes.iter().any(|p| {
        let (a, b) = p.materials;
        laws.laws.get(a, b).normal.elastic.material_stiffness()
    });
    let rayleigh = hertz.then(|| {
        (0..materials.len())
            .filter(|&a| meeting.count_of[a] > 0)
            .map(|a| rayleigh_time(meeting.radius_min[a], &materials[a]))
            .fold(f64::INFINITY, f64::min)
    });
    let mut contact_time = f64::INFINITY;
    let mut critical: Option<PartTime> = None;
    for p in &meeting.min_sizes {
        let (a, b) = p.materials;
        let limits = laws
            .laws
            .get(a, b)
            .step_limits(p.m_eff, p.r_eff, p.inertia, impact_velocity);
        contact_time = contact_time.min(limits.contact_time);
        if let Some((axis, time)) = limits.shortest()
            && critical.is_none_or(|c| time < c.time)
        {
            critical = Some(PartTime {
                axis,
                part: laws.spec.parts.get(axis),
                time,
                materials: p.materials,
            });
        }
    }
    (rayleigh, contact_time, critical)
}

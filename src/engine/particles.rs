//! Spheres in a structure-of-arrays store (SPEC section 1).

use crate::Vec3;
use crate::engine::material::{sphere_inertia, sphere_mass};

/// Initial state of one sphere, as produced by filling or an explicit list.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParticleInit {
    pub position: Vec3,
    pub velocity: Vec3,
    pub angular_velocity: Vec3,
    pub radius: f64,
    pub material: u16,
    pub tag: u32,
}

/// All spheres of a scene, one array per field.
///
/// Index `i` is the storage slot; `id[i]` is the particle's stable identity, which survives
/// reordering and removal of other particles.
#[derive(Clone, Debug, Default, serde::Serialize, serde::Deserialize)]
pub struct Particles {
    pub id: Vec<u64>,
    pub tag: Vec<u32>,
    pub material: Vec<u16>,
    pub radius: Vec<f64>,
    pub mass: Vec<f64>,
    pub inv_mass: Vec<f64>,
    pub inv_inertia: Vec<f64>,
    pub position: Vec<Vec3>,
    pub velocity: Vec<Vec3>,
    pub angular_velocity: Vec<Vec3>,
    /// Sum of the forces acting on each sphere (contacts and external loads; not gravity).
    pub force: Vec<Vec3>,
    /// Sum of the torques about each sphere's centre.
    pub torque: Vec<Vec3>,
    next_id: u64,
}

impl Particles {
    /// Number of spheres.
    pub fn len(&self) -> usize {
        self.id.len()
    }

    pub fn is_empty(&self) -> bool {
        self.id.is_empty()
    }

    /// The id the next [`Particles::push`] gives (ids are never reused).
    pub(crate) fn next_id(&self) -> u64 {
        self.next_id
    }

    /// Makes ids start at `id` (at least), for particles assembled from several ranks' parts.
    pub(crate) fn reserve_ids_below(&mut self, id: u64) {
        self.next_id = self.next_id.max(id);
    }

    /// Appends a sphere of the given density and returns its stable id.
    pub fn push(&mut self, init: &ParticleInit, density: f64) -> u64 {
        let mass = sphere_mass(density, init.radius);
        let inertia = sphere_inertia(mass, init.radius);
        let id = self.next_id;
        self.next_id += 1;
        self.id.push(id);
        self.tag.push(init.tag);
        self.material.push(init.material);
        self.radius.push(init.radius);
        self.mass.push(mass);
        self.inv_mass.push(1.0 / mass);
        self.inv_inertia.push(1.0 / inertia);
        self.position.push(init.position);
        self.velocity.push(init.velocity);
        self.angular_velocity.push(init.angular_velocity);
        self.force.push(Vec3::ZERO);
        self.torque.push(Vec3::ZERO);
        id
    }

    /// Moment of inertia of sphere `i`.
    pub fn inertia(&self, i: usize) -> f64 {
        1.0 / self.inv_inertia[i]
    }

    /// Largest radius, or zero when empty.
    pub fn max_radius(&self) -> f64 {
        self.radius.iter().copied().fold(0.0, f64::max)
    }

    /// Smallest radius, or zero when empty.
    pub fn min_radius(&self) -> f64 {
        self.radius.iter().copied().reduce(f64::min).unwrap_or(0.0)
    }

    /// Total kinetic energy, translational plus rotational.
    pub fn kinetic_energy(&self) -> f64 {
        (0..self.len())
            .map(|i| {
                0.5 * self.mass[i] * self.velocity[i].length_squared()
                    + 0.5 * self.inertia(i) * self.angular_velocity[i].length_squared()
            })
            .sum()
    }

    /// Total linear momentum.
    pub fn momentum(&self) -> Vec3 {
        (0..self.len())
            .map(|i| self.mass[i] * self.velocity[i])
            .sum()
    }

    /// Total mass.
    pub fn total_mass(&self) -> f64 {
        self.mass.iter().sum()
    }

    /// Mass-weighted centre.
    pub fn centroid(&self) -> Vec3 {
        let m = self.total_mass();
        (0..self.len())
            .map(|i| self.mass[i] * self.position[i])
            .sum::<Vec3>()
            / m
    }

    /// Zeroes forces and torques before a force evaluation.
    pub fn clear_loads(&mut self) {
        self.force.fill(Vec3::ZERO);
        self.torque.fill(Vec3::ZERO);
    }

    /// Reorders the storage: slot `k` receives the particle that was in slot `new_to_old[k]`.
    /// Ids travel with their particles; particles whose slot is not named are dropped.
    pub fn permute(&mut self, new_to_old: &[u32]) {
        fn apply<T: Copy>(v: &mut Vec<T>, new_to_old: &[u32]) {
            *v = new_to_old.iter().map(|&k| v[k as usize]).collect();
        }
        debug_assert!(new_to_old.iter().all(|&k| (k as usize) < self.len()));
        apply(&mut self.id, new_to_old);
        apply(&mut self.tag, new_to_old);
        apply(&mut self.material, new_to_old);
        apply(&mut self.radius, new_to_old);
        apply(&mut self.mass, new_to_old);
        apply(&mut self.inv_mass, new_to_old);
        apply(&mut self.inv_inertia, new_to_old);
        apply(&mut self.position, new_to_old);
        apply(&mut self.velocity, new_to_old);
        apply(&mut self.angular_velocity, new_to_old);
        apply(&mut self.force, new_to_old);
        apply(&mut self.torque, new_to_old);
    }

    /// Storage slots in ascending order of id (the order particles were created in).
    pub fn by_id(&self) -> Vec<usize> {
        let mut order: Vec<usize> = (0..self.len()).collect();
        order.sort_unstable_by_key(|&i| self.id[i]);
        order
    }
}

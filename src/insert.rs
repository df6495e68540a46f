//! Filling: random non-overlapping insertion of spheres into a region (random sequential
//! addition), reproducible from a seed.

use crate::Vec3;
use crate::material::sphere_volume;
use crate::particles::ParticleInit;
use crate::rng::Rng;
use crate::wall::{Wall, WallHit, WallScratch};
use std::collections::HashMap;

/// Where spheres are inserted. The whole sphere lies inside the region.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Region {
    Box {
        min: Vec3,
        max: Vec3,
    },
    Cylinder {
        centre: Vec3,
        /// Unit axis.
        axis: Vec3,
        radius: f64,
        half_length: f64,
    },
}

impl Region {
    /// Volume of the region.
    pub fn volume(&self) -> f64 {
        match *self {
            Region::Box { min, max } => {
                let e = max - min;
                e.x * e.y * e.z
            }
            Region::Cylinder {
                radius,
                half_length,
                ..
            } => std::f64::consts::PI * radius * radius * 2.0 * half_length,
        }
    }

    /// Whether `x` lies inside the region.
    pub fn contains(&self, x: Vec3) -> bool {
        match *self {
            Region::Box { min, max } => x.cmpge(min).all() && x.cmple(max).all(),
            Region::Cylinder {
                centre,
                axis,
                radius,
                half_length,
            } => {
                let rel = x - centre;
                let z = rel.dot(axis);
                z.abs() <= half_length && (rel - z * axis).length() <= radius
            }
        }
    }

    /// A uniformly random centre for a sphere of radius `r` fully inside, or `None` when the
    /// region is too thin for it.
    fn sample(&self, r: f64, rng: &mut Rng) -> Option<Vec3> {
        match *self {
            Region::Box { min, max } => {
                let (lo, hi) = (min + Vec3::splat(r), max - Vec3::splat(r));
                if lo.cmpgt(hi).any() {
                    return None;
                }
                Some(Vec3::new(
                    rng.range(lo.x, hi.x),
                    rng.range(lo.y, hi.y),
                    rng.range(lo.z, hi.z),
                ))
            }
            Region::Cylinder {
                centre,
                axis,
                radius,
                half_length,
            } => {
                let (rr, hl) = (radius - r, half_length - r);
                if rr <= 0.0 || hl < 0.0 {
                    return None;
                }
                let (u, v) = axis.any_orthonormal_pair();
                // Uniform in the disc: radius ~ sqrt(uniform).
                let rho = rr * rng.uniform().sqrt();
                let phi = rng.range(0.0, std::f64::consts::TAU);
                let z = rng.range(-hl, hl);
                Some(centre + axis * z + u * (rho * phi.cos()) + v * (rho * phi.sin()))
            }
        }
    }
}

/// How radii are drawn.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum RadiusSpec {
    Fixed(f64),
    /// Uniform in radius between the two values.
    Uniform(f64, f64),
}

impl RadiusSpec {
    pub fn max(&self) -> f64 {
        match *self {
            RadiusSpec::Fixed(r) => r,
            RadiusSpec::Uniform(_, b) => b,
        }
    }

    pub fn min(&self) -> f64 {
        match *self {
            RadiusSpec::Fixed(r) => r,
            RadiusSpec::Uniform(a, _) => a,
        }
    }

    /// Mean radius.
    pub fn mean(&self) -> f64 {
        0.5 * (self.min() + self.max())
    }

    fn draw(&self, rng: &mut Rng) -> f64 {
        match *self {
            RadiusSpec::Fixed(r) => r,
            RadiusSpec::Uniform(a, b) => rng.range(a, b),
        }
    }
}

/// How tags are assigned.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum TagRule {
    Fixed(u32),
    /// `tags[0]` behind the plane through `point` with unit `normal`, `tags[1]` in front.
    Split {
        point: Vec3,
        normal: Vec3,
        tags: [u32; 2],
    },
    /// As `Split`, with the plane placed so that the first half of the spheres along `normal`
    /// get `tags[0]` and the rest `tags[1]`.
    Balanced {
        normal: Vec3,
        tags: [u32; 2],
    },
}

impl TagRule {
    /// The tag of a sphere at `x` (for `Balanced`, the provisional `tags[0]`).
    pub fn tag(&self, x: Vec3) -> u32 {
        match *self {
            TagRule::Fixed(t) => t,
            TagRule::Balanced { tags, .. } => tags[0],
            TagRule::Split {
                point,
                normal,
                tags,
            } => {
                if (x - point).dot(normal) < 0.0 {
                    tags[0]
                } else {
                    tags[1]
                }
            }
        }
    }
}

/// A filling request.
#[derive(Clone, Debug, PartialEq)]
pub struct Fill {
    pub count: usize,
    pub radius: RadiusSpec,
    pub region: Region,
    pub material: u16,
    pub tags: TagRule,
    pub velocity: Vec3,
    pub seed: u64,
}

/// Why a fill failed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum FillError {
    #[error(
        "placed only {placed} of {requested} spheres after {attempts} random tries (the last 50000 all failed): the region \
         (volume {volume:.4e} m^3) would reach a solid fraction, with the spheres already in it, of {fraction:.2}, and random \
         insertion jams near 0.3. Enlarge the region, lower count, or fill in several groups"
    )]
    Jammed {
        placed: usize,
        requested: usize,
        attempts: u64,
        volume: f64,
        fraction: f64,
    },
    #[error("the region is too small to hold even one sphere of radius {radius}")]
    TooThin { radius: f64 },
    #[error(
        "{requested} spheres of mean radius {radius:.3e} m would fill {fraction:.3} of the region \
         (volume {volume:.4e} m^3) before any is placed; random insertion jams near 0.3. Enlarge \
         the region or lower count"
    )]
    Impossible {
        requested: usize,
        radius: f64,
        volume: f64,
        fraction: f64,
    },
    #[error(
        "{requested} spheres is more than tumble fills in one case ({MAX_FILL}; memory is about \
         1 KB per sphere). Fix: lower count, or load a bigger bed from a file"
    )]
    TooMany { requested: usize },
}

/// The most spheres one fill places (about 50 GB of simulation state).
pub const MAX_FILL: usize = 50_000_000;

/// A uniform hash grid of placed spheres for overlap tests.
struct Grid {
    cell: f64,
    cells: HashMap<(i64, i64, i64), Vec<usize>>,
}

impl Grid {
    fn key(&self, x: Vec3) -> (i64, i64, i64) {
        let c = (x / self.cell).floor();
        (c.x as i64, c.y as i64, c.z as i64)
    }

    fn insert(&mut self, x: Vec3, index: usize) {
        let k = self.key(x);
        self.cells.entry(k).or_default().push(index);
    }

    fn overlaps(&self, x: Vec3, r: f64, placed: &[ParticleInit]) -> bool {
        let (cx, cy, cz) = self.key(x);
        for dz in -1..=1 {
            for dy in -1..=1 {
                for dx in -1..=1 {
                    if let Some(list) = self.cells.get(&(cx + dx, cy + dy, cz + dz)) {
                        for &j in list {
                            let p = &placed[j];
                            let reach = r + p.radius;
                            if (p.position - x).length_squared() < reach * reach {
                                return true;
                            }
                        }
                    }
                }
            }
        }
        false
    }
}

/// Inserts `fill.count` spheres that overlap neither each other, nor `existing`, nor any wall
/// (at its pose at `t = 0`). Deterministic for a given seed and input.
pub fn fill(
    fill: &Fill,
    existing: &[ParticleInit],
    walls: &[Wall],
) -> Result<Vec<ParticleInit>, FillError> {
    if fill.count > MAX_FILL {
        return Err(FillError::TooMany {
            requested: fill.count,
        });
    }
    // Refuse at once what cannot fit (a solid fraction above random close packing).
    let volume = fill.region.volume();
    let each = sphere_volume(fill.radius.mean());
    let fraction = each * fill.count as f64 / volume;
    if fraction.is_nan() || fraction > 0.64 {
        return Err(FillError::Impossible {
            requested: fill.count,
            radius: fill.radius.mean(),
            volume,
            fraction,
        });
    }
    let mut rng = Rng::new(fill.seed);
    let r_max = fill
        .radius
        .max()
        .max(existing.iter().map(|p| p.radius).fold(0.0, f64::max));
    let mut grid = Grid {
        cell: 2.0 * r_max,
        cells: HashMap::new(),
    };
    let mut all: Vec<ParticleInit> = existing.to_vec();
    for (i, p) in all.iter().enumerate() {
        grid.insert(p.position, i);
    }
    let (mut scratch, mut hits): (WallScratch, Vec<WallHit>) = (WallScratch::default(), Vec::new());
    // Random insertion slows down sharply as it nears jamming; give up after this many
    // consecutive rejections.
    let max_consecutive_failures = 50_000u64;
    let mut failures = 0u64;
    let mut attempts = 0u64;
    let mut placed = 0usize;
    // Solid volume already in the region, for the message when the fill jams.
    let mut solid: f64 = existing
        .iter()
        .filter(|p| fill.region.contains(p.position))
        .map(|p| sphere_volume(p.radius))
        .sum();
    while placed < fill.count {
        if failures >= max_consecutive_failures {
            return Err(FillError::Jammed {
                placed,
                requested: fill.count,
                attempts,
                volume,
                fraction: (solid + each * (fill.count - placed) as f64) / volume,
            });
        }
        attempts += 1;
        let r = fill.radius.draw(&mut rng);
        let Some(x) = fill.region.sample(r, &mut rng) else {
            return Err(FillError::TooThin { radius: r });
        };
        failures += 1;
        if grid.overlaps(x, r, &all) {
            continue;
        }
        hits.clear();
        for w in walls {
            w.contacts(x, r, &mut scratch, &mut hits);
        }
        if !hits.is_empty() {
            continue;
        }
        failures = 0;
        grid.insert(x, all.len());
        all.push(ParticleInit {
            position: x,
            velocity: fill.velocity,
            angular_velocity: Vec3::ZERO,
            radius: r,
            material: fill.material,
            tag: fill.tags.tag(x),
        });
        solid += sphere_volume(r);
        placed += 1;
    }
    let mut added = all.split_off(existing.len());
    if let TagRule::Balanced { normal, tags } = fill.tags {
        let mut order: Vec<usize> = (0..added.len()).collect();
        order.sort_by(|&a, &b| {
            added[a]
                .position
                .dot(normal)
                .total_cmp(&added[b].position.dot(normal))
        });
        let half = added.len() / 2;
        for (rank, &i) in order.iter().enumerate() {
            added[i].tag = if rank < half { tags[0] } else { tags[1] };
        }
    }
    Ok(added)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn request(count: usize) -> Fill {
        Fill {
            count,
            radius: RadiusSpec::Uniform(0.004, 0.006),
            region: Region::Cylinder {
                centre: Vec3::ZERO,
                axis: Vec3::Z,
                radius: 0.1,
                half_length: 0.03,
            },
            material: 0,
            tags: TagRule::Split {
                point: Vec3::ZERO,
                normal: Vec3::X,
                tags: [1, 2],
            },
            velocity: Vec3::ZERO,
            seed: 42,
        }
    }

    #[test]
    fn filled_spheres_do_not_overlap_and_stay_inside() {
        let spheres = fill(&request(500), &[], &[]).unwrap();
        assert_eq!(spheres.len(), 500);
        for (i, a) in spheres.iter().enumerate() {
            let radial = Vec3::new(a.position.x, a.position.y, 0.0).length();
            assert!(radial + a.radius <= 0.1 + 1e-15);
            assert!(a.position.z.abs() + a.radius <= 0.03 + 1e-15);
            assert!((0.004..0.006).contains(&a.radius));
            assert_eq!(a.tag, if a.position.x < 0.0 { 1 } else { 2 });
            for b in &spheres[i + 1..] {
                assert!((a.position - b.position).length() >= a.radius + b.radius);
            }
        }
        // Same seed, same spheres.
        assert_eq!(spheres, fill(&request(500), &[], &[]).unwrap());
    }

    #[test]
    fn balanced_split_halves_the_count() {
        let mut r = request(301);
        r.tags = TagRule::Balanced {
            normal: Vec3::X,
            tags: [4, 5],
        };
        let spheres = fill(&r, &[], &[]).unwrap();
        let fours: Vec<f64> = spheres
            .iter()
            .filter(|p| p.tag == 4)
            .map(|p| p.position.x)
            .collect();
        let fives: Vec<f64> = spheres
            .iter()
            .filter(|p| p.tag == 5)
            .map(|p| p.position.x)
            .collect();
        assert_eq!((fours.len(), fives.len()), (150, 151));
        assert!(
            fours.iter().fold(f64::MIN, |a, &b| a.max(b))
                <= fives.iter().fold(f64::MAX, |a, &b| a.min(b))
        );
    }

    #[test]
    fn impossible_fill_is_reported_not_looped() {
        let mut r = request(5000);
        r.radius = RadiusSpec::Fixed(0.01);
        // Beyond random close packing: refused before a single try.
        assert!(matches!(
            fill(&r, &[], &[]),
            Err(FillError::Impossible { .. })
        ));
        // Possible on paper (half the volume) but beyond random insertion's jamming near 0.3:
        // tried, and reported when the tries stop succeeding.
        r.count = (0.5 * r.region.volume() / sphere_volume(0.01)) as usize;
        assert!(matches!(fill(&r, &[], &[]), Err(FillError::Jammed { .. })));
    }
}

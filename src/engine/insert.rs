//! Filling: non-overlapping insertion of spheres into a region, reproducible from a seed.
//! Two methods: random sequential addition ([`FillMethod::Random`], jams near 0.3 solid
//! fraction) and layers on a face-centred cubic lattice from the bottom up
//! ([`FillMethod::Layers`], about 0.64 before settling).

use crate::Vec3;
use crate::base::rng::Rng;
pub use crate::engine::behind::{WallSides, wall_sides};
use crate::engine::material::sphere_volume;
use crate::engine::particles::ParticleInit;
pub use crate::engine::psd::SizeDistribution;
pub use crate::engine::region::Region;
use crate::engine::wall::{Wall, WallHit, WallScratch};
use std::collections::HashMap;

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

/// How a fill places its spheres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FillMethod {
    /// Random sequential addition: uniform random centres, rejected when they overlap.
    Random,
    /// Layers of a face-centred cubic lattice (spacing `2 r_max (1 + LAYER_GAP)`, each site
    /// moved at random by at most `LAYER_GAP r_max`), lowest sites first along `up`.
    Layers { up: Vec3 },
}

/// Gap between neighbouring lattice sites of a layered fill, as a share of the diameter:
/// room for the random shift that keeps the bed from settling as a crystal.
pub const LAYER_GAP: f64 = 0.05;

/// How much a fill places.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Amount {
    /// This many spheres.
    Count(usize),
    /// Spheres whose volumes add up to this solid volume (m^3), to the nearest sphere: a
    /// mill's filling or a mass.
    Volume(f64),
}

/// A filling request.
#[derive(Clone, Debug, PartialEq)]
pub struct Fill {
    pub amount: Amount,
    pub radius: SizeDistribution,
    pub method: FillMethod,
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
         (volume clear of the walls {v} m^3) would reach a solid fraction, with the spheres already in it, of {fraction:.2}, and random \
         insertion jams near 0.3. Fill in layers instead (method = \"layers\"), enlarge the region, or lower count",
        v = crate::base::format::sig(*.volume)
    )]
    Jammed {
        placed: usize,
        requested: usize,
        attempts: u64,
        volume: f64,
        fraction: f64,
    },
    #[error(
        "placed only {placed} of {requested} spheres in {layers} layers: the region is full to \
         its top. Enlarge the region, lower count, or give a smaller radius"
    )]
    NoRoom {
        placed: usize,
        requested: usize,
        layers: usize,
    },
    #[error(
        "the region is too small to hold even one sphere of radius {r} m",
        r = crate::base::format::sig(*.radius)
    )]
    TooThin { radius: f64 },
    #[error(
        "{requested} spheres of mean radius {r} m would fill {f} of the region \
         (volume clear of the walls {v} m^3), beyond random close packing (0.64). Enlarge the region or \
         lower count",
        r = crate::base::format::sig(*.radius),
        f = crate::base::format::sig(*.fraction),
        v = crate::base::format::sig(*.volume)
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
    #[error(
        "the target's solid volume {t} m^3 is less than half of one sphere's. Fix: raise \
         the filling or mass, or give smaller sizes",
        t = crate::base::format::sig(*.target)
    )]
    BelowOne { target: f64 },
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

/// Spheres placed so far (earlier groups' and this fill's) with the walls, for overlap tests.
pub(crate) struct Placer<'a> {
    grid: Grid,
    all: Vec<ParticleInit>,
    walls: &'a [Wall],
    sides: &'a WallSides,
    scratch: WallScratch,
    hits: Vec<WallHit>,
}

impl<'a> Placer<'a> {
    /// `r_max`: the largest radius that will be tested or placed; `sides`: the particles'
    /// sides of the mesh walls.
    pub(crate) fn new(
        existing: &[ParticleInit],
        walls: &'a [Wall],
        sides: &'a WallSides,
        r_max: f64,
    ) -> Self {
        let r_max = r_max.max(existing.iter().map(|p| p.radius).fold(0.0, f64::max));
        let mut placer = Self {
            grid: Grid {
                cell: 2.0 * r_max,
                cells: HashMap::new(),
            },
            all: Vec::with_capacity(existing.len()),
            walls,
            sides,
            scratch: WallScratch::default(),
            hits: Vec::new(),
        };
        for p in existing {
            placer.place(*p);
        }
        placer
    }

    /// Whether a sphere of radius `r` at `x` overlaps no placed sphere and no wall, and its
    /// centre lies on the particles' side of every mesh wall (a sphere inside a closed lifter
    /// bar touches none of its faces).
    pub(crate) fn free(&mut self, x: Vec3, r: f64) -> bool {
        if self.grid.overlaps(x, r, &self.all) {
            return false;
        }
        self.hits.clear();
        for w in self.walls {
            w.contacts(x, r, &mut self.scratch, &mut self.hits);
        }
        self.hits.is_empty() && self.sides.clear_of_insides(self.walls, x)
    }

    pub(crate) fn place(&mut self, p: ParticleInit) {
        self.grid.insert(p.position, self.all.len());
        self.all.push(p);
    }

    /// The spheres placed after the first `n`.
    fn added(mut self, n: usize) -> Vec<ParticleInit> {
        self.all.split_off(n)
    }
}

/// Inserts the spheres of `fill` so that they overlap neither each other, nor `existing`,
/// nor any wall (at its pose at `t = 0`), with their centres on the particles' side of the
/// mesh walls (`sides`, from [`wall_sides`] of the fill's region). The sizes are drawn first
/// and placed largest first, the order that packs (small spheres placed first leave no room
/// for large ones). Deterministic for a given seed and input.
pub fn fill(
    fill: &Fill,
    existing: &[ParticleInit],
    walls: &[Wall],
    sides: &WallSides,
) -> Result<Vec<ParticleInit>, FillError> {
    // Refuse at once what cannot fit (a solid fraction above random close packing).
    let volume = fill.region.volume() * sides.free_share;
    let (count, solid) = match fill.amount {
        Amount::Count(n) => (n as f64, fill.radius.mean_volume() * n as f64),
        Amount::Volume(v) => (v / fill.radius.mean_volume(), v),
    };
    if count > MAX_FILL as f64 {
        return Err(FillError::TooMany {
            requested: count.round() as usize,
        });
    }
    let fraction = solid / volume;
    if fraction.is_nan() || fraction > 0.64 {
        return Err(FillError::Impossible {
            requested: count.round() as usize,
            radius: fill.radius.mean(),
            volume,
            fraction,
        });
    }
    let radii = sizes(fill)?;
    let r_max = radii.first().copied().unwrap_or(0.0);
    let placer = Placer::new(existing, walls, sides, r_max);
    let mut added = match fill.method {
        FillMethod::Random => random_fill(fill, &radii, placer, volume, existing)?,
        FillMethod::Layers { up } => layered_fill(fill, &radii, up, placer, existing.len())?,
    };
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

/// The fill's radii, largest first: `count` draws, or draws until their volume is the
/// target's to the nearest sphere (a draw is kept while it brings the total closer). Drawn
/// from their own stream of the fill's seed, apart from the places.
fn sizes(fill: &Fill) -> Result<Vec<f64>, FillError> {
    let mut rng = Rng::new(fill.seed ^ SIZE_STREAM);
    let mut radii: Vec<f64> = match fill.amount {
        Amount::Count(n) => (0..n).map(|_| fill.radius.draw(&mut rng)).collect(),
        Amount::Volume(target) => {
            let (mut radii, mut total) = (Vec::new(), 0.0);
            loop {
                let r = fill.radius.draw(&mut rng);
                let v = sphere_volume(r);
                if total + 0.5 * v > target {
                    break;
                }
                total += v;
                radii.push(r);
            }
            if radii.is_empty() {
                return Err(FillError::BelowOne { target });
            }
            radii
        }
    };
    radii.sort_by(|a, b| b.total_cmp(a));
    Ok(radii)
}

/// Seed offset of a fill's size draws, so that its places' stream is the one a fill of one
/// size (which draws nothing) has always had.
const SIZE_STREAM: u64 = 0x9e37_79b9_7f4a_7c15;

/// A sphere of the fill at `x`.
fn sphere(fill: &Fill, x: Vec3, r: f64) -> ParticleInit {
    ParticleInit {
        position: x,
        velocity: fill.velocity,
        angular_velocity: Vec3::ZERO,
        radius: r,
        material: fill.material,
        tag: fill.tags.tag(x),
    }
}

/// Random sequential addition of `radii` in their order (largest first): each is kept until
/// a free place is found, so that the placed sizes are the drawn ones.
fn random_fill(
    fill: &Fill,
    radii: &[f64],
    mut placer: Placer<'_>,
    volume: f64,
    existing: &[ParticleInit],
) -> Result<Vec<ParticleInit>, FillError> {
    let mut rng = Rng::new(fill.seed);
    // Random insertion slows down sharply as it nears jamming; give up after this many
    // consecutive rejections.
    let max_consecutive_failures = 50_000u64;
    let (mut failures, mut attempts) = (0u64, 0u64);
    // Solid volume already in the region and to come, for the message when the fill jams.
    let before: f64 = existing
        .iter()
        .filter(|p| fill.region.contains(p.position))
        .map(|p| sphere_volume(p.radius))
        .sum();
    let all: f64 = radii.iter().map(|&r| sphere_volume(r)).sum();
    for (placed, &r) in radii.iter().enumerate() {
        loop {
            if failures >= max_consecutive_failures {
                return Err(FillError::Jammed {
                    placed,
                    requested: radii.len(),
                    attempts,
                    volume,
                    fraction: (before + all) / volume,
                });
            }
            attempts += 1;
            let Some(x) = fill.region.sample(r, &mut rng) else {
                return Err(FillError::TooThin { radius: r });
            };
            failures += 1;
            if placer.free(x, r) {
                failures = 0;
                placer.place(sphere(fill, x, r));
                break;
            }
        }
    }
    Ok(placer.added(existing.len()))
}

/// Layers of a face-centred cubic lattice (ABC stacking of hexagonal layers) from the
/// region's lowest point along `up`, each layer's spacing `s = 2 r (1 + LAYER_GAP)` for the
/// largest radius `r` still to place (so that the lattice follows the sizes, largest at the
/// bottom, not the largest sphere's everywhere), each layer `(s_below + s) / 2 sqrt(2/3)`
/// above the one below. Each site takes the next radius and a random shift of at most
/// `LAYER_GAP r` (so spheres of neighbouring sites never overlap), and is kept when its
/// sphere lies inside the region and touches no wall or earlier sphere.
fn layered_fill(
    fill: &Fill,
    radii: &[f64],
    up: Vec3,
    mut placer: Placer<'_>,
    existing: usize,
) -> Result<Vec<ParticleInit>, FillError> {
    let (e1, e2) = lattice_axes(&fill.region, up);
    let (lo1, hi1) = fill.region.extent(e1);
    let (lo2, hi2) = fill.region.extent(e2);
    let (lo3, hi3) = fill.region.extent(up);
    let mut rng = Rng::new(fill.seed);
    let (mut placed, mut layer) = (0usize, 0usize);
    // The height and spacing of the layer below.
    let mut below: Option<(f64, f64)> = None;
    while placed < radii.len() {
        // The lattice of this layer is sized for the largest sphere still to place.
        let r_max = radii[placed];
        let s = 2.0 * r_max * (1.0 + LAYER_GAP);
        let shift = LAYER_GAP * r_max / 3f64.sqrt();
        let h = match below {
            None => lo3 + r_max * (1.0 + LAYER_GAP),
            Some((h0, s0)) => h0 + 0.5 * (s0 + s) * (2.0f64 / 3.0).sqrt(),
        };
        if h - r_max > hi3 {
            return Err(FillError::NoRoom {
                placed,
                requested: radii.len(),
                layers: layer,
            });
        }
        let (a1, a2) = (e1 * s, (0.5 * e1 + 0.75f64.sqrt() * e2) * s);
        // Rows along a2 cover the extent along e2; columns along a1, shifted back by the
        // rows' drift along e1, cover the extent along e1.
        let rows = ((hi2 - lo2) / (s * 0.75f64.sqrt())).ceil() as i64 + 2;
        let drift = (rows as f64 * 0.5 + 2.0).ceil() as i64;
        let cols = ((hi1 - lo1) / s).ceil() as i64 + 2;
        let offset = (a1 + a2) * ((layer % 3) as f64 / 3.0);
        let origin = e1 * (lo1 - s) + e2 * (lo2 - s) + up * h + offset;
        let mut sites = Vec::new();
        'rows: for j in 0..rows {
            for i in -drift..cols {
                let Some(&r) = radii.get(placed + sites.len()) else {
                    break 'rows;
                };
                let jitter = Vec3::new(
                    rng.range(-shift, shift),
                    rng.range(-shift, shift),
                    rng.range(-shift, shift),
                );
                let x = origin + a1 * i as f64 + a2 * j as f64 + jitter;
                if fill.region.holds(x, r) && placer.free(x, r) {
                    sites.push(sphere(fill, x, r));
                }
            }
        }
        for p in sites {
            placer.place(p);
            placed += 1;
        }
        below = Some((h, s));
        layer += 1;
    }
    Ok(placer.added(existing))
}

/// In-layer axes of a layered fill: the region's axis (a cylinder's) or x, made normal to
/// `up`, and their cross product.
fn lattice_axes(region: &Region, up: Vec3) -> (Vec3, Vec3) {
    let preferred = match *region {
        Region::Cylinder { axis, .. } => axis,
        Region::Box { .. } => Vec3::X,
    };
    let along = preferred - up * preferred.dot(up);
    let e1 = if along.length() > 1e-6 {
        along.normalize()
    } else {
        up.any_orthonormal_pair().0
    };
    (e1, up.cross(e1))
}

/// Solid fraction of `spheres` in the part of `region` below the top of the highest one along
/// `up`: their volume over that part's volume, found on a 128^3 point lattice over the
/// region's bounding box (within about 1%). `None` for no spheres.
pub fn solid_fraction_below_top(
    region: &Region,
    spheres: &[ParticleInit],
    up: Vec3,
) -> Option<f64> {
    let top = spheres
        .iter()
        .map(|p| p.position.dot(up) + p.radius)
        .reduce(f64::max)?;
    let (e1, e2) = lattice_axes(region, up);
    let (lo1, hi1) = region.extent(e1);
    let (lo2, hi2) = region.extent(e2);
    let (lo3, hi3) = region.extent(up);
    let hi3 = hi3.min(top);
    let n = 128;
    let mut inside = 0u64;
    for k in 0..n {
        let h = lo3 + (k as f64 + 0.5) * (hi3 - lo3) / n as f64;
        for j in 0..n {
            let b = lo2 + (j as f64 + 0.5) * (hi2 - lo2) / n as f64;
            for i in 0..n {
                let a = lo1 + (i as f64 + 0.5) * (hi1 - lo1) / n as f64;
                inside += region.contains(e1 * a + e2 * b + up * h) as u64;
            }
        }
    }
    let cell = (hi1 - lo1) * (hi2 - lo2) * (hi3 - lo3) / (n * n * n) as f64;
    let solid: f64 = spheres.iter().map(|p| sphere_volume(p.radius)).sum();
    Some(solid / (inside as f64 * cell))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn request(count: usize) -> Fill {
        Fill {
            amount: Amount::Count(count),
            radius: SizeDistribution::Uniform(0.004, 0.006),
            method: FillMethod::Random,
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
        let spheres = fill(&request(500), &[], &[], &WallSides::none()).unwrap();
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
        assert_eq!(
            spheres,
            fill(&request(500), &[], &[], &WallSides::none()).unwrap()
        );
    }

    #[test]
    fn balanced_split_halves_the_count() {
        let mut r = request(301);
        r.tags = TagRule::Balanced {
            normal: Vec3::X,
            tags: [4, 5],
        };
        let spheres = fill(&r, &[], &[], &WallSides::none()).unwrap();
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
        r.radius = SizeDistribution::Fixed(0.01);
        // Beyond random close packing: refused before a single try.
        assert!(matches!(
            fill(&r, &[], &[], &WallSides::none()),
            Err(FillError::Impossible { .. })
        ));
        // Possible on paper (half the volume) but beyond random insertion's jamming near 0.3:
        // tried, and reported when the tries stop succeeding.
        r.amount = Amount::Count((0.5 * r.region.volume() / sphere_volume(0.01)) as usize);
        assert!(matches!(
            fill(&r, &[], &[], &WallSides::none()),
            Err(FillError::Jammed { .. })
        ));
    }

    #[test]
    fn layered_fill_is_dense_and_free_of_overlaps() {
        // The validation drum's interior (SPEC section 10) and 1800 of its beads: random
        // insertion jams at about half of them.
        let mut r = request(1800);
        r.radius = SizeDistribution::Fixed(0.00507);
        r.region = Region::Cylinder {
            centre: Vec3::ZERO,
            axis: Vec3::Z,
            radius: 0.1205,
            half_length: 0.032,
        };
        r.method = FillMethod::Layers { up: Vec3::Y };
        let spheres = fill(&r, &[], &[], &WallSides::none()).unwrap();
        assert_eq!(spheres.len(), 1800);
        for (i, a) in spheres.iter().enumerate() {
            assert!(r.region.holds(a.position, a.radius));
            for b in &spheres[i + 1..] {
                assert!((a.position - b.position).length() >= a.radius + b.radius);
            }
        }
        // Below the top the bed cannot be denser than the lattice's bulk (pi / sqrt(18) /
        // 1.05^3 = 0.6397), give or take the estimate's 1%.
        let phi = solid_fraction_below_top(&r.region, &spheres, Vec3::Y).unwrap();
        assert!(phi > 0.3 && phi < 0.6397 * 1.01, "solid fraction {phi}");
        assert_eq!(spheres, fill(&r, &[], &[], &WallSides::none()).unwrap());
    }

    #[test]
    fn layered_fill_has_the_lattice_density_in_its_bulk() {
        // An FCC lattice of spacing s has one site per s^3 / sqrt(2) (four per cubic cell of
        // edge s sqrt(2)); with s = 2 r (1 + LAYER_GAP) that is a solid fraction of
        // pi / sqrt(18) / 1.05^3 = 0.6397. Counted in a box 8 s wide inside a bigger fill, the
        // sites its faces cut make up to one layer per face: 6 / 8 of a site row, bounded by
        // 10% of the count.
        let r0 = 0.005;
        let mut f = request(20_000);
        f.radius = SizeDistribution::Fixed(r0);
        f.region = Region::Box {
            min: Vec3::ZERO,
            max: Vec3::new(0.3, 0.3, 0.3),
        };
        f.method = FillMethod::Layers { up: Vec3::Y };
        f.amount = Amount::Count(15_000);
        let spheres = fill(&f, &[], &[], &WallSides::none()).unwrap();
        let s = 2.0 * r0 * (1.0 + LAYER_GAP);
        let (lo, hi) = (
            Vec3::splat(0.1),
            Vec3::new(0.1 + 8.0 * s, 0.02 + 8.0 * s, 0.1 + 8.0 * s),
        );
        let lo = Vec3::new(lo.x, 0.02, lo.z);
        let inside = spheres
            .iter()
            .filter(|p| p.position.cmpge(lo).all() && p.position.cmplt(hi).all())
            .count() as f64;
        let expected = (8.0 * s).powi(3) / (s.powi(3) / 2f64.sqrt());
        assert!(
            (inside / expected - 1.0).abs() < 0.1,
            "{inside} sites, {expected:.0} expected"
        );
        // Filled bottom up without holes: as many layers as full layers are needed.
        let layer = s * (2.0f64 / 3.0).sqrt();
        let lowest = spheres
            .iter()
            .map(|p| p.position.y)
            .fold(f64::MAX, f64::min);
        let index = |p: &ParticleInit| ((p.position.y - lowest) / layer).round() as usize;
        let per_layer = spheres.iter().filter(|p| index(p) == 0).count();
        let top = spheres.iter().map(index).max().unwrap();
        assert_eq!(
            top + 1,
            15_000usize.div_ceil(per_layer),
            "{per_layer} per layer"
        );
    }
}

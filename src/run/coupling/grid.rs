//! Particle fields on a regular grid, for the fluid side of a coupling: the solid fraction of
//! each cell and the mean particle velocity in it.
//!
//! Each sphere's volume is split between the cells it overlaps **exactly**: the volume of a
//! sphere inside an axis-aligned box is `int A(z) dz`, where `A` is the area of the slice's
//! disc inside the box's rectangle (closed form, below). The integral is taken piecewise
//! between the heights where the slice's circle starts or stops crossing an edge or corner
//! of the rectangle (inside a piece `A` is smooth), in the angle `z = R sin(theta)` (no
//! square-root singularity at the poles) by tanh-sinh quadrature, accurate to about 1e-14 of
//! the sphere's volume (tested against halves, quarters, eighths and caps). The shares of a sphere wholly inside the grid are then scaled to add up
//! to its volume exactly, and a sphere wholly inside one cell puts exactly its volume there.

use super::ParticleState;
use nalgebra::Vector3;

/// A regular grid of `dims` cells of size `cell`, its lowest corner at `origin`. Cell
/// `(i, j, k)` is `index = i + dims[0] * (j + dims[1] * k)` (x fastest).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Grid {
    pub origin: Vector3<f64>,
    pub cell: Vector3<f64>,
    pub dims: [usize; 3],
}

/// The particle fields of a [`Grid`], one value per cell in its index order.
#[derive(Clone, Debug, PartialEq)]
pub struct CellFields {
    /// Particle volume in the cell over the cell's volume.
    pub solid_fraction: Vec<f64>,
    /// Volume-weighted mean velocity of the particle parts in the cell (zero where there are
    /// none), m/s.
    pub velocity: Vec<Vector3<f64>>,
    /// Particle volume outside the grid, m^3.
    pub outside: f64,
}

/// A grid that cannot hold particle volume.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("the grid needs positive cell sizes and cell counts, got cell {cell:?}, dims {dims:?}")]
pub struct GridError {
    pub cell: [f64; 3],
    pub dims: [usize; 3],
}

impl Grid {
    /// The grid of `dims` cells of size `cell` from `origin`; an error unless every cell size
    /// is finite and positive and every count at least 1.
    pub fn new(origin: [f64; 3], cell: [f64; 3], dims: [usize; 3]) -> Result<Self, GridError> {
        if cell.iter().any(|c| !(c.is_finite() && *c > 0.0)) || dims.contains(&0) {
            return Err(GridError { cell, dims });
        }
        Ok(Self {
            origin: Vector3::from(origin),
            cell: Vector3::from(cell),
            dims,
        })
    }

    /// Number of cells.
    pub fn len(&self) -> usize {
        self.dims.iter().product()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The cell index of `(i, j, k)`.
    pub fn index(&self, i: usize, j: usize, k: usize) -> usize {
        i + self.dims[0] * (j + self.dims[1] * k)
    }

    /// The lowest corner of cell `(i, j, k)`.
    pub fn cell_min(&self, i: usize, j: usize, k: usize) -> Vector3<f64> {
        self.origin
            + self
                .cell
                .component_mul(&Vector3::new(i as f64, j as f64, k as f64))
    }

    /// Deposits every particle's volume and velocity onto the grid.
    pub fn deposit(&self, state: &ParticleState) -> CellFields {
        let n = self.len();
        let mut volume = vec![0.0; n];
        let mut momentum = vec![Vector3::zeros(); n];
        let mut outside = 0.0;
        let mut shares: Vec<(usize, f64)> = Vec::new();
        for (p, (&centre, &radius)) in state.positions.iter().zip(&state.radii).enumerate() {
            // The cells the sphere's bounding box touches, clipped to the grid.
            let mut whole = true;
            let mut range = [(0usize, 0usize); 3];
            for a in 0..3 {
                let lo = ((centre[a] - radius - self.origin[a]) / self.cell[a]).floor();
                let hi = ((centre[a] + radius - self.origin[a]) / self.cell[a]).floor();
                let last = self.dims[a] as f64 - 1.0;
                whole &= lo >= 0.0 && hi <= last;
                range[a] = (
                    lo.clamp(0.0, last + 1.0) as usize,
                    (hi.min(last) + 1.0).max(0.0) as usize,
                );
            }
            shares.clear();
            for k in range[2].0..range[2].1 {
                for j in range[1].0..range[1].1 {
                    for i in range[0].0..range[0].1 {
                        let lo = self.cell_min(i, j, k);
                        let v = sphere_box_volume(centre, radius, lo, lo + self.cell);
                        if v > 0.0 {
                            shares.push((self.index(i, j, k), v));
                        }
                    }
                }
            }
            let full = sphere_volume(radius);
            let inside: f64 = shares.iter().map(|s| s.1).sum();
            // A sphere wholly inside the grid deposits exactly its volume (the quadrature's
            // 1e-14 shaved off); one that sticks out reports what is outside.
            let scale = if whole && inside > 0.0 {
                full / inside
            } else {
                1.0
            };
            if !whole {
                outside += (full - inside).max(0.0);
            }
            for &(c, v) in &shares {
                volume[c] += scale * v;
                momentum[c] += scale * v * state.velocities[p];
            }
        }
        let cell_volume = self.cell.x * self.cell.y * self.cell.z;
        CellFields {
            velocity: momentum
                .iter()
                .zip(&volume)
                .map(|(m, &v)| if v > 0.0 { m / v } else { Vector3::zeros() })
                .collect(),
            solid_fraction: volume.iter().map(|v| v / cell_volume).collect(),
            outside,
        }
    }
}

pub use crate::engine::material::sphere_volume;

/// Volume of the sphere (`centre`, `radius`) inside the box `[lo, hi]`.
pub fn sphere_box_volume(
    centre: Vector3<f64>,
    radius: f64,
    lo: Vector3<f64>,
    hi: Vector3<f64>,
) -> f64 {
    let (lo, hi) = (lo - centre, hi - centre);
    let r = radius;
    if lo.x >= r || lo.y >= r || lo.z >= r || hi.x <= -r || hi.y <= -r || hi.z <= -r {
        return 0.0;
    }
    if lo.x <= -r && lo.y <= -r && lo.z <= -r && hi.x >= r && hi.y >= r && hi.z >= r {
        return sphere_volume(r);
    }
    // z = r sin(theta) over the box's z range.
    let theta_lo = (lo.z / r).clamp(-1.0, 1.0).asin();
    let theta_hi = (hi.z / r).clamp(-1.0, 1.0).asin();
    // Kinks: where the slice's radius r cos(theta) equals the distance to an edge line or a
    // corner of the rectangle.
    let mut cuts = vec![theta_lo, theta_hi];
    let mut kink = |d: f64| {
        if d < r {
            let t = (d / r).acos();
            for t in [t, -t] {
                if t > theta_lo && t < theta_hi {
                    cuts.push(t);
                }
            }
        }
    };
    for x in [lo.x, hi.x] {
        kink(x.abs());
        for y in [lo.y, hi.y] {
            kink(x.hypot(y));
        }
    }
    for y in [lo.y, hi.y] {
        kink(y.abs());
    }
    cuts.sort_by(f64::total_cmp);
    let slice = |theta: f64| {
        let c = theta.cos();
        disc_rectangle_area(r * c, lo.x, hi.x, lo.y, hi.y) * r * c
    };
    cuts.windows(2).map(|w| tanh_sinh(&slice, w[0], w[1])).sum()
}

/// `int_a^b f` by tanh-sinh quadrature (step 1/8 in the transformed variable, 49 nodes):
/// exponentially convergent for functions analytic inside the interval even with an algebraic
/// kink at an end (here `(t - a)^(3/2)`, where a slice circle leaves an edge). Step 1/4 left
/// errors of 1.5e-5 on `int cos^3` over a half period; 1/8 leaves 5e-15.
fn tanh_sinh(f: &impl Fn(f64) -> f64, a: f64, b: f64) -> f64 {
    const H: f64 = 0.125;
    const LEVELS: i32 = 24;
    if b <= a {
        return 0.0;
    }
    let half = 0.5 * (b - a);
    let mut sum = 0.0;
    for k in -LEVELS..=LEVELS {
        let s = H * k as f64;
        let u = std::f64::consts::FRAC_PI_2 * s.sinh();
        // Distance of the node from the nearer end, over half the interval: 1 - tanh|u|.
        let gap = 2.0 / ((2.0 * u.abs()).exp() + 1.0);
        let weight = std::f64::consts::FRAC_PI_2 * H * s.cosh() / u.cosh().powi(2);
        let t = if u < 0.0 {
            a + half * gap
        } else {
            b - half * gap
        };
        sum += weight * f(t);
    }
    sum * half
}

/// Area of the disc of radius `r` about the origin inside `[x0, x1] x [y0, y1]`.
fn disc_rectangle_area(r: f64, x0: f64, x1: f64, y0: f64, y1: f64) -> f64 {
    if r <= 0.0 {
        return 0.0;
    }
    let f = |x, y| disc_below_left(r, x, y);
    (f(x1, y1) - f(x0, y1) - f(x1, y0) + f(x0, y0)).max(0.0)
}

/// Area of the disc of radius `r` about the origin where `X <= x` and `Y <= y`: the integral
/// over `X` of the chord's length below `y`, in terms of `P(X) = int sqrt(r^2 - X^2) dX`.
fn disc_below_left(r: f64, x: f64, y: f64) -> f64 {
    let p = |x: f64| {
        let x = x.clamp(-r, r);
        0.5 * (x * (r * r - x * x).max(0.0).sqrt() + r * r * (x / r).asin())
    };
    let x = x.clamp(-r, r);
    if y <= -r || x <= -r {
        return 0.0;
    }
    if y >= r {
        return 2.0 * (p(x) - p(-r));
    }
    // The chord at X reaches above y where |X| < w.
    let w = (r * r - y * y).sqrt();
    let mut area = 0.0;
    if y >= 0.0 {
        // |X| > w: the whole chord (2 sqrt(r^2 - X^2)) is below y.
        area += 2.0 * (p(x.min(-w)) - p(-r));
        if x > w {
            area += 2.0 * (p(x) - p(w));
        }
    }
    // |X| <= w: the chord from -sqrt(r^2 - X^2) up to y.
    let top = x.min(w);
    if top > -w {
        area += y * (top + w) + p(top) - p(-w);
    }
    area
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn disc_areas_match_geometry() {
        let r = 1.3;
        // Whole disc, half discs, quadrant.
        let big = 10.0;
        let whole = disc_rectangle_area(r, -big, big, -big, big);
        assert!((whole - PI * r * r).abs() < 1e-13);
        assert!((disc_rectangle_area(r, 0.0, big, -big, big) - 0.5 * PI * r * r).abs() < 1e-13);
        assert!((disc_rectangle_area(r, -big, big, -big, 0.0) - 0.5 * PI * r * r).abs() < 1e-13);
        assert!((disc_rectangle_area(r, 0.0, big, 0.0, big) - 0.25 * PI * r * r).abs() < 1e-13);
        // A circular segment beyond x = h: r^2 acos(h/r) - h sqrt(r^2 - h^2).
        for h in [-0.9, -0.2, 0.4, 1.1] {
            let seg = r * r * (h / r).acos() - h * (r * r - h * h).sqrt();
            let got = disc_rectangle_area(r, h, big, -big, big);
            assert!((got - seg).abs() < 1e-13, "h = {h}: {got} vs {seg}");
            let got = disc_rectangle_area(r, -big, big, h, big);
            assert!((got - seg).abs() < 1e-13, "h = {h}: {got} vs {seg}");
        }
        // A square inside the disc is all covered.
        assert!((disc_rectangle_area(r, -0.5, 0.4, -0.3, 0.6) - 0.9 * 0.9).abs() < 1e-13);
    }

    #[test]
    fn sphere_volumes_match_geometry() {
        let (c, r) = (Vector3::new(0.1, -0.2, 0.3), 0.5);
        let v = sphere_volume(r);
        let big = Vector3::repeat(10.0);
        let at = |lo: Vector3<f64>, hi: Vector3<f64>| sphere_box_volume(c, r, c + lo, c + hi);
        assert_eq!(at(-big, big), v);
        // Halves, quarters and eighths through the centre (symmetry).
        let o = Vector3::zeros();
        for (got, share) in [
            (at(Vector3::new(0.0, -10.0, -10.0), big), 0.5),
            (at(Vector3::new(-10.0, 0.0, -10.0), big), 0.5),
            (at(Vector3::new(-10.0, -10.0, 0.0), big), 0.5),
            (at(Vector3::new(0.0, 0.0, -10.0), big), 0.25),
            (at(Vector3::new(-10.0, 0.0, 0.0), big), 0.25),
            (at(o, big), 0.125),
            (at(-big, o), 0.125),
        ] {
            assert!(
                (got - share * v).abs() < 1e-13 * v,
                "{got} vs {}",
                share * v
            );
        }
        // A cap beyond a plane at distance h, cut along each axis: pi (r - h)^2 (2r + h) / 3.
        for h in [-0.45, -0.1, 0.2, 0.49] {
            let cap = PI * (r - h) * (r - h) * (2.0 * r + h) / 3.0;
            for a in 0..3 {
                let mut lo = -big;
                lo[a] = h;
                let got = at(lo, big);
                assert!(
                    (got - cap).abs() < 1e-12 * v,
                    "h = {h}, axis {a}: {got} vs {cap}"
                );
            }
        }
    }

    #[test]
    fn cells_share_a_sphere_without_loss() {
        // Spheres of several sizes at awkward places on a grid of unequal cell sides: the
        // cells' shares add up to the sphere's volume.
        let grid = Grid {
            origin: Vector3::new(-0.4, -0.4, -0.3),
            cell: Vector3::new(0.1, 0.07, 0.13),
            dims: [10, 12, 6],
        };
        let mut state = ParticleState::default();
        for (k, r) in [0.011, 0.049, 0.07, 0.13, 0.2].into_iter().enumerate() {
            let f = k as f64;
            state
                .positions
                .push(Vector3::new(0.01 + 0.03 * f, -0.02 * f, 0.0317 * f));
            state.radii.push(r);
            state.velocities.push(Vector3::new(1.0, f, -2.0));
        }
        // Each cell's share from the quadrature, before deposit's final scaling: the kinks
        // (edges, corners) are where it could lose accuracy.
        for (&c, &r) in state.positions.iter().zip(&state.radii) {
            let mut sum = 0.0;
            for k in 0..grid.dims[2] {
                for j in 0..grid.dims[1] {
                    for i in 0..grid.dims[0] {
                        let lo = grid.cell_min(i, j, k);
                        sum += sphere_box_volume(c, r, lo, lo + grid.cell);
                    }
                }
            }
            let v = sphere_volume(r);
            assert!((sum - v).abs() < 1e-13 * v, "radius {r}: {sum} vs {v}");
        }
        let total: f64 = state.radii.iter().map(|&r| sphere_volume(r)).sum();
        let fields = grid.deposit(&state);
        let cell = grid.cell.x * grid.cell.y * grid.cell.z;
        let deposited: f64 = fields.solid_fraction.iter().sum::<f64>() * cell;
        assert!(fields.outside < 1e-15);
        assert!(
            (deposited - total).abs() < 1e-12 * total,
            "{deposited} vs {total}"
        );
        // The volume-weighted velocity carries the momentum (per unit density) exactly.
        let momentum: Vector3<f64> = fields
            .velocity
            .iter()
            .zip(&fields.solid_fraction)
            .map(|(v, &phi)| v * phi * cell)
            .sum();
        let expected: Vector3<f64> = state
            .velocities
            .iter()
            .zip(&state.radii)
            .map(|(v, &r)| v * sphere_volume(r))
            .sum();
        assert!((momentum - expected).norm() < 1e-12 * expected.norm());
    }

    #[test]
    fn volume_outside_the_grid_is_reported() {
        let grid = Grid {
            origin: Vector3::zeros(),
            cell: Vector3::repeat(1.0),
            dims: [2, 2, 2],
        };
        let state = ParticleState {
            positions: vec![Vector3::new(0.0, 1.0, 1.0), Vector3::new(5.0, 5.0, 5.0)],
            radii: vec![0.5, 0.5],
            velocities: vec![Vector3::zeros(); 2],
            ..Default::default()
        };
        let fields = grid.deposit(&state);
        let v = sphere_volume(0.5);
        // Half of the first (centre on the x = 0 face) and all of the second.
        assert!((fields.outside - 1.5 * v).abs() < 1e-12 * v);
        let inside: f64 = fields.solid_fraction.iter().sum();
        assert!((inside - 0.5 * v).abs() < 1e-12 * v);
    }
}

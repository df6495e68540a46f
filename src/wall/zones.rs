//! The contact-zone rule for a sphere touching a mesh at several points: contacts whose
//! contact discs overlap share their load instead of each bearing it whole.
//!
//! Each contact `i` of a sphere of radius `R` has the Hertz contact disc of a sphere on a plane,
//! radius `a_i = sqrt(R dn_i)` (Johnson, *Contact Mechanics*, 1985, eq. 4.23 with `R* = R`),
//! centred on its contact point. Two contacts whose points lie `s_ij >= a_i + a_j` apart press
//! on separate patches of the sphere and are two independent contacts, as two analytic walls
//! would be. Closer than that, the patches overlap: in a shallow crease (or at a vertex of a
//! finely tessellated curve) the two faces press on one patch, and counting both whole would
//! double the force.
//!
//! The rule gives each contact the share of its disc that a partition of unity leaves it: a
//! point of the sphere covered by `k` discs counts `1/k` to each. For two discs with lens
//! area `L_ij` (their intersection), contact `i` keeps `w_i = 1 - L_ij / (2 A_i)` of its
//! loads, `A_i = pi a_i^2`. Written as `w_i = 1 / (1 + sum_j phi_ij)` with
//! `phi_ij = lambda_ij / (2 - lambda_ij)`, `lambda_ij = L_ij / A_i`, it is exact for two discs
//! and for any number of coincident equal discs (each `1/k`); for three or more partly
//! overlapping discs the pairwise sum is an approximation. The share is continuous: it is 1
//! while the discs are apart and falls smoothly as they overlap, so a sphere moving across a
//! crease sees no jump in force or normal. Two coincident equal contacts (a crease flattening
//! to a plane) carry half each, the single plane's force.
//!
//! A contact that begins inside another contact's zone is that contact's continuation: it
//! is given its partner's tangential history (see the kernel), so a sphere rolling across a
//! shallow crease keeps its spring.

use super::ShapeHit;

/// [`ShapeHit::partner`] of a contact whose disc overlaps no other.
pub const NO_PARTNER: u32 = u32::MAX;

/// Area of the intersection of two discs of radii `r1`, `r2` whose centres are `d` apart
/// (the circular lens; Weisstein, "Circle-Circle Intersection", MathWorld, eq. 14).
pub fn lens_area(r1: f64, r2: f64, d: f64) -> f64 {
    if d >= r1 + r2 {
        return 0.0;
    }
    if d <= (r1 - r2).abs() {
        let r = r1.min(r2);
        return std::f64::consts::PI * r * r;
    }
    let c1 = ((d * d + r1 * r1 - r2 * r2) / (2.0 * d * r1)).clamp(-1.0, 1.0);
    let c2 = ((d * d + r2 * r2 - r1 * r1) / (2.0 * d * r2)).clamp(-1.0, 1.0);
    let k = ((-d + r1 + r2) * (d + r1 - r2) * (d - r1 + r2) * (d + r1 + r2)).max(0.0);
    r1 * r1 * c1.acos() + r2 * r2 * c2.acos() - 0.5 * k.sqrt()
}

/// Sets [`ShapeHit::share`] and [`ShapeHit::partner`] of one sphere's contacts with one mesh.
/// A single contact, or contacts whose discs are apart, keep share 1 and no partner.
pub fn share_overlapping(radius: f64, hits: &mut [ShapeHit]) {
    if hits.len() < 2 {
        return;
    }
    for i in 0..hits.len() {
        let (pi, ai) = (hits[i].point, (radius * hits[i].overlap).sqrt());
        let area = std::f64::consts::PI * ai * ai;
        let (mut sum, mut partner, mut deepest) = (0.0, NO_PARTNER, 0.0);
        for (j, h) in hits.iter().enumerate() {
            if j == i {
                continue;
            }
            let aj = (radius * h.overlap).sqrt();
            let lambda = (lens_area(ai, aj, (h.point - pi).length()) / area).min(1.0);
            if lambda > 0.0 {
                sum += lambda / (2.0 - lambda);
                if h.overlap > deepest {
                    (partner, deepest) = (j as u32, h.overlap);
                }
            }
        }
        hits[i].share = 1.0 / (1.0 + sum);
        hits[i].partner = partner;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Vec3;
    use std::f64::consts::PI;

    #[test]
    fn lens_area_limits_and_a_known_value() {
        assert_eq!(lens_area(1.0, 1.0, 2.0), 0.0);
        assert!((lens_area(1.0, 0.5, 0.2) - PI * 0.25).abs() < 1e-15);
        assert!((lens_area(1.0, 1.0, 0.0) - PI).abs() < 1e-15);
        // Two unit circles one radius apart: 2 pi/3 - sqrt(3)/2 (each segment of 120 degrees).
        let expected = 2.0 * PI / 3.0 - 3f64.sqrt() / 2.0;
        assert!((lens_area(1.0, 1.0, 1.0) - expected).abs() < 1e-14);
        // Continuous where one disc enters the other and where they part.
        let inside = lens_area(1.0, 0.5, 0.5);
        assert!((lens_area(1.0, 0.5, 0.5 + 1e-9) - inside).abs() < 1e-8);
        assert!(lens_area(1.0, 0.5, 1.5 - 1e-9) < 1e-12);
    }

    fn hit(x: f64, overlap: f64) -> ShapeHit {
        ShapeHit {
            point: Vec3::new(x, 0.0, 0.0),
            normal: -Vec3::Z,
            overlap,
            triangle: 0,
            share: 1.0,
            partner: NO_PARTNER,
        }
    }

    #[test]
    fn shares_are_the_partition_of_unity_of_the_discs() {
        // R dn = 1: unit discs. Apart: whole. Coincident: half each (k coincident: 1/k).
        let mut h = [hit(0.0, 1.0), hit(2.0, 1.0)];
        share_overlapping(1.0, &mut h);
        assert_eq!((h[0].share, h[1].share, h[0].partner), (1.0, 1.0, NO_PARTNER));
        let mut h = [hit(0.0, 1.0), hit(0.0, 1.0), hit(0.0, 1.0)];
        share_overlapping(1.0, &mut h);
        assert!(h.iter().all(|h| (h.share - 1.0 / 3.0).abs() < 1e-15));
        // One radius apart: 1 - L / (2 pi), L the lens above.
        let mut h = [hit(0.0, 1.0), hit(1.0, 1.0)];
        share_overlapping(1.0, &mut h);
        let lens = 2.0 * PI / 3.0 - 3f64.sqrt() / 2.0;
        assert!((h[0].share - (1.0 - lens / (2.0 * PI))).abs() < 1e-14);
        assert_eq!((h[0].partner, h[1].partner), (1, 0));
        // A small disc inside a large one: half its area is its own, the large one loses
        // half the small one's area.
        let mut h = [hit(0.0, 1.0), hit(0.1, 0.04)];
        share_overlapping(1.0, &mut h);
        assert!((h[1].share - 0.5).abs() < 1e-15);
        assert!((h[0].share - (1.0 - 0.04 / 2.0)).abs() < 1e-14);
    }
}

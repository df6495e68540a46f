//! Contact zones of a sphere on a mesh at a concave crease: each face bears the part of its
//! contact disc that lies on its own side of the crease.
//!
//! A contact of overlap `dn` presses on the Hertz contact disc of a sphere on a plane, radius
//! `a = sqrt(R dn)` (Johnson, *Contact Mechanics*, 1985, eq. 4.23 with `R* = R`), centred on
//! its contact point. Below a concave crease both faces' half-spaces are solid, so a sphere
//! near the crease meets both faces' planes; but where its disc on one face's plane reaches
//! past the crease line, that part of the disc presses on the other face, whose own contact
//! already counts it. So each face contact (and the contact with a neighbour's plane across
//! a concave crease, see `MeshShape::query`) keeps the fraction of its loads that its disc
//! has on its own side of each concave crease line: `f(u) = (a^2 acos(-u/a) + u sqrt(a^2 -
//! u^2)) / (pi a^2)`, `u` the signed distance from the disc's centre to the line, positive
//! on the face's side (the circular segment; Weisstein, "Circular Segment", MathWorld).
//!
//! The result is exact in both limits and continuous between them:
//! - the faces of a deep crease (a corner, a coarse polygon) have their discs inside their own
//!   faces, `f = 1`: two contacts, as two analytic planes;
//! - as a crease flattens the two discs become one, split by the line, `f_1 + f_2 -> 1`:
//!   one plane's force, never two;
//! - a contact reaching across the crease grows from nothing as its disc meets the line, so
//!   a sphere moving across a crease sees no jump in force or normal.
//!
//! For a sphere resting symmetrically in a crease, the fraction equals the share that a
//! partition of the two overlapping discs gives each (`1 - L/(2 pi a^2)`, `L` their lens).

/// [`super::ShapeHit::partner`] of a contact beside no concave crease.
pub const NO_PARTNER: u32 = u32::MAX;

/// The fraction of a disc of radius `a` on the positive side of a line at signed distance `u`
/// from its centre (positive: the centre is on that side).
pub fn segment_fraction(u: f64, a: f64) -> f64 {
    if u >= a {
        return 1.0;
    }
    if u <= -a {
        return 0.0;
    }
    let c = u / a;
    ((-c).acos() + c * (1.0 - c * c).sqrt()) / std::f64::consts::PI
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn segment_fraction_limits_and_known_values() {
        assert_eq!(segment_fraction(1.0, 1.0), 1.0);
        assert_eq!(segment_fraction(-1.0, 1.0), 0.0);
        assert!((segment_fraction(0.0, 2.0) - 0.5).abs() < 1e-15);
        // A chord at half the radius cuts off a segment of 120 degrees, of area
        // (2 pi/3 - sqrt(3)/2)/2 out of the unit disc's pi, on the far side.
        let far = (2.0 * PI / 3.0 - 3f64.sqrt() / 2.0) / 2.0 / PI;
        assert!((segment_fraction(0.5, 1.0) - (1.0 - far)).abs() < 1e-15);
        assert!((segment_fraction(-0.5, 1.0) - far).abs() < 1e-15);
        // Continuous where the line meets the disc.
        assert!(segment_fraction(1.0 - 1e-9, 1.0) > 1.0 - 1e-12);
        assert!(segment_fraction(-1.0 + 1e-9, 1.0) < 1e-12);
    }

    #[test]
    fn the_fraction_is_the_share_of_two_equal_overlapping_discs() {
        // Two discs of radius a whose centres are s apart: each loses half their lens,
        // 1 - L/(2 pi a^2) with L = 2 a^2 acos(s/2a) - (s/2) sqrt(4a^2 - s^2), which is the
        // fraction of one disc beyond the line midway between them.
        let a: f64 = 1.3;
        for s in [0.0, 0.3, 1.0, 2.0, 2.5] {
            let lens =
                2.0 * a * a * (s / (2.0 * a)).acos() - 0.5 * s * (4.0 * a * a - s * s).sqrt();
            let share = 1.0 - lens / (2.0 * PI * a * a);
            assert!(
                (segment_fraction(s / 2.0, a) - share).abs() < 1e-14,
                "s = {s}"
            );
        }
    }
}

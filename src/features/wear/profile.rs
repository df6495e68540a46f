//! The profile update of a wear campaign: a mesh's vertices moved along their area-weighted
//! normals by the wear depth of the triangles around them, times an acceleration factor.
//!
//! For vertex `v` with incident triangles `t` (area `A_t`, wear depth `d_t` = worn volume over
//! area, unit normal `r_t` pointing into the wall, away from the particles):
//!
//! `d_v = sum A_t d_t / sum A_t`,   `n_v = sum A_t r_t / |sum A_t r_t|`,   `u_v = -f d_v n_v`
//!
//! is the vertex's displacement: the wall recedes by the area-weighted mean depth around the
//! vertex, times the acceleration factor `f`. This is the standard way to make years of wear
//! fit in seconds of DEM: it assumes that the wear rate stays what it was over the interval
//! while the profile changes by `f` times as much, i.e. that the charge's motion changes
//! slowly with the profile.
//!
//! A step is refused when it would invert a triangle (its normal turning by 90 degrees or
//! more) or move a vertex by more than half its shortest edge (a step too coarse for the mesh:
//! triangles could fold into their neighbours).

use crate::Vec3;

/// Why a profile update is refused.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ProfileError {
    #[error(
        "the wear step would invert triangle {triangle} (its normal would turn by {degrees:.0} \
         degrees)"
    )]
    Inverted { triangle: usize, degrees: f64 },
    #[error(
        "the wear step would move vertex {vertex} by {m} m, more than half its shortest \
         edge ({e} m; the vertex furthest over that limit)",
        m = crate::base::format::sig(*.moved),
        e = crate::base::format::sig(*.edge)
    )]
    TooFar {
        vertex: usize,
        moved: f64,
        edge: f64,
    },
}

impl ProfileError {
    /// Half the largest acceleration factor that the vertex rule would accept for this step
    /// (the worst vertex's), for the message's fix; half of `factor` for an inversion.
    pub fn smaller_factor(&self, factor: f64) -> f64 {
        match self {
            ProfileError::TooFar { moved, edge, .. } => {
                factor * (0.5 * edge / moved).min(1.0) * 0.5
            }
            ProfileError::Inverted { .. } => factor * 0.5,
        }
    }
}

/// The per-vertex displacements `u_v` for the wear depths `depth` (per triangle, m) with the
/// triangles' normals pointing into the wall when `into` is +1 (-1: away from it), times
/// `factor`.
pub fn displacements(
    vertices: &[Vec3],
    indices: &[[u32; 3]],
    depth: &[f64],
    into: f64,
    factor: f64,
) -> Vec<Vec3> {
    let mut area = vec![0.0; vertices.len()];
    let mut worn = vec![0.0; vertices.len()];
    let mut normal = vec![Vec3::ZERO; vertices.len()];
    for (t, ids) in indices.iter().enumerate() {
        let [a, b, c] = ids.map(|k| vertices[k as usize]);
        let cross = (b - a).cross(c - a);
        let (a_t, n_t) = (0.5 * cross.length(), cross.normalize_or_zero() * into);
        for &k in ids {
            let k = k as usize;
            area[k] += a_t;
            worn[k] += a_t * depth[t];
            normal[k] += a_t * n_t;
        }
    }
    (0..vertices.len())
        .map(|k| {
            if area[k] == 0.0 || worn[k] == 0.0 {
                return Vec3::ZERO;
            }
            // Moving into the wall: along its normal when `into` says so.
            factor * (worn[k] / area[k]) * normal[k].normalize_or_zero()
        })
        .collect()
}

/// The vertices moved by `u`, checked: no triangle inverted, no vertex moved by more than half
/// its shortest edge.
pub fn apply(
    vertices: &[Vec3],
    indices: &[[u32; 3]],
    u: &[Vec3],
) -> Result<Vec<Vec3>, ProfileError> {
    let mut shortest = vec![f64::INFINITY; vertices.len()];
    for ids in indices {
        for (i, j) in [(0, 1), (1, 2), (2, 0)] {
            let (a, b) = (ids[i] as usize, ids[j] as usize);
            let l = (vertices[a] - vertices[b]).length();
            shortest[a] = shortest[a].min(l);
            shortest[b] = shortest[b].min(l);
        }
    }
    // The worst vertex, so that the fix's smaller factor suits every vertex.
    let worst = (0..u.len())
        .max_by(|&a, &b| (u[a].length() / shortest[a]).total_cmp(&(u[b].length() / shortest[b])));
    if let Some(k) = worst
        && u[k].length() > 0.5 * shortest[k]
    {
        return Err(ProfileError::TooFar {
            vertex: k,
            moved: u[k].length(),
            edge: shortest[k],
        });
    }
    let moved: Vec<Vec3> = vertices.iter().zip(u).map(|(v, d)| *v + *d).collect();
    for (t, ids) in indices.iter().enumerate() {
        let normal = |p: &[Vec3]| {
            let [a, b, c] = ids.map(|k| p[k as usize]);
            (b - a).cross(c - a).normalize_or_zero()
        };
        let cos = normal(vertices).dot(normal(&moved));
        if cos <= 0.0 {
            return Err(ProfileError::Inverted {
                triangle: t,
                degrees: cos.clamp(-1.0, 1.0).acos().to_degrees(),
            });
        }
    }
    Ok(moved)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A unit square in z = 0 split into two triangles, normals +z.
    fn square() -> (Vec<Vec3>, Vec<[u32; 3]>) {
        (
            vec![
                Vec3::new(0.0, 0.0, 0.0),
                Vec3::new(1.0, 0.0, 0.0),
                Vec3::new(1.0, 1.0, 0.0),
                Vec3::new(0.0, 1.0, 0.0),
            ],
            vec![[0, 1, 2], [0, 2, 3]],
        )
    }

    #[test]
    fn a_known_wear_field_moves_each_vertex_by_its_area_weighted_depth() {
        let (v, t) = square();
        // Depths 1 mm and 3 mm on the two triangles (equal areas); wall below (+z points out of
        // it, so into = -1), factor 10.
        let u = displacements(&v, &t, &[1e-3, 3e-3], -1.0, 10.0);
        // Vertices 0 and 2 touch both: mean 2 mm; vertex 1 only the first: 1 mm; 3 only the
        // second: 3 mm. All down (-z), times 10.
        let expected = [-20e-3, -10e-3, -20e-3, -30e-3];
        for (k, e) in expected.iter().enumerate() {
            assert_eq!(u[k], Vec3::new(0.0, 0.0, *e), "vertex {k}");
        }
        let moved = apply(&v, &t, &u).unwrap();
        assert_eq!(moved[3], Vec3::new(0.0, 1.0, -30e-3));
    }

    #[test]
    fn the_vertex_normal_is_area_weighted() {
        // Two faces at a right-angled crease along the y axis: in the x-y plane (area 1/2) and
        // the y-z plane (area 1), both worn 1 mm; the crease vertices move along
        // (1 x + 1/2 z) / |.| = (2, 0, 1) / sqrt 5, by the area-weighted depth (1 mm).
        let v = vec![
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(0.0, 0.0, 2.0),
        ];
        // Normals: (0,1,0)x(1,0,0) = -z for [0,1,2]; [0,3,1]: (0,0,2)x(0,1,0) = -2x -> -x.
        let t = vec![[0, 1, 2], [0, 3, 1]];
        let u = displacements(&v, &t, &[1e-3, 1e-3], -1.0, 1.0);
        let n = Vec3::new(2.0, 0.0, 1.0).normalize();
        for k in [0, 1] {
            assert!((u[k] - 1e-3 * n).length() < 1e-18, "{:?}", u[k]);
        }
        assert!((u[2] - Vec3::new(0.0, 0.0, 1e-3)).length() < 1e-18);
    }

    #[test]
    fn an_inverting_or_too_coarse_step_is_refused() {
        let (v, t) = square();
        // Vertex 1 pushed across the diagonal 0-2 turns triangle 0 over.
        let mut u = vec![Vec3::ZERO; 4];
        u[1] = Vec3::new(-0.45, 0.45, 0.0);
        // 0.64 m, more than half its shortest edge (1 m).
        assert!(matches!(
            apply(&v, &t, &u),
            Err(ProfileError::TooFar { vertex: 1, .. })
        ));
        // A flat triangle: vertex 1 is 0.02 from the opposite edge and 0.5 from the others;
        // moved 0.05 across that edge (well under half its edges), it turns the triangle over.
        let v = vec![
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(0.5, 0.02, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
        ];
        let u = vec![Vec3::ZERO, Vec3::new(0.0, -0.05, 0.0), Vec3::ZERO];
        let e = apply(&v, &[[0, 1, 2]], &u).unwrap_err();
        assert!(
            matches!(e, ProfileError::Inverted { triangle: 0, .. }),
            "{e}"
        );
        assert!(e.to_string().contains("180 degrees"), "{e}");
        assert_eq!(e.smaller_factor(8.0), 4.0);
    }
}

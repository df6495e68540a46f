//! Openings in mesh walls that particles can pass through (issue 40: an STL with a hole
//! passed `check` and the run lost beads through it). A boundary edge (an edge of one
//! triangle) is an opening's edge when it is not closed by another wall (its ends and midpoint
//! lie farther than the smallest sphere's radius from every other wall's surface) and a sphere
//! of that radius fits beside it: placed in the edge's triangle's plane just beyond the edge,
//! away from the triangle, it touches no wall, and marching on in that plane it meets a wall
//! again (the far side of the opening, not the open outside of a mesh's rim or of a crease, as
//! at a lifter's foot). A liner shell whose rims meet its end walls, a slit narrower than a
//! sphere, have none; a missing patch of triangles has one.

use super::mesh::Candidate;
use super::{Shape, ShapeHit, Wall};
use crate::Vec3;

/// An opening in the mesh walls.
#[derive(Clone, Debug, PartialEq)]
pub struct Hole {
    /// The walls around it (a gap in a shell opens its end walls' rims too).
    pub walls: Vec<usize>,
    /// The boundary edges beside which a sphere fits, joined at their ends.
    pub edges: usize,
    /// The largest distance between two of their ends, m.
    pub across: f64,
    /// The mean of their ends, world frame at the walls' current pose.
    pub at: Vec3,
}

/// How far beyond an edge, in radii, the probe sphere's centre lies: a hair more than one, so
/// that it does not touch the edge itself.
const PROBE: f64 = 1.01;

/// The most probe steps (of a radius each) taken beyond an edge to find the far side of an
/// opening.
const MAX_MARCH: f64 = 2000.0;

/// The openings of the mesh walls of `walls`, at their current pose, that a sphere of radius
/// `r_min` passes.
pub fn holes(walls: &[Wall], r_min: f64) -> Vec<Hole> {
    let edges = passages(walls, r_min);
    // Edges belong to one opening when they meet (their ends within a sphere's diameter) or
    // face each other across it (the march from one met the wall within a diameter of the
    // other): the two sides of a gap in a shell.
    let tolerance = 2.0 * r_min;
    let meet = |a: &Passage, b: &Passage| {
        let touching = a
            .ends
            .iter()
            .any(|p| b.ends.iter().any(|q| (*p - *q).length() <= tolerance));
        touching || to_segment(a.far, b.ends) <= tolerance || to_segment(b.far, a.ends) <= tolerance
    };
    let mut parent: Vec<usize> = (0..edges.len()).collect();
    for i in 0..edges.len() {
        for j in 0..i {
            if meet(&edges[i], &edges[j]) {
                let (a, b) = (root(&mut parent, i), root(&mut parent, j));
                parent[a.max(b)] = a.min(b);
            }
        }
    }
    let mut out: Vec<(usize, Vec<usize>)> = Vec::new();
    for i in 0..edges.len() {
        let r = root(&mut parent, i);
        match out.iter_mut().find(|(k, _)| *k == r) {
            Some((_, members)) => members.push(i),
            None => out.push((r, vec![i])),
        }
    }
    out.into_iter()
        .map(|(_, members)| {
            let ends: Vec<Vec3> = members.iter().flat_map(|&i| edges[i].ends).collect();
            let across = ends
                .iter()
                .flat_map(|p| ends.iter().map(move |q| (*p - *q).length()))
                .fold(0.0, f64::max);
            let mut around: Vec<usize> = members.iter().map(|&i| edges[i].wall).collect();
            around.sort_unstable();
            around.dedup();
            Hole {
                walls: around,
                edges: members.len(),
                across,
                at: ends.iter().fold(Vec3::ZERO, |s, p| s + *p) / ends.len() as f64,
            }
        })
        .collect()
}

/// The root of `i` in the union-find forest `parent`.
fn root(parent: &mut [usize], mut i: usize) -> usize {
    while parent[i] != i {
        parent[i] = parent[parent[i]];
        i = parent[i];
    }
    i
}

/// A boundary edge beside which a sphere fits.
struct Passage {
    wall: usize,
    /// Its ends, world frame.
    ends: [Vec3; 2],
    /// Where the march across the opening met a wall again.
    far: Vec3,
}

/// The distance from `x` to the segment `[a, b]`.
fn to_segment(x: Vec3, [a, b]: [Vec3; 2]) -> f64 {
    let ab = b - a;
    let t = ((x - a).dot(ab) / ab.length_squared().max(f64::MIN_POSITIVE)).clamp(0.0, 1.0);
    (a + t * ab - x).length()
}

/// The boundary edges of the mesh walls beside which a sphere of radius `r_min` fits.
fn passages(walls: &[Wall], r_min: f64) -> Vec<Passage> {
    let mut out = Vec::new();
    let mut scratch: (Vec<Candidate>, Vec<ShapeHit>) = (Vec::new(), Vec::new());
    for (w, wall) in walls.iter().enumerate() {
        let Shape::Mesh(mesh) = &wall.shape else {
            continue;
        };
        let world: Vec<Vec3> = mesh
            .vertices()
            .iter()
            .map(|&v| wall.pose().to_world(v))
            .collect();
        for [a, b, c] in mesh.boundary_edges() {
            let (p, q, o) = (world[a as usize], world[b as usize], world[c as usize]);
            let closed = [p, q, 0.5 * (p + q)].into_iter().all(|x| {
                walls
                    .iter()
                    .enumerate()
                    .any(|(k, other)| k != w && touches(other, x, r_min, &mut scratch))
            });
            if closed {
                continue;
            }
            let along = q - p;
            let mut away = along.cross(along.cross(o - p)).normalize_or_zero();
            if away.dot(o - p) > 0.0 {
                away = -away;
            }
            let mid = 0.5 * (p + q);
            let at = |s: f64| mid + s * r_min * away;
            let free =
                |x: Vec3, scratch: &mut _| !walls.iter().any(|o| touches(o, x, r_min, scratch));
            // Beyond the edge a sphere fits, and farther on the surface goes on (the far side
            // of the opening): not the open outside of a mesh's rim or crease.
            let reach = (mesh.info().size() / r_min).min(MAX_MARCH);
            if !free(at(PROBE), &mut scratch) {
                continue;
            }
            let far = (2..=reach as usize)
                .map(|k| at(PROBE * k as f64))
                .find(|&x| !free(x, &mut scratch));
            if let Some(far) = far {
                out.push(Passage {
                    wall: w,
                    ends: [p, q],
                    far,
                });
            }
        }
    }
    out
}

/// Whether world point `x` lies within `r` of `wall`'s surface: by its distance from a mesh
/// (a sphere centred on a mesh's surface has no contact direction), by a sphere's contacts
/// with an analytic shape.
fn touches(
    wall: &Wall,
    x: Vec3,
    r: f64,
    (candidates, hits): &mut (Vec<Candidate>, Vec<ShapeHit>),
) -> bool {
    if let Some(d) = wall.side(x) {
        return d.abs() <= r;
    }
    hits.clear();
    wall.shape
        .query(wall.pose().to_body(x), r, candidates, hits);
    !hits.is_empty()
}

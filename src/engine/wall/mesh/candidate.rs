//! The triangles within reach of a sphere before the contact rules reduce them, in a file of
//! their own so that every shape's query can take the scratch space for them
//! ([`crate::engine::wall::Geometry::query`]) without naming the mesh.

use crate::Vec3;

/// Feature of a triangle on which a closest point lies.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(in crate::engine::wall) enum Feature {
    Face(u32),
    Edge(u32),
    Vertex(u32),
}

/// A triangle within reach of a sphere, before reduction.
#[derive(Clone, Copy, Debug)]
pub struct Candidate {
    pub(in crate::engine::wall) triangle: u32,
    pub(in crate::engine::wall) feature: Feature,
    pub(in crate::engine::wall) point: Vec3,
    pub(in crate::engine::wall) distance: f64,
}

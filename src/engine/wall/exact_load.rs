//! A wall's load summed exactly, so that it does not depend on the order of the contacts,
//! the threads or the ranks (docs/parallel.md).

use crate::base::exact::ExactSum;

/// A wall's load ([`super::WallLoad`]) summed exactly: force and moment components, each
/// an [`ExactSum`].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ExactLoad {
    force: [ExactSum; 3],
    moment: [ExactSum; 3],
}

impl ExactLoad {
    /// Adds `f` to the force.
    #[inline]
    pub fn add_force(&mut self, f: glam::DVec3) {
        add3(&mut self.force, f);
    }

    /// Adds `m` to the moment.
    #[inline]
    pub fn add_moment(&mut self, m: glam::DVec3) {
        add3(&mut self.moment, m);
    }

    /// The six sums: force x, y, z, then moment x, y, z.
    pub fn components(&self) -> impl Iterator<Item = ExactSum> + '_ {
        self.force.iter().chain(&self.moment).cloned()
    }

    /// Empties the load (see [`ExactSum::clear`]).
    pub fn clear(&mut self) {
        self.force
            .iter_mut()
            .chain(&mut self.moment)
            .for_each(ExactSum::clear);
    }

    /// Adds another load's terms, exactly.
    pub fn merge(&mut self, other: &ExactLoad) {
        let pairs = self.force.iter_mut().zip(&other.force);
        pairs
            .chain(self.moment.iter_mut().zip(&other.moment))
            .for_each(|(a, b)| a.merge(b));
    }

    /// The force and moment, each component rounded once.
    pub fn value(&self) -> super::WallLoad {
        let v = |s: &[ExactSum; 3]| glam::DVec3::new(s[0].value(), s[1].value(), s[2].value());
        super::WallLoad {
            force: v(&self.force),
            moment: v(&self.moment),
        }
    }
}

#[inline]
fn add3(s: &mut [ExactSum; 3], v: glam::DVec3) {
    s[0].add(v.x);
    s[1].add(v.y);
    s[2].add(v.z);
}

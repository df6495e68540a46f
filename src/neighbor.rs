//! Neighbour search: linked cells building a half Verlet list with a skin (SPEC section 8).
//!
//! The list holds every pair `i < j` with `|x_i - x_j| < R_i + R_j + skin` at build time, rows
//! sorted by `j`. It stays valid until some sphere has moved more than half the skin since the
//! build, so two spheres cannot have closed a gap of `skin` unseen. Rows sorted by `j` make the
//! order in which contact forces are summed independent of the cell size and the skin, so
//! results do not depend on them at all (not just to round-off).

use crate::Vec3;

/// Tuning of the neighbour search.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NeighborSettings {
    /// Verlet skin in m.
    pub skin: f64,
    /// Cell edge in m; `None` for the smallest valid size, `2 R_max + skin`.
    pub cell_size: Option<f64>,
}

/// A half Verlet list in compressed-row form, plus the previous build (for carrying contact
/// history over a rebuild).
#[derive(Clone, Debug)]
pub struct NeighborList {
    settings: NeighborSettings,
    row_start: Vec<u32>,
    partner: Vec<u32>,
    /// The owner `i` of each pair slot.
    owner: Vec<u32>,
    previous_row_start: Vec<u32>,
    previous_partner: Vec<u32>,
    /// The transpose: for each sphere, the pair slots in which it is the partner `j`, in
    /// ascending order of `i` (compressed rows).
    incoming_start: Vec<u32>,
    incoming_slot: Vec<u32>,
    position_at_build: Vec<Vec3>,
    builds: u64,
    // Linked-cell scratch, kept to avoid allocating at each build.
    cell_of: Vec<u32>,
    cell_start: Vec<u32>,
    cell_members: Vec<u32>,
    cell_fill: Vec<u32>,
}

impl NeighborList {
    pub fn new(settings: NeighborSettings) -> Self {
        Self {
            settings,
            row_start: vec![0],
            partner: Vec::new(),
            owner: Vec::new(),
            previous_row_start: vec![0],
            previous_partner: Vec::new(),
            incoming_start: vec![0],
            incoming_slot: Vec::new(),
            position_at_build: Vec::new(),
            builds: 0,
            cell_of: Vec::new(),
            cell_start: Vec::new(),
            cell_members: Vec::new(),
            cell_fill: Vec::new(),
        }
    }

    pub fn settings(&self) -> &NeighborSettings {
        &self.settings
    }

    /// Number of builds so far.
    pub fn builds(&self) -> u64 {
        self.builds
    }

    /// Number of pairs in the list.
    pub fn len(&self) -> usize {
        self.partner.len()
    }

    pub fn is_empty(&self) -> bool {
        self.partner.is_empty()
    }

    /// Row of sphere `i`: the partners `j > i` and the index of the first pair.
    #[inline(always)]
    pub fn row(&self, i: usize) -> (usize, &[u32]) {
        let (a, b) = (self.row_start[i] as usize, self.row_start[i + 1] as usize);
        (a, &self.partner[a..b])
    }

    /// Owner `i` and partner `j` of every pair slot.
    pub fn slots(&self) -> (&[u32], &[u32]) {
        (&self.owner, &self.partner)
    }

    /// The pair slots in which sphere `j` is the partner, in ascending order of the owner.
    #[inline(always)]
    pub fn incoming(&self, j: usize) -> &[u32] {
        &self.incoming_slot[self.incoming_start[j] as usize..self.incoming_start[j + 1] as usize]
    }

    /// The pair slots of row `i` (those in which `i` is the owner).
    #[inline(always)]
    pub fn row_slots(&self, i: usize) -> std::ops::Range<usize> {
        self.row_start[i] as usize..self.row_start[i + 1] as usize
    }

    /// Number of rows (spheres at the last build).
    pub fn rows(&self) -> usize {
        self.row_start.len() - 1
    }

    /// Whether a sphere has moved more than half the skin since the last build, or the number
    /// of spheres changed.
    pub fn needs_rebuild(&self, position: &[Vec3]) -> bool {
        if position.len() != self.position_at_build.len() || self.builds == 0 {
            return true;
        }
        let limit = 0.25 * self.settings.skin * self.settings.skin;
        position
            .iter()
            .zip(&self.position_at_build)
            .any(|(x, x0)| (*x - *x0).length_squared() > limit)
    }

    /// Rebuilds the list with linked cells. The previous list is kept for
    /// [`NeighborList::carry_over`].
    pub fn build(&mut self, position: &[Vec3], radius: &[f64]) {
        let n = position.len();
        std::mem::swap(&mut self.row_start, &mut self.previous_row_start);
        std::mem::swap(&mut self.partner, &mut self.previous_partner);
        self.row_start.clear();
        self.partner.clear();
        self.owner.clear();
        self.position_at_build.clear();
        self.position_at_build.extend_from_slice(position);
        self.builds += 1;
        self.row_start.push(0);
        if n == 0 {
            self.incoming_start.clear();
            self.incoming_start.push(0);
            self.incoming_slot.clear();
            return;
        }
        let skin = self.settings.skin;
        let r_max = radius.iter().copied().fold(0.0, f64::max);
        let mut cell = self
            .settings
            .cell_size
            .unwrap_or(0.0)
            .max(2.0 * r_max + skin);
        let (mut lo, mut hi) = (position[0], position[0]);
        for x in position {
            lo = lo.min(*x);
            hi = hi.max(*x);
        }
        // Keep the grid at most a few cells per sphere, whatever the extent (a stray sphere far
        // away coarsens the grid instead of exhausting memory).
        let max_cells = (8 * n + 64) as f64;
        let dims = |cell: f64| -> [usize; 3] {
            let e = (hi - lo) / cell;
            [e.x as usize + 1, e.y as usize + 1, e.z as usize + 1]
        };
        while {
            let d = dims(cell);
            (d[0] as f64) * (d[1] as f64) * (d[2] as f64) > max_cells
        } {
            cell *= 1.5;
        }
        let d = dims(cell);
        let n_cells = d[0] * d[1] * d[2];
        let inv = 1.0 / cell;
        let coord = |x: Vec3| -> [usize; 3] {
            let c = (x - lo) * inv;
            [
                (c.x as usize).min(d[0] - 1),
                (c.y as usize).min(d[1] - 1),
                (c.z as usize).min(d[2] - 1),
            ]
        };
        let index = |c: [usize; 3]| c[0] + d[0] * (c[1] + d[1] * c[2]);
        // Counting sort of spheres into cells.
        self.cell_of.clear();
        self.cell_of
            .extend(position.iter().map(|x| index(coord(*x)) as u32));
        self.cell_start.clear();
        self.cell_start.resize(n_cells + 1, 0);
        for &c in &self.cell_of {
            self.cell_start[c as usize + 1] += 1;
        }
        for k in 0..n_cells {
            self.cell_start[k + 1] += self.cell_start[k];
        }
        self.cell_members.clear();
        self.cell_members.resize(n, 0);
        self.cell_fill.clear();
        self.cell_fill.extend_from_slice(&self.cell_start);
        for (i, &c) in self.cell_of.iter().enumerate() {
            let slot = &mut self.cell_fill[c as usize];
            self.cell_members[*slot as usize] = i as u32;
            *slot += 1;
        }
        for i in 0..n {
            let row_begin = self.partner.len();
            let xi = position[i];
            let c = coord(xi);
            for cz in c[2].saturating_sub(1)..=(c[2] + 1).min(d[2] - 1) {
                for cy in c[1].saturating_sub(1)..=(c[1] + 1).min(d[1] - 1) {
                    for cx in c[0].saturating_sub(1)..=(c[0] + 1).min(d[0] - 1) {
                        let k = index([cx, cy, cz]);
                        let members = &self.cell_members
                            [self.cell_start[k] as usize..self.cell_start[k + 1] as usize];
                        for &j in members {
                            let j = j as usize;
                            if j <= i {
                                continue;
                            }
                            let cutoff = radius[i] + radius[j] + skin;
                            if (position[j] - xi).length_squared() < cutoff * cutoff {
                                self.partner.push(j as u32);
                            }
                        }
                    }
                }
            }
            self.partner[row_begin..].sort_unstable();
            self.row_start.push(self.partner.len() as u32);
            self.owner.resize(self.partner.len(), i as u32);
        }
        // The transpose, by counting sort on the partner; slots are visited in ascending
        // order, so each sphere's incoming slots are in ascending order of their owner.
        self.incoming_start.clear();
        self.incoming_start.resize(n + 1, 0);
        for &j in &self.partner {
            self.incoming_start[j as usize + 1] += 1;
        }
        for k in 0..n {
            self.incoming_start[k + 1] += self.incoming_start[k];
        }
        self.incoming_slot.clear();
        self.incoming_slot.resize(self.partner.len(), 0);
        self.cell_fill.clear();
        self.cell_fill.extend_from_slice(&self.incoming_start[..n]);
        for (slot, &j) in self.partner.iter().enumerate() {
            let at = &mut self.cell_fill[j as usize];
            self.incoming_slot[*at as usize] = slot as u32;
            *at += 1;
        }
    }

    /// Carries per-pair values (contact histories) from the previous build to this one:
    /// `new[k]` receives `old[k_old]` where pair `k` of this build is pair `k_old` of the last,
    /// and `S::default()` for pairs new to the list. Pairs that left the list were further
    /// apart than `R_i + R_j`, so no contact's history is lost.
    pub fn carry_over<S: Copy + Default>(&self, old: &[S], new: &mut Vec<S>) {
        new.clear();
        new.resize(self.partner.len(), S::default());
        let old_rows = self.previous_row_start.len() - 1;
        for i in 0..self.rows().min(old_rows) {
            let (a0, a1) = (
                self.previous_row_start[i] as usize,
                self.previous_row_start[i + 1] as usize,
            );
            let (b0, b1) = (self.row_start[i] as usize, self.row_start[i + 1] as usize);
            let (mut a, mut b) = (a0, b0);
            while a < a1 && b < b1 {
                let (ja, jb) = (self.previous_partner[a], self.partner[b]);
                if ja == jb {
                    new[b] = old[a];
                    a += 1;
                    b += 1;
                } else if ja < jb {
                    a += 1;
                } else {
                    b += 1;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;

    fn brute_force(position: &[Vec3], radius: &[f64], skin: f64) -> Vec<(usize, usize)> {
        let mut pairs = Vec::new();
        for i in 0..position.len() {
            for j in i + 1..position.len() {
                let c = radius[i] + radius[j] + skin;
                if (position[i] - position[j]).length_squared() < c * c {
                    pairs.push((i, j));
                }
            }
        }
        pairs
    }

    #[test]
    fn linked_cells_find_exactly_the_brute_force_pairs() {
        let mut rng = Rng::new(3);
        let n = 400;
        let position: Vec<Vec3> = (0..n)
            .map(|_| Vec3::new(rng.uniform(), rng.uniform(), rng.uniform() * 0.3))
            .collect();
        let radius: Vec<f64> = (0..n).map(|_| rng.range(0.01, 0.03)).collect();
        for (skin, cell) in [(0.005, None), (0.02, Some(0.2)), (0.0, Some(0.07))] {
            let mut list = NeighborList::new(NeighborSettings {
                skin,
                cell_size: cell,
            });
            list.build(&position, &radius);
            let mut found = Vec::new();
            for i in 0..n {
                let (_, row) = list.row(i);
                found.extend(row.iter().map(|&j| (i, j as usize)));
            }
            assert_eq!(found, brute_force(&position, &radius, skin));
        }
    }

    #[test]
    fn carry_over_keeps_values_of_surviving_pairs() {
        let position = vec![Vec3::ZERO, Vec3::X * 0.015, Vec3::X * 0.03];
        let radius = vec![0.01; 3];
        let mut list = NeighborList::new(NeighborSettings {
            skin: 0.001,
            cell_size: None,
        });
        list.build(&position, &radius);
        assert_eq!(list.len(), 2); // (0,1), (1,2); (0,2) is 0.03 > 0.021 apart
        let old = vec![7u32, 9u32];
        // Move sphere 2 away and sphere 0 closer to 2 so that (1,2) leaves, (0,1) stays.
        let moved = vec![Vec3::X * 0.004, Vec3::X * 0.015, Vec3::X * 0.05];
        list.build(&moved, &radius);
        let mut new = Vec::new();
        list.carry_over(&old, &mut new);
        assert_eq!(new, vec![7u32]);
    }
}

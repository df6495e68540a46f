//! Named regions that observers count in (EDEM's selection bins): a box, a sector of a
//! cylinder (a drum's toe or shoulder), or the cells of a grid, read from a plug-in section's
//! `regions = [...]` key ([`read`]).

use crate::Vec3;
use crate::base::case_errors::KeySeg;
use crate::base::section::Section;

/// What each entry of a `regions` list is, for the docs.
pub const WHAT: &str = "regions: `{ name, kind = \"box\", min, max }`; `{ name, kind = \
    \"sector\", centre, axis, radius = [inner, outer], angle = [from, to], length }` (angles in \
    degrees about `axis`, counter-clockwise, from `zero`, by default straight down); or `{ name, \
    kind = \"grid\", min, max, cells = [nx, ny, nz] }` (a box region per cell, named \
    `name[i][j][k]`; the cells share no point: a point on a face between two is in the \
    upper one)";

/// A named region.
#[derive(Clone, Debug, PartialEq)]
pub struct Zone {
    pub name: String,
    shape: Shape,
    /// For a cell of a grid: its indices `[i, j, k]` and the grid's cell counts.
    cell: Option<([usize; 3], [usize; 3])>,
}

/// The regions of a section, in their order, with an index that finds the cells of a grid
/// that hold a point without testing every cell.
#[derive(Clone, Debug, PartialEq)]
pub struct Zones {
    list: Vec<Zone>,
    /// The regions that are not grid cells.
    singles: Vec<usize>,
    grids: Vec<Grid>,
}

/// A grid's cells in a [`Zones`] list: the first's index, the cells' counts, and along each
/// axis the `n + 1` faces, read from the cells' own corners (so that finding a cell agrees
/// with the cells' tests to the bit).
#[derive(Clone, Debug, PartialEq)]
struct Grid {
    first: usize,
    n: [usize; 3],
    faces: [Vec<f64>; 3],
}

impl std::ops::Deref for Zones {
    type Target = [Zone];
    fn deref(&self) -> &[Zone] {
        &self.list
    }
}

impl Zones {
    fn new(list: Vec<Zone>) -> Self {
        let mut singles = Vec::new();
        let mut grids = Vec::new();
        for (z, zone) in list.iter().enumerate() {
            match (&zone.cell, &zone.shape) {
                (None, _) => singles.push(z),
                (Some(([0, 0, 0], n)), Shape::Box { .. }) => grids.push(Grid::of(&list, z, *n)),
                _ => {}
            }
        }
        Self {
            list,
            singles,
            grids,
        }
    }

    /// Calls `f` with the index of every region that holds `x` ([`Zone::contains`]): each
    /// region that is not a grid's is tested, and of a grid the one cell whose faces bound
    /// the point along each axis ([`Grid::cell_of`]), which its own test confirms.
    pub fn each_holding(&self, x: Vec3, mut f: impl FnMut(usize)) {
        for &z in &self.singles {
            if self.list[z].contains(x) {
                f(z);
            }
        }
        for g in &self.grids {
            if let Some(z) = g.cell_of(x).map(|c| g.first + c)
                && self.list[z].contains(x)
            {
                f(z);
            }
        }
    }
}

impl Grid {
    /// The grid whose cells start at `list[first]`, `n` along each axis (`k` fastest).
    fn of(list: &[Zone], first: usize, n: [usize; 3]) -> Self {
        let stride = [n[1] * n[2], n[2], 1];
        let faces = std::array::from_fn(|a| {
            (0..=n[a])
                .map(|i| match &list[first + stride[a] * i.min(n[a] - 1)].shape {
                    Shape::Box { min, .. } if i < n[a] => min[a],
                    Shape::Box { max, .. } => max[a],
                    Shape::Sector { .. } => f64::NAN,
                })
                .collect()
        });
        Self { first, n, faces }
    }

    /// The one cell of the grid that can hold `x`, as its index from the first (`None` when
    /// `x` is far outside): along each axis the cell between whose faces `x` lies, from the
    /// quotient and corrected by a cell where round-off put it next door. The cell's own test
    /// ([`Zone::contains`]) says whether it does hold `x`.
    fn cell_of(&self, x: Vec3) -> Option<usize> {
        let mut index = [0usize; 3];
        for (a, slot) in index.iter_mut().enumerate() {
            let (n, faces) = (self.n[a], &self.faces[a]);
            let q = ((x[a] - faces[0]) / (faces[n] - faces[0]) * n as f64).floor();
            if !(q.is_finite() && q > -1.0 && q < n as f64 + 1.0) {
                return None;
            }
            let mut c = (q.max(0.0) as usize).min(n - 1);
            if c > 0 && x[a] < faces[c] {
                c -= 1;
            } else if c + 1 < n && x[a] >= faces[c + 1] {
                c += 1;
            }
            *slot = c;
        }
        Some((index[0] * self.n[1] + index[1]) * self.n[2] + index[2])
    }
}

#[derive(Clone, Debug, PartialEq)]
enum Shape {
    Box {
        min: Vec3,
        max: Vec3,
    },
    Sector {
        centre: Vec3,
        /// Unit axis, and two unit vectors across it: `zero` (angle 0) and `axis x zero`.
        axis: Vec3,
        zero: Vec3,
        across: Vec3,
        radius: (f64, f64),
        /// Start and extent of the angle, radians.
        from: f64,
        span: f64,
        half_length: f64,
    },
}

impl Zone {
    /// Whether the point `x` lies in the region (a point on its boundary does, except on a
    /// grid cell's upper face inside the grid: that point is the next cell's, so that the
    /// cells of a grid share none).
    pub fn contains(&self, x: Vec3) -> bool {
        match &self.shape {
            Shape::Box { min, max } => {
                let below_max = match self.cell {
                    None => x.cmple(*max).all(),
                    Some((ijk, n)) => {
                        (0..3).all(|a| x[a] < max[a] || (ijk[a] + 1 == n[a] && x[a] == max[a]))
                    }
                };
                x.cmpge(*min).all() && below_max
            }
            Shape::Sector {
                centre,
                axis,
                zero,
                across,
                radius,
                from,
                span,
                half_length,
            } => {
                let d = x - *centre;
                let along = d.dot(*axis);
                let (u, v) = (d.dot(*zero), d.dot(*across));
                let r = u.hypot(v);
                let turned = (v.atan2(u) - from).rem_euclid(std::f64::consts::TAU);
                along.abs() <= *half_length
                    && r >= radius.0
                    && r <= radius.1
                    && (turned <= *span || *span >= std::f64::consts::TAU)
            }
        }
    }

    /// Its volume, m^3 (the tests check that a grid's cells fill its region).
    #[cfg(test)]
    fn volume(&self) -> f64 {
        match &self.shape {
            Shape::Box { min, max } => (*max - *min).element_product(),
            Shape::Sector {
                radius,
                span,
                half_length,
                ..
            } => 0.5 * span * (radius.1 * radius.1 - radius.0 * radius.0) * 2.0 * half_length,
        }
    }
}

/// One entry of the list, with where it is for messages.
struct Entry<'s, 'a> {
    section: &'s mut Section<'a>,
    table: &'a toml::Table,
    path: Vec<KeySeg>,
}

impl Entry<'_, '_> {
    fn problem(&mut self, key: &str, message: String, fix: &str) {
        let mut path = self.path.clone();
        path.push(KeySeg::Key(key.into()));
        self.section.problem(&path, message, fix);
    }

    fn number(&mut self, key: &str) -> Option<f64> {
        match self.table.get(key) {
            Some(toml::Value::Float(x)) if x.is_finite() => Some(*x),
            Some(toml::Value::Integer(i)) => Some(*i as f64),
            _ => {
                self.problem(key, format!("`{key}` must be a number"), "give it in m");
                None
            }
        }
    }

    /// `N` numbers.
    fn numbers<const N: usize>(&mut self, key: &str, fix: &str) -> Option<[f64; N]> {
        let list = self.table.get(key).and_then(|v| v.as_array());
        let got: Option<Vec<f64>> = list.map(|a| {
            a.iter()
                .filter_map(|v| v.as_float().or(v.as_integer().map(|i| i as f64)))
                .filter(|x| x.is_finite())
                .collect()
        });
        match got.and_then(|v| <[f64; N]>::try_from(v).ok()) {
            Some(a) if list.is_some_and(|l| l.len() == N) => Some(a),
            _ => {
                self.problem(key, format!("`{key}` must be a list of {N} numbers"), fix);
                None
            }
        }
    }

    fn vector(&mut self, key: &str) -> Option<Vec3> {
        self.numbers::<3>(key, "give [x, y, z]")
            .map(Vec3::from_array)
    }

    /// Every key of the entry is one of `known`.
    fn only(&mut self, known: &[&str]) -> bool {
        let table = self.table;
        let mut ok = true;
        for key in table.keys().filter(|k| !known.contains(&k.as_str())) {
            let kind = table.get("kind").and_then(|v| v.as_str()).unwrap_or("");
            self.problem(
                key,
                format!("a {kind} region has no key `{key}`"),
                &format!("use the keys {known:?}"),
            );
            ok = false;
        }
        ok
    }
}

/// The regions under `key` of `section` (a list of tables, as [`WHAT`] says); `gravity` gives
/// a sector's default zero angle (straight down). `None`, with the problems in `section`,
/// when any is wrong.
pub fn read(section: &mut Section<'_>, key: &str, gravity: Vec3) -> Option<Zones> {
    let tables = section.tables(key)?;
    let mut zones: Vec<Zone> = Vec::new();
    let mut ok = true;
    for (i, table) in tables.into_iter().enumerate() {
        let mut entry = Entry {
            section,
            table,
            path: vec![KeySeg::Key(key.into()), KeySeg::Index(i)],
        };
        match one(&mut entry, gravity) {
            Some(z) => zones.extend(z),
            None => ok = false,
        }
    }
    let mut names = std::collections::HashSet::new();
    for z in &zones {
        if !names.insert(z.name.as_str()) {
            section.problem(
                &[KeySeg::Key(key.into())],
                format!("two regions are named \"{}\"", z.name),
                "give each region its own name",
            );
            ok = false;
        }
    }
    if zones.is_empty() && ok {
        section.problem(
            &[KeySeg::Key(key.into())],
            "the list of regions is empty",
            "add a region",
        );
        ok = false;
    }
    ok.then(|| Zones::new(zones))
}

/// The regions of one entry (one, or a grid's cells).
fn one(e: &mut Entry<'_, '_>, gravity: Vec3) -> Option<Vec<Zone>> {
    let name = match e.table.get("name").and_then(|v| v.as_str()) {
        Some(n) if !n.is_empty() => n.to_string(),
        _ => {
            e.problem(
                "name",
                "a region needs a name".into(),
                "add `name = \"toe\"`",
            );
            return None;
        }
    };
    match e.table.get("kind").and_then(|v| v.as_str()) {
        Some("box") => {
            let ok = e.only(&["name", "kind", "min", "max"]);
            let (min, max) = corners(e)?;
            ok.then(|| {
                vec![Zone {
                    name,
                    shape: Shape::Box { min, max },
                    cell: None,
                }]
            })
        }
        Some("grid") => grid(e, name),
        Some("sector") => sector(e, name, gravity).map(|z| vec![z]),
        other => {
            let got = other.map_or("nothing".to_string(), |k| format!("\"{k}\""));
            e.problem(
                "kind",
                format!("a region's kind must be \"box\", \"sector\" or \"grid\", got {got}"),
                "give `kind = \"box\"` (or \"sector\", \"grid\")",
            );
            None
        }
    }
}

/// A box's `min` and `max`, `max` above `min` on every axis.
fn corners(e: &mut Entry<'_, '_>) -> Option<(Vec3, Vec3)> {
    let (min, max) = (e.vector("min"), e.vector("max"));
    let (min, max) = (min?, max?);
    if !min.cmplt(max).all() {
        e.problem(
            "max",
            format!("max {max} must exceed min {min} on every axis"),
            "swap or correct the corners",
        );
        return None;
    }
    Some((min, max))
}

/// The most cells a grid may have.
const MAX_CELLS: usize = 100_000;

/// A grid's cells, named `name[i][j][k]`.
fn grid(e: &mut Entry<'_, '_>, name: String) -> Option<Vec<Zone>> {
    let ok = e.only(&["name", "kind", "min", "max", "cells"]);
    let corners = corners(e);
    let cells = e.numbers::<3>("cells", "give [nx, ny, nz], whole numbers >= 1");
    let (min, max) = corners?;
    let cells = cells?;
    if !cells
        .iter()
        .all(|&c| c >= 1.0 && c.fract() == 0.0 && c <= 1000.0)
    {
        e.problem(
            "cells",
            format!("cells must be whole numbers from 1 to 1000, got {cells:?}"),
            "give [nx, ny, nz]",
        );
        return None;
    }
    let n = cells.map(|c| c as usize);
    if n.iter().product::<usize>() > MAX_CELLS {
        e.problem(
            "cells",
            format!(
                "a grid of {} cells: at most {MAX_CELLS} (each cell is a region with its own rows \
                 and histograms)",
                n.iter().product::<usize>()
            ),
            "use fewer, larger cells",
        );
        return None;
    }
    let size = (max - min) / Vec3::from_array(cells);
    ok.then(|| grid_cells(&name, min, size, n))
}

/// The cells of a grid named `name` from corner `min`, of `size`, `n` along each axis, in the
/// order [`Zones`] indexes them (`k` fastest). A cell's upper corner is computed as the next
/// cell's lower one, so that the cells meet without a gap or an overlap of round-off.
fn grid_cells(name: &str, min: Vec3, size: Vec3, n: [usize; 3]) -> Vec<Zone> {
    let mut zones = Vec::with_capacity(n[0] * n[1] * n[2]);
    let corner =
        |i: usize, j: usize, k: usize| min + size * Vec3::new(i as f64, j as f64, k as f64);
    for i in 0..n[0] {
        for j in 0..n[1] {
            for k in 0..n[2] {
                zones.push(Zone {
                    name: format!("{name}[{i}][{j}][{k}]"),
                    shape: Shape::Box {
                        min: corner(i, j, k),
                        max: corner(i + 1, j + 1, k + 1),
                    },
                    cell: Some(([i, j, k], n)),
                });
            }
        }
    }
    zones
}

/// A sector of a cylinder.
fn sector(e: &mut Entry<'_, '_>, name: String, gravity: Vec3) -> Option<Zone> {
    let known = [
        "name", "kind", "centre", "axis", "radius", "angle", "length", "zero",
    ];
    let ok = e.only(&known);
    let centre = e.vector("centre");
    let axis = e.vector("axis").and_then(|a| {
        let unit = a.normalize_or_zero();
        if unit == Vec3::ZERO {
            e.problem("axis", "the axis has no length".into(), "give a direction");
        }
        (unit != Vec3::ZERO).then_some(unit)
    });
    let radius = e.numbers::<2>("radius", "give [inner, outer] in m, 0 <= inner < outer");
    let angle = e.numbers::<2>("angle", "give [from, to] in degrees, to after from");
    let length = e.number("length");
    let axis = axis?;
    let down = match e.table.get("zero") {
        Some(_) => e.vector("zero")?,
        None => gravity,
    };
    let zero = (down - axis * down.dot(axis)).normalize_or_zero();
    if zero == Vec3::ZERO {
        e.problem(
            "zero",
            "no direction across the axis gives the zero angle (gravity is along the axis or \
             zero)"
                .into(),
            "give `zero = [x, y, z]`, a direction across the axis",
        );
        return None;
    }
    let ([r0, r1], [a0, a1], length, centre) = (radius?, angle?, length?, centre?);
    if !(0.0 <= r0 && r0 < r1) {
        let message = format!("radius [{r0}, {r1}] must be [inner, outer], 0 <= inner < outer");
        e.problem("radius", message, "give [inner, outer] in m");
        return None;
    }
    if !(a0 < a1 && a1 - a0 <= 360.0) {
        let message = format!("angle [{a0}, {a1}] must run forward, by at most 360 degrees");
        e.problem("angle", message, "give [from, to] in degrees, from < to");
        return None;
    }
    if length <= 0.0 {
        let message = format!("length must be > 0, got {length}");
        e.problem(
            "length",
            message,
            "give the sector's length along the axis, m",
        );
        return None;
    }
    ok.then(|| Zone {
        name,
        shape: Shape::Sector {
            centre,
            axis,
            zero,
            across: axis.cross(zero),
            radius: (r0, r1),
            from: a0.to_radians(),
            span: (a1 - a0).to_radians(),
            half_length: 0.5 * length,
        },
        cell: None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sector(from: f64, to: f64) -> Zone {
        Zone {
            name: "s".into(),
            shape: Shape::Sector {
                centre: Vec3::ZERO,
                axis: Vec3::Z,
                zero: -Vec3::Y,
                across: Vec3::Z.cross(-Vec3::Y),
                radius: (0.5, 1.0),
                from: f64::to_radians(from),
                span: f64::to_radians(to - from),
                half_length: 0.1,
            },
            cell: None,
        }
    }

    #[test]
    fn a_sector_holds_the_points_of_its_angles_radii_and_length() {
        // Zero straight down (-y), counter-clockwise about +z: 90 degrees is +x.
        let s = sector(45.0, 135.0);
        assert!(s.contains(Vec3::new(0.75, 0.0, 0.0)));
        assert!(!s.contains(Vec3::new(-0.75, 0.0, 0.0)));
        assert!(!s.contains(Vec3::new(0.0, -0.75, 0.0)));
        assert!(
            !s.contains(Vec3::new(0.3, 0.0, 0.0)),
            "inside the inner radius"
        );
        assert!(!s.contains(Vec3::new(0.75, 0.0, 0.2)), "past the length");
        // Across angle 0: from 300 to 400 degrees holds 330 and 20.
        let wrap = sector(300.0, 400.0);
        let at = |deg: f64| {
            let a = f64::to_radians(deg);
            Vec3::new(0.75 * a.sin(), -0.75 * a.cos(), 0.0)
        };
        assert!(wrap.contains(at(330.0)) && wrap.contains(at(20.0)));
        assert!(!wrap.contains(at(180.0)) && !wrap.contains(at(60.0)));
        // Volume: a quarter of the annulus times the length.
        let v = 0.25 * std::f64::consts::PI * (1.0 - 0.25) * 0.2;
        assert!((s.volume() - v).abs() < 1e-15 * v);
    }

    #[test]
    fn the_index_finds_the_cell_of_a_point_on_each_face_of_a_fine_grid() {
        // 1000 cells of 0.3 mm along y (a size that is not a binary fraction): each face, and
        // one ulp either side, found in the cell whose own test holds it, at a centre's x.
        let (min, size) = (Vec3::new(0.0, -0.1, -0.1), Vec3::new(0.001, 0.0003, 0.2));
        let list = grid_cells("fine", min, size, [100, 1000, 1]);
        let zones = Zones::new(list.clone());
        let column: Vec<usize> = (0..1000).collect(); // i = 0, k = 0: cell j is list[j]
        for j in 0..=1000 {
            let face = min.y + size.y * j as f64;
            for y in [face.next_down(), face, face.next_up()] {
                let x = Vec3::new(0.0005, y, 0.0);
                let mut found = Vec::new();
                zones.each_holding(x, |z| found.push(z));
                let all: Vec<usize> = column
                    .iter()
                    .copied()
                    .filter(|&z| list[z].contains(x))
                    .collect();
                assert_eq!(found, all, "at y = {y:e}");
            }
        }
        // The lanes of tests/regions.rs: y = 0.05 is in one cell.
        let mut found = Vec::new();
        zones.each_holding(Vec3::new(0.0005, 0.05, 0.0), |z| found.push(z));
        assert_eq!(found.len(), 1);
    }

    #[test]
    fn the_index_finds_the_regions_that_testing_each_finds() {
        // Two grids (one of a single layer) around a sector, on points of a lattice of half
        // cells that covers every face, edge and corner of the cells and the points outside;
        // the second implementation is the test of every region.
        let mut list = vec![sector(0.0, 270.0)];
        let mut grids = Vec::new();
        for (min, size, n) in [
            (
                Vec3::new(-0.3, -0.2, -0.1),
                Vec3::new(0.1, 0.2, 0.3),
                [4, 3, 2],
            ),
            (
                Vec3::new(0.05, 0.0, 0.0),
                Vec3::new(0.25, 0.25, 1.0),
                [3, 2, 1],
            ),
        ] {
            let cells = list.len()..list.len() + n[0] * n[1] * n[2];
            let max = min + size * Vec3::new(n[0] as f64, n[1] as f64, n[2] as f64);
            grids.push((cells, min, max));
            list.extend(grid_cells("g", min, size, n));
        }
        let zones = Zones::new(list.clone());
        let (mut checked, mut shared) = (0, 0);
        for a in -4..=14 {
            for b in -4..=10 {
                for c in -3..=8 {
                    let x = Vec3::new(
                        -0.3 + 0.05 * a as f64,
                        -0.2 + 0.1 * b as f64,
                        -0.1 + 0.15 * c as f64,
                    );
                    let mut found = Vec::new();
                    zones.each_holding(x, |z| found.push(z));
                    found.sort_unstable();
                    let all: Vec<usize> =
                        (0..list.len()).filter(|&z| list[z].contains(x)).collect();
                    assert_eq!(found, all, "at {x}");
                    checked += all.len();
                    for (cells, min, max) in &grids {
                        let inside = x.cmpge(*min).all() && x.cmple(*max).all();
                        let holding = all.iter().filter(|z| cells.contains(z)).count();
                        assert_eq!(holding, inside as usize, "cells of a grid holding {x}");
                        // Where closed boxes would overlap: a face, edge or corner inside.
                        let closed = cells.clone().filter(|&z| match &list[z].shape {
                            Shape::Box { min, max } => x.cmpge(*min).all() && x.cmple(*max).all(),
                            Shape::Sector { .. } => false,
                        });
                        shared += (closed.count() > 1) as usize;
                    }
                }
            }
        }
        // And a point one ulp either side of each face of the first grid along x (y and z
        // inside a cell), where the quotient and the faces' round-off may disagree.
        let (min, size) = (Vec3::new(-0.3, -0.2, -0.1), Vec3::new(0.1, 0.2, 0.3));
        for i in 0..=4 {
            let face = min.x + size.x * i as f64;
            for x in [face.next_down(), face, face.next_up()] {
                let x = Vec3::new(x, -0.15, 0.0);
                let mut found = Vec::new();
                zones.each_holding(x, |z| found.push(z));
                found.sort_unstable();
                let all: Vec<usize> = (0..list.len()).filter(|&z| list[z].contains(x)).collect();
                assert_eq!(found, all, "at {x:?}");
                let inside = (-0.3..=min.x + size.x * 4.0).contains(&x.x);
                assert_eq!(all.len(), inside as usize, "at {x:?}");
            }
        }
        // The lattice reaches the faces, edges and corners between cells, where each point
        // is still in one cell only.
        assert!(
            checked > 800 && shared > 100,
            "{checked} points held, {shared} shared"
        );
    }
}

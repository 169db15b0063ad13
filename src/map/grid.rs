//! The quantisation grid of the scaled wrench space: cubic cells of side `cell`, keyed by six
//! integer coordinates `⌊ŵ_k / cell⌋`.

use nalgebra::Vector6;

/// A cell's integer coordinates.
pub type CellKey = [i32; 6];

/// A grid of cubic cells of side `cell` (scaled wrench units, N).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Grid {
    /// The cell side (scaled N), positive and finite.
    pub cell: f64,
}

impl Grid {
    /// A grid of cells of side `cell` (scaled N). Panics unless `cell` is positive and finite.
    pub fn new(cell: f64) -> Self {
        assert!(cell > 0.0 && cell.is_finite(), "cells need a positive size");
        Grid { cell }
    }

    fn coordinate(&self, x: f64) -> i32 {
        (x / self.cell)
            .floor()
            .clamp(i32::MIN as f64 + 1.0, i32::MAX as f64 - 1.0) as i32
    }

    /// The cell holding `w`.
    pub fn key(&self, w: &Vector6<f64>) -> CellKey {
        std::array::from_fn(|k| self.coordinate(w[k]))
    }

    /// Every cell whose box lies within `radius` of `p` (Euclidean), by a depth-first walk over
    /// the coordinates that prunes on the partial squared distance.
    pub fn cells_within(&self, p: &Vector6<f64>, radius: f64, mut visit: impl FnMut(CellKey)) {
        let lo: [i32; 6] = std::array::from_fn(|k| self.coordinate(p[k] - radius));
        let hi: [i32; 6] = std::array::from_fn(|k| self.coordinate(p[k] + radius));
        let mut key = [0i32; 6];
        self.walk(p, radius * radius, &lo, &hi, 0, 0.0, &mut key, &mut visit);
    }

    #[allow(clippy::too_many_arguments)]
    fn walk(
        &self,
        p: &Vector6<f64>,
        r2: f64,
        lo: &[i32; 6],
        hi: &[i32; 6],
        k: usize,
        partial: f64,
        key: &mut CellKey,
        visit: &mut impl FnMut(CellKey),
    ) {
        if k == 6 {
            visit(*key);
            return;
        }
        for c in lo[k]..=hi[k] {
            let (a, b) = (c as f64 * self.cell, (c + 1) as f64 * self.cell);
            let gap = if p[k] < a {
                a - p[k]
            } else if p[k] > b {
                p[k] - b
            } else {
                0.0
            };
            let d = partial + gap * gap;
            if d <= r2 {
                key[k] = c;
                self.walk(p, r2, lo, hi, k + 1, d, key, visit);
            }
        }
    }

    /// The `3⁶ = 729` cells of `key`'s neighbourhood, itself included.
    pub fn neighbourhood(key: &CellKey) -> impl Iterator<Item = CellKey> + '_ {
        (0..729u32).map(move |mut n| {
            let mut out = *key;
            for o in out.iter_mut() {
                *o += (n % 3) as i32 - 1;
                n /= 3;
            }
            out
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_floor_toward_minus_infinity() {
        let g = Grid::new(0.5);
        let k = g.key(&Vector6::new(0.0, 0.49, 0.5, -0.01, -0.5, -0.51));
        assert_eq!(k, [0, 0, 1, -1, -1, -2]);
    }

    #[test]
    fn the_cells_within_a_ball_are_exactly_those_its_points_reach() {
        let g = Grid::new(0.5);
        let p = Vector6::new(0.1, -0.2, 0.3, 0.77, -0.9, 0.05);
        let mut cells = Vec::new();
        g.cells_within(&p, 0.5, |k| cells.push(k));
        // Every point of the ball lies in a listed cell; every listed cell is close enough.
        let mut s = 0x1234_5678u64;
        let mut next = || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        for _ in 0..20_000 {
            let d = Vector6::from_fn(|_, _| next());
            let q = p + d * (0.5 / d.norm()) * next().abs();
            assert!(
                cells.contains(&g.key(&q)),
                "{q:?} falls outside the listed cells"
            );
        }
        let unique: std::collections::HashSet<_> = cells.iter().collect();
        assert_eq!(unique.len(), cells.len());
        assert!(
            cells.len() < 729,
            "a ball of one cell's radius reaches fewer than 3⁶ cells"
        );
    }

    #[test]
    fn the_neighbourhood_has_729_distinct_cells_around_the_key() {
        let n: std::collections::HashSet<CellKey> =
            Grid::neighbourhood(&[5, 0, -3, 1, 1, 1]).collect();
        assert_eq!(n.len(), 729);
        assert!(n.contains(&[5, 0, -3, 1, 1, 1]) && n.contains(&[4, -1, -4, 0, 0, 2]));
    }
}

//! Cell-linked neighbour search. Particles are binned into square cells at least one kernel
//! support (2h) wide, so every neighbour of a particle lies in its own cell or one of the eight
//! around it. The bins are a counting sort (stable, so the visiting order of neighbours, and
//! with it every floating-point sum, is the same whatever the thread count). Periodic axes wrap
//! cell indices and take the minimum-image displacement.

/// One axis of the grid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Axis {
    /// Lower edge of the grid (m).
    pub min: f64,
    /// Length covered by the grid (m); for a periodic axis, the period.
    pub len: f64,
    /// Number of cells.
    pub cells: usize,
    /// True where the axis is periodic.
    pub periodic: bool,
}

impl Axis {
    /// An axis over `[min, max]` with cells at least `cell_min` wide. A periodic axis needs
    /// three cells or more (checked by scene validation); fewer are raised to one.
    pub fn new(min: f64, max: f64, cell_min: f64, periodic: bool) -> Self {
        let len = max - min;
        let cells = ((len / cell_min).floor() as usize).max(1);
        Axis { min, len, cells, periodic }
    }

    #[inline(always)]
    fn cell_of(&self, x: f64) -> usize {
        // Truncation instead of floor (no libm call); out-of-range particles (escaping ones,
        // caught by the stability check) are clamped to the edge cells.
        let c = (x - self.min) * (self.cells as f64 / self.len);
        if c < 0.0 { 0 } else { (c as usize).min(self.cells - 1) }
    }

    /// Minimum-image displacement along this axis.
    #[inline(always)]
    pub fn delta(&self, d: f64) -> f64 {
        if self.periodic {
            if d > 0.5 * self.len {
                d - self.len
            } else if d < -0.5 * self.len {
                d + self.len
            } else {
                d
            }
        } else {
            d
        }
    }

    /// Wraps a coordinate into the period (identity on a non-periodic axis).
    #[inline(always)]
    pub fn wrap(&self, x: f64) -> f64 {
        if self.periodic {
            let mut y = x;
            if y < self.min {
                y += self.len;
            } else if y >= self.min + self.len {
                y -= self.len;
            }
            y
        } else {
            x
        }
    }

    /// The cells `c - 1 ..= c + 1` that exist (wrapped where periodic), as a small array.
    #[inline(always)]
    fn around(&self, c: usize) -> ([usize; 3], usize) {
        let n = self.cells;
        if self.periodic && n >= 3 {
            ([(c + n - 1) % n, c, (c + 1) % n], 3)
        } else {
            let lo = c.saturating_sub(1);
            let hi = (c + 1).min(n - 1);
            let mut out = [0; 3];
            let mut k = 0;
            for (i, cc) in (lo..=hi).enumerate() {
                out[i] = cc;
                k += 1;
            }
            (out, k)
        }
    }
}

/// Particles sorted by cell: after [`CellGrid::sort`], particles `start[c]..start[c + 1]` are
/// those of cell c (cells numbered row by row, c = cx + cy * nx), contiguous in memory.
///
/// The grid stays valid while particles move: with cells `2h + skin` wide, a pair closer than
/// 2h now was closer than `2h + skin` when sorted as long as neither moved more than skin / 2.
/// The solver sorts once a step and bounds the step's displacement by that.
#[derive(Debug, Clone)]
pub struct CellGrid {
    pub ax: Axis,
    pub ay: Axis,
    start: Vec<u32>,
    cell: Vec<u32>,
    order: Vec<u32>,
    // Scratch of `sort`, kept so the step loop does not allocate.
    unsorted: Vec<u32>,
    fill: Vec<u32>,
}

impl CellGrid {
    pub fn new(ax: Axis, ay: Axis) -> Self {
        CellGrid {
            ax,
            ay,
            start: vec![0; ax.cells * ay.cells + 1],
            cell: Vec::new(),
            order: Vec::new(),
            unsorted: Vec::new(),
            fill: Vec::new(),
        }
    }

    /// Number of cells.
    pub fn n_cells(&self) -> usize {
        self.ax.cells * self.ay.cells
    }

    /// Re-divides the axes into cells at least `cell_min` wide (keeping their extent).
    pub fn set_cell_size(&mut self, cell_min: f64) {
        self.ax = Axis::new(self.ax.min, self.ax.min + self.ax.len, cell_min, self.ax.periodic);
        self.ay = Axis::new(self.ay.min, self.ay.min + self.ay.len, cell_min, self.ay.periodic);
    }

    /// Bins particles at (x, y) with a stable counting sort and returns the permutation that
    /// sorts them by cell (new index i holds old particle `order[i]`). The caller must apply it
    /// to every particle field before the next neighbour query.
    pub fn sort(&mut self, x: &[f64], y: &[f64]) -> &[u32] {
        let n = x.len();
        let nc = self.n_cells();
        let (ax, ay) = (self.ax, self.ay);
        self.unsorted.clear();
        self.unsorted
            .extend(x.iter().zip(y).map(|(&px, &py)| (ax.cell_of(px) + ay.cell_of(py) * ax.cells) as u32));
        self.start.clear();
        self.start.resize(nc + 1, 0);
        for &c in &self.unsorted {
            self.start[c as usize + 1] += 1;
        }
        for c in 0..nc {
            self.start[c + 1] += self.start[c];
        }
        self.order.clear();
        self.order.resize(n, 0);
        self.cell.clear();
        self.cell.resize(n, 0);
        self.fill.clear();
        self.fill.extend_from_slice(&self.start[..nc]);
        for (i, &c) in self.unsorted.iter().enumerate() {
            let slot = &mut self.fill[c as usize];
            self.order[*slot as usize] = i as u32;
            self.cell[*slot as usize] = c;
            *slot += 1;
        }
        &self.order
    }

    /// Like [`Self::for_each_neighbour`] around an arbitrary point (xa, ya) inside the grid:
    /// every particle b within `radius` of it, with (rx, ry) = (xa, ya) - r_b.
    #[inline(always)]
    pub fn for_each_near_point<F: FnMut(usize, f64, f64, f64)>(
        &self,
        xa: f64,
        ya: f64,
        x: &[f64],
        y: &[f64],
        radius: f64,
        mut f: F,
    ) {
        let r2max = radius * radius;
        let (cxs, nx) = self.ax.around(self.ax.cell_of(xa));
        let (cys, ny) = self.ay.around(self.ay.cell_of(ya));
        for &cy in &cys[..ny] {
            for &cx in &cxs[..nx] {
                let c = cy * self.ax.cells + cx;
                for b in self.start[c] as usize..self.start[c + 1] as usize {
                    let rx = self.ax.delta(xa - x[b]);
                    let ry = self.ay.delta(ya - y[b]);
                    let r2 = rx * rx + ry * ry;
                    if r2 < r2max {
                        f(b, rx, ry, r2);
                    }
                }
            }
        }
    }

    /// Calls `f(b, rx, ry, r2)` for every particle b within `radius` (at most the cell size
    /// minus the skin) of particle a, b != a, where (rx, ry) = r_a - r_b (minimum image) and
    /// r2 = rx^2 + ry^2. Positions are the current ones; cells are those of the last sort.
    #[inline(always)]
    pub fn for_each_neighbour<F: FnMut(usize, f64, f64, f64)>(
        &self,
        a: usize,
        x: &[f64],
        y: &[f64],
        radius: f64,
        mut f: F,
    ) {
        let (xa, ya) = (x[a], y[a]);
        let r2max = radius * radius;
        let nxc = self.ax.cells;
        let c = self.cell[a] as usize;
        let (cx, cy) = (c % nxc, c / nxc);
        let (cys, ny) = self.ay.around(cy);
        // Cells of one row are contiguous: visit cx-1..=cx+1 as one range, or two at a
        // periodic seam.
        let (ranges, nr) = if cx >= 1 && cx + 1 < nxc {
            ([(cx - 1, cx + 2), (0, 0)], 1)
        } else if self.ax.periodic && nxc >= 3 {
            if cx == 0 { ([(0, 2), (nxc - 1, nxc)], 2) } else { ([(nxc - 2, nxc), (0, 1)], 2) }
        } else {
            ([(cx.saturating_sub(1), (cx + 2).min(nxc)), (0, 0)], 1)
        };
        for &cy in &cys[..ny] {
            let row = cy * nxc;
            for &(c0, c1) in &ranges[..nr] {
                let (s, e) = (self.start[row + c0] as usize, self.start[row + c1] as usize);
                for (k, (&xb, &yb)) in x[s..e].iter().zip(&y[s..e]).enumerate() {
                    let rx = self.ax.delta(xa - xb);
                    let ry = self.ay.delta(ya - yb);
                    let r2 = rx * rx + ry * ry;
                    let b = s + k;
                    if r2 < r2max && b != a {
                        f(b, rx, ry, r2);
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Brute force and the grid find the same neighbour sets, periodic images included.
    #[test]
    fn matches_brute_force() {
        let mut seed = 12345u64;
        let mut rnd = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let n = 500;
        let x: Vec<f64> = (0..n).map(|_| rnd()).collect();
        let y: Vec<f64> = (0..n).map(|_| 2.0 * rnd()).collect();
        let radius = 0.13;
        for periodic in [false, true] {
            let ax = Axis::new(0.0, 1.0, radius, periodic);
            let ay = Axis::new(0.0, 2.0, radius, false);
            let mut g = CellGrid::new(ax, ay);
            let order = g.sort(&x, &y).to_vec();
            let x: Vec<f64> = order.iter().map(|&o| x[o as usize]).collect();
            let y: Vec<f64> = order.iter().map(|&o| y[o as usize]).collect();
            for a in 0..n {
                let mut found = Vec::new();
                g.for_each_neighbour(a, &x, &y, radius, |b, _, _, _| found.push(b));
                found.sort();
                let mut want: Vec<usize> = (0..n)
                    .filter(|&b| {
                        let rx = ax.delta(x[a] - x[b]);
                        let ry = y[a] - y[b];
                        b != a && rx * rx + ry * ry < radius * radius
                    })
                    .collect();
                want.sort();
                assert_eq!(found, want, "particle {a}, periodic {periodic}");
            }
        }
    }
}

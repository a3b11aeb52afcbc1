//! Cell-linked neighbour search. Particles are binned into square cells at least half the
//! interaction range (2h + skin) wide, so every neighbour of a particle lies within two cells
//! of its own: a 5 x 5 block covers the range with 31 % fewer candidates than the 3 x 3
//! block of full-range cells (fewer than five periodic cells fall back to full-range cells).
//! The bins are a counting sort (stable, so the visiting order of neighbours, and with it every
//! floating-point sum, is the same whatever the thread count). Periodic axes wrap cell indices
//! and shift coordinates by the period across the seam.

/// Particles a neighbour-list buffer serves (and the grain of its parallel build).
const LIST_BLOCK: usize = 1024;

/// One axis of the grid.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq)]
pub struct Axis {
    /// Lower edge of the grid (m).
    pub min: f64,
    /// Length covered by the grid (m); for a periodic axis, the period.
    pub len: f64,
    /// Number of cells.
    pub cells: usize,
    /// True where the axis is periodic.
    pub periodic: bool,
    /// Cells searched on each side of a particle's cell (2 with half-range cells, else 1).
    pub reach: usize,
}

impl Axis {
    /// An axis over `[min, max]` for neighbours within `range`: cells at least range / 2
    /// wide, or range wide where a periodic axis would have fewer than five half-range cells.
    /// A periodic axis needs three range-wide cells (checked by scene validation).
    pub fn new(min: f64, max: f64, range: f64, periodic: bool) -> Self {
        let len = max - min;
        let half = ((2.0 * len / range).floor() as usize).max(1);
        let (cells, reach) =
            if !periodic || half >= 5 { (half, 2) } else { (((len / range).floor() as usize).max(1), 1) };
        Axis { min, len, cells, periodic, reach }
    }

    #[inline(always)]
    fn cell_of(&self, x: f64) -> usize {
        // Truncation instead of floor (no libm call); out-of-range particles (escaping ones,
        // caught by the stability check) are clamped to the edge cells.
        let c = (x - self.min) * (self.cells as f64 / self.len);
        if c < 0.0 { 0 } else { (c as usize).min(self.cells - 1) }
    }

    /// The image shifts by code: none, +len, -len.
    #[inline(always)]
    fn shifts(&self) -> [f64; 3] {
        [0.0, self.len, -self.len]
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

    /// The offsets from cell `c` of the cells that can hold a particle within `r` of `x`, a
    /// position in or near cell c: within `-reach ..= reach`.
    #[inline(always)]
    fn span(&self, c: usize, x: f64, r: f64) -> (isize, isize) {
        let k = self.reach as isize;
        let scale = self.cells as f64 / self.len;
        let lo = ((x - r - self.min) * scale).floor() as isize - c as isize;
        let hi = ((x + r - self.min) * scale).floor() as isize - c as isize;
        (lo.clamp(-k, k), hi.clamp(-k, k))
    }

    /// The cells `c + lo ..= c + hi` (offsets within `-reach ..= reach`) that exist (wrapped
    /// where periodic), each with the code of the shift (0: none, 1: +len, 2: -len, see
    /// `Axis::shifts`) that turns a coordinate difference to a particle there into the
    /// minimum-image one.
    #[inline(always)]
    fn around(&self, c: usize, (lo, hi): (isize, isize)) -> ([(usize, u32); 5], usize) {
        let n = self.cells as isize;
        let mut out = [(0, 0u32); 5];
        let mut m = 0;
        for d in lo..=hi {
            let cc = c as isize + d;
            let item = if cc < 0 {
                if !self.periodic {
                    continue;
                }
                ((cc + n) as usize, 1)
            } else if cc >= n {
                if !self.periodic {
                    continue;
                }
                ((cc - n) as usize, 2)
            } else {
                (cc as usize, 0)
            };
            out[m] = item;
            m += 1;
        }
        (out, m)
    }

    /// The cells `c + lo ..= c + hi` as ranges of contiguous cells `[c0, c1)` with their
    /// shift code: one range, or two at a periodic seam.
    #[inline(always)]
    fn ranges(&self, c: usize, (lo, hi): (isize, isize)) -> ([(usize, usize, u32); 2], usize) {
        let n = self.cells as isize;
        let (lo, hi) = (c as isize + lo, c as isize + hi + 1);
        if !self.periodic || (lo >= 0 && hi <= n) {
            ([(lo.max(0) as usize, hi.min(n) as usize, 0), (0, 0, 0)], 1)
        } else if lo < 0 {
            ([(0, hi as usize, 0), ((n + lo) as usize, n as usize, 1)], 2)
        } else {
            ([(lo as usize, n as usize, 0), (0, (hi - n) as usize, 2)], 2)
        }
    }
}

/// Particles sorted by cell: after [`CellGrid::sort`], particles `start[c]..start[c + 1]` are
/// those of cell c (cells numbered row by row, c = cx + cy * nx), contiguous in memory.
///
/// The grid stays valid while particles move: built for a range of `2h + skin`, a pair closer
/// than 2h now was closer than `2h + skin` when sorted as long as neither moved more than
/// skin / 2.
/// The solver sorts once a step and bounds the step's displacement by that.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone)]
pub struct CellGrid {
    pub ax: Axis,
    pub ay: Axis,
    start: Vec<u32>,
    cell: Vec<u32>,
    order: Vec<u32>,
    // Scratch of `sort`, kept so the step loop does not allocate.
    #[serde(skip)]
    unsorted: Vec<u32>,
    #[serde(skip)]
    fill: Vec<u32>,
    /// Neighbour lists, one buffer per block of `LIST_BLOCK` particles (kept between steps):
    /// particle a's candidates end at `list_end[a]` in its block's buffer and start where the
    /// previous particle's end (0 for a block's first). Each entry is the index b (low 28
    /// bits) and the x and y shift codes (2 bits each).
    list_end: Vec<u32>,
    lists: Vec<Vec<u32>>,
    /// Interaction range the grid and the lists were built for (2h + skin).
    range: f64,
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
            list_end: Vec::new(),
            lists: Vec::new(),
            range: 0.0,
        }
    }

    /// Number of cells.
    pub fn n_cells(&self) -> usize {
        self.ax.cells * self.ay.cells
    }

    /// Re-divides the axes for neighbours within `range` (keeping their extent).
    pub fn set_range(&mut self, range: f64) {
        self.range = range;
        self.ax = Axis::new(self.ax.min, self.ax.min + self.ax.len, range, self.ax.periodic);
        self.ay = Axis::new(self.ay.min, self.ay.min + self.ay.len, range, self.ay.periodic);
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
        // The lists are the old order's.
        self.list_end.clear();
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
        let (kx, ky) = (self.ax.reach as isize, self.ay.reach as isize);
        let (cxs, nx) = self.ax.around(self.ax.cell_of(xa), (-kx, kx));
        let (cys, ny) = self.ay.around(self.ay.cell_of(ya), (-ky, ky));
        for &(cy, _) in &cys[..ny] {
            for &(cx, _) in &cxs[..nx] {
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

    /// Calls `f(b, code, rx, ry, r2)` for every particle b within `radius` of particle a by
    /// scanning the cells around a's: (rx, ry) = r_a - r_b + shift, `code` the packed shift.
    /// With `moved` (no particle has moved further since the sort) only the cells within
    /// radius + moved of a's position, else the whole block. Candidates are screened in chunks
    /// into a stack buffer (a branch-free compaction).
    #[inline(always)]
    fn scan_cells<F: FnMut(usize, u32, f64, f64, f64)>(
        &self,
        a: usize,
        x: &[f64],
        y: &[f64],
        radius: f64,
        moved: Option<f64>,
        mut f: F,
    ) {
        const CHUNK: usize = 32;
        let (xa, ya) = (x[a], y[a]);
        let r2max = radius * radius;
        let nxc = self.ax.cells;
        let c = self.cell[a] as usize;
        let (cx, cy) = (c % nxc, c / nxc);
        let (kx, ky) = (self.ax.reach as isize, self.ay.reach as isize);
        let (span_x, span_y) = match moved {
            Some(m) => (self.ax.span(cx, xa, radius + m), self.ay.span(cy, ya, radius + m)),
            None => ((-kx, kx), (-ky, ky)),
        };
        let (rows, ny) = self.ay.around(cy, span_y);
        let (ranges, nr) = self.ax.ranges(cx, span_x);
        let (sx, sy) = (self.ax.shifts(), self.ay.shifts());
        let mut idx = [0u32; CHUNK];
        let mut br = [0.0f64; CHUNK];
        for &(cy, oy) in &rows[..ny] {
            let row = cy * nxc;
            let yo = ya + sy[oy as usize];
            for &(c0, c1, ox) in &ranges[..nr] {
                let xo = xa + sx[ox as usize];
                let code = (ox << 28) | (oy << 30);
                let (s, e) = (self.start[row + c0] as usize, self.start[row + c1] as usize);
                let mut j = s;
                while j < e {
                    let end = (j + CHUNK).min(e);
                    let mut n = 0;
                    for (b, (&xb, &yb)) in (j..end).zip(x[j..end].iter().zip(&y[j..end])) {
                        let (rx, ry) = (xo - xb, yo - yb);
                        let r2 = rx * rx + ry * ry;
                        idx[n] = b as u32;
                        br[n] = r2;
                        n += usize::from((r2 < r2max) & (b != a));
                    }
                    for k in 0..n {
                        let b = idx[k] as usize;
                        f(b, code, xo - x[b], yo - y[b], br[k]);
                    }
                    j = end;
                }
            }
        }
    }

    /// Like [`Self::for_each_neighbour`] over the cells, where no particle has moved more than
    /// `moved` since the sort: only the cells within `radius + moved` of a are walked (about
    /// 0.6 of the 5 x 5 block right after a sort), the same pairs in the same order.
    #[inline(always)]
    pub fn for_each_neighbour_moved<F: FnMut(usize, f64, f64, f64)>(
        &self,
        a: usize,
        x: &[f64],
        y: &[f64],
        radius: f64,
        moved: f64,
        mut f: F,
    ) {
        self.scan_cells(a, x, y, radius, Some(moved), |b, _, rx, ry, r2| f(b, rx, ry, r2));
    }

    /// Builds every particle's list of candidates within the grid's range (2h + skin) from
    /// the cells, once a step after the sort, so the step's neighbour queries (two passes a
    /// right-hand side, two or four right-hand sides a step) walk a short list instead of the
    /// 5 x 5 cells. Deterministic: each particle's list is in cell order.
    pub fn build_lists(&mut self, x: &[f64], y: &[f64]) {
        use rayon::prelude::*;
        let n = x.len();
        assert!(n < (1 << 28), "neighbour lists index at most 2^28 particles");
        let range = self.range;
        let mut ends = std::mem::take(&mut self.list_end);
        let mut lists = std::mem::take(&mut self.lists);
        ends.resize(n, 0);
        lists.resize_with(n.div_ceil(LIST_BLOCK), Vec::new);
        lists.par_iter_mut().zip(ends.par_chunks_mut(LIST_BLOCK)).enumerate().for_each(
            |(k, (list, ends))| {
                list.clear();
                for (i, end) in ends.iter_mut().enumerate() {
                    let a = k * LIST_BLOCK + i;
                    self.scan_cells(a, x, y, range, None, |b, code, _, _, _| {
                        // Grow by an eighth, not by doubling: the lists are a third of the
                        // solver's memory and their capacity is kept between steps.
                        if list.len() == list.capacity() {
                            list.reserve_exact(list.len() / 8 + 64);
                        }
                        list.push(b as u32 | code);
                    });
                    *end = list.len() as u32;
                }
            },
        );
        self.list_end = ends;
        self.lists = lists;
    }

    /// Calls `f(b, rx, ry, r2)` for every particle b within `radius` (at most the grid's range
    /// minus the skin) of particle a, b != a, where (rx, ry) = r_a - r_b (minimum image) and
    /// r2 = rx^2 + ry^2, walking a's list from [`Self::build_lists`], or the cells around a
    /// where no lists were built since the sort (the same pairs in the same order). Positions
    /// are the current ones, not wrapped into the period since the last sort; each entry
    /// carries its image shift, so the loop has no branch but the distance test.
    #[inline(always)]
    pub fn for_each_neighbour<F: FnMut(usize, f64, f64, f64)>(
        &self,
        a: usize,
        x: &[f64],
        y: &[f64],
        radius: f64,
        mut f: F,
    ) {
        if self.list_end.is_empty() {
            return self.scan_cells(a, x, y, radius, None, |b, _, rx, ry, r2| f(b, rx, ry, r2));
        }
        let (xa, ya) = (x[a], y[a]);
        let r2max = radius * radius;
        let (sx, sy) = (self.ax.shifts(), self.ay.shifts());
        let list = &self.lists[a / LIST_BLOCK];
        let s = if a.is_multiple_of(LIST_BLOCK) { 0 } else { self.list_end[a - 1] as usize };
        for &entry in &list[s..self.list_end[a] as usize] {
            let b = (entry & 0x0fff_ffff) as usize;
            let rx = xa + sx[((entry >> 28) & 3) as usize] - x[b];
            let ry = ya + sy[(entry >> 30) as usize] - y[b];
            let r2 = rx * rx + ry * ry;
            if r2 < r2max {
                f(b, rx, ry, r2);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Uniform numbers in [0, 1) from a 64-bit linear congruential generator seeded `seed`.
    fn uniform(mut seed: u64) -> impl FnMut() -> f64 {
        move || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    /// Brute force and the grid find the same neighbour sets, periodic images included.
    #[test]
    fn matches_brute_force() {
        let mut rnd = uniform(12345);
        let n = 500;
        let x: Vec<f64> = (0..n).map(|_| rnd()).collect();
        let y: Vec<f64> = (0..n).map(|_| 2.0 * rnd()).collect();
        let radius = 0.13;
        for (periodic, py) in [(false, false), (true, false), (true, true)] {
            let ax = Axis::new(0.0, 1.0, radius, periodic);
            let ay = Axis::new(0.0, 2.0, radius, py);
            let mut g = CellGrid::new(ax, ay);
            g.set_range(radius);
            let order = g.sort(&x, &y).to_vec();
            let x: Vec<f64> = order.iter().map(|&o| x[o as usize]).collect();
            let y: Vec<f64> = order.iter().map(|&o| y[o as usize]).collect();
            g.build_lists(&x, &y);
            for a in 0..n {
                let mut found = Vec::new();
                g.for_each_neighbour(a, &x, &y, radius, |b, _, _, _| found.push(b));
                found.sort();
                let mut want: Vec<usize> = (0..n)
                    .filter(|&b| {
                        let rx = ax.delta(x[a] - x[b]);
                        let ry = ay.delta(y[a] - y[b]);
                        b != a && rx * rx + ry * ry < radius * radius
                    })
                    .collect();
                want.sort();
                assert_eq!(found, want, "particle {a}, periodic {periodic} {py}");
            }
        }
    }

    /// Walking only the cells within the radius plus the largest displacement since the sort
    /// finds the pairs the whole block does, in the same order, right after the sort and
    /// after every particle has moved (up to 0.1 of the range, across periodic seams too).
    #[test]
    fn bounded_cells_find_the_blocks_pairs() {
        let mut rnd = uniform(777);
        let n = 800;
        let range = 0.13;
        let (x0, y0): (Vec<f64>, Vec<f64>) = (0..n).map(|_| (rnd(), 2.0 * rnd())).unzip();
        let step: Vec<[f64; 2]> =
            (0..n).map(|_| [0.1 * range * (rnd() - 0.5), 0.1 * range * (rnd() - 0.5)]).collect();
        for (periodic, py) in [(false, false), (true, false), (true, true)] {
            let mut g = CellGrid::new(Axis::new(0.0, 1.0, range, periodic), Axis::new(0.0, 2.0, range, py));
            g.set_range(range);
            let order = g.sort(&x0, &y0).to_vec();
            let mut x: Vec<f64> = order.iter().map(|&o| x0[o as usize]).collect();
            let mut y: Vec<f64> = order.iter().map(|&o| y0[o as usize]).collect();
            for moved in [0.0, 0.1 * range / 2f64.sqrt()] {
                if moved > 0.0 {
                    for i in 0..n {
                        x[i] += step[i][0];
                        y[i] += step[i][1];
                    }
                }
                let radius = range - 2.0 * moved;
                let mut pairs = 0;
                for a in 0..n {
                    let (mut want, mut got) = (Vec::new(), Vec::new());
                    g.for_each_neighbour(a, &x, &y, radius, |b, rx, ry, _| want.push((b, rx, ry)));
                    g.for_each_neighbour_moved(a, &x, &y, radius, moved, |b, rx, ry, _| {
                        got.push((b, rx, ry))
                    });
                    assert_eq!(got, want, "particle {a}, moved {moved}, periodic {periodic} {py}");
                    pairs += want.len();
                }
                assert!(pairs > 10 * n, "{pairs} pairs");
            }
        }
    }
}

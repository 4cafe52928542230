//! Banded LU with partial pivoting, and a reverse Cuthill–McKee ordering that makes a rod
//! network's Jacobian banded.
//!
//! The rod's unknowns couple only along the body, so after reordering its Jacobian has a narrow
//! band and Gaussian elimination costs O(n k (k_l + k_u)) (LAPACK's dgbtrf scheme: row
//! interchanges within the band, fill up to k_l + k_u above the diagonal).
use thiserror::Error;

/// Failure of a banded factorization.
#[derive(Debug, Error, PartialEq)]
#[non_exhaustive]
pub enum BandedError {
    #[error("matrix is singular: zero pivot in column {column}")]
    Singular { column: usize },
    #[error("linear solve produced a non-finite value")]
    NonFinite,
}

/// An n × n matrix with `kl` sub- and `ku` super-diagonals, factorized in place.
#[derive(Debug, Clone)]
pub struct BandedLu {
    n: usize,
    kl: usize,
    width: usize,
    /// Row i holds columns i − kl ..= i + kl + ku.
    rows: Vec<f64>,
    lower: Vec<f64>,
    pivots: Vec<usize>,
    /// Last column of each row of U that can be non-zero: i + ku, grown only by row
    /// interchanges, so elimination without pivoting touches the band, not the fill reach.
    ends: Vec<usize>,
}

impl BandedLu {
    /// A zero matrix of order `n` and bandwidths `kl`, `ku`.
    pub fn new(n: usize, kl: usize, ku: usize) -> Self {
        let width = 2 * kl + ku + 1;
        BandedLu {
            n,
            kl,
            width,
            rows: vec![0.0; n * width],
            lower: vec![0.0; n * kl],
            pivots: vec![0; n],
            ends: vec![0; n],
        }
    }

    #[inline]
    fn at(&self, i: usize, j: usize) -> usize {
        i * self.width + (j + self.kl - i)
    }

    /// Sets every entry to zero.
    pub fn clear(&mut self) {
        self.rows.iter_mut().for_each(|v| *v = 0.0);
    }

    /// A[i][j] += v (within the band: i − j ≤ kl, j − i ≤ ku).
    #[inline]
    pub fn add(&mut self, i: usize, j: usize, v: f64) {
        let k = self.at(i, j);
        self.rows[k] += v;
    }

    /// LU factorization with partial pivoting, in place.
    pub fn factor(&mut self) -> Result<(), BandedError> {
        let (n, kl, w) = (self.n, self.kl, self.width);
        let reach = w - kl - 1; // kl + ku
        let ku = reach - kl;
        for (i, end) in self.ends.iter_mut().enumerate() {
            *end = (i + ku).min(n - 1);
        }
        for k in 0..n {
            let last_row = (k + kl).min(n - 1);
            let last_col = (k + reach).min(n - 1);
            let mut p = k;
            let mut best = self.rows[self.at(k, k)].abs();
            for r in k + 1..=last_row {
                let v = self.rows[self.at(r, k)].abs();
                if v > best {
                    best = v;
                    p = r;
                }
            }
            if best == 0.0 || !best.is_finite() {
                return Err(BandedError::Singular { column: k });
            }
            self.pivots[k] = p;
            if p != k {
                // Rows k and p over columns k..=last_col (the fill reach).
                let span = last_col - k + 1;
                let (lo, hi) = self.rows.split_at_mut(p * w);
                let a = k * w + kl;
                let b = k + kl - p;
                lo[a..a + span].swap_with_slice(&mut hi[b..b + span]);
                self.ends.swap(k, p);
            }
            // Columns of row k beyond its end are zero: the updates stop there.
            let end = self.ends[k];
            let len = end - k + 1;
            let pivot_at = self.at(k, k);
            let inv_pivot = 1.0 / self.rows[pivot_at];
            for r in k + 1..=last_row {
                let m = self.rows[self.at(r, k)] * inv_pivot;
                self.lower[k * kl + (r - k - 1)] = m;
                if m != 0.0 {
                    self.ends[r] = self.ends[r].max(end);
                    // Row r, columns k+1..=end, minus m times the same columns of row k:
                    // both are contiguous in the row-wise band storage.
                    let (upper, lower) = self.rows.split_at_mut(r * w);
                    let src = &upper[pivot_at + 1..pivot_at + len];
                    let start = k + 1 + kl - r;
                    for (x, y) in lower[start..start + len - 1].iter_mut().zip(src) {
                        *x -= m * y;
                    }
                }
            }
        }
        Ok(())
    }

    /// Solves A x = b in place with the factorization.
    pub fn solve(&self, b: &mut [f64]) -> Result<(), BandedError> {
        let (n, kl) = (self.n, self.kl);
        for k in 0..n {
            b.swap(k, self.pivots[k]);
            let bk = b[k];
            let last = (k + kl).min(n - 1);
            for (x, m) in b[k + 1..=last].iter_mut().zip(&self.lower[k * kl..]) {
                *x -= m * bk;
            }
        }
        for k in (0..n).rev() {
            let last = self.ends[k];
            let d = self.at(k, k);
            let dot: f64 = self.rows[d + 1..d + 1 + (last - k)]
                .iter()
                .zip(&b[k + 1..=last])
                .map(|(a, x)| a * x)
                .sum();
            b[k] = (b[k] - dot) / self.rows[d];
        }
        if b.iter().all(|v| v.is_finite()) {
            Ok(())
        } else {
            Err(BandedError::NonFinite)
        }
    }
}

/// Reverse Cuthill–McKee order of a graph given by its adjacency lists: `order[k]` is the
/// vertex placed at position k. Each connected component starts at a pseudo-peripheral vertex.
pub fn reverse_cuthill_mckee(adjacency: &[Vec<usize>]) -> Vec<usize> {
    let n = adjacency.len();
    let mut placed = vec![false; n];
    let mut order = Vec::with_capacity(n);
    let bfs_last = |start: usize, seen: &mut Vec<bool>| -> usize {
        let mut queue = std::collections::VecDeque::from([start]);
        seen[start] = true;
        let mut last = start;
        while let Some(v) = queue.pop_front() {
            last = v;
            for &w in &adjacency[v] {
                if !seen[w] {
                    seen[w] = true;
                    queue.push_back(w);
                }
            }
        }
        last
    };
    for root in 0..n {
        if placed[root] {
            continue;
        }
        // Pseudo-peripheral start: the last vertex reached by a BFS from the root.
        let start = bfs_last(root, &mut placed.clone());
        let mut queue = std::collections::VecDeque::from([start]);
        placed[start] = true;
        while let Some(v) = queue.pop_front() {
            order.push(v);
            let mut next: Vec<usize> = adjacency[v]
                .iter()
                .copied()
                .filter(|&w| !placed[w])
                .collect();
            next.sort_by_key(|&w| adjacency[w].len());
            for w in next {
                placed[w] = true;
                queue.push_back(w);
            }
        }
    }
    order.reverse();
    order
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_a_banded_system_that_needs_pivoting() {
        // Tridiagonal with a zero leading diagonal entry: pivoting is required.
        let n = 6;
        let mut a = vec![vec![0.0; n]; n];
        for i in 0..n {
            a[i][i] = if i == 0 { 0.0 } else { 2.0 + i as f64 };
            if i + 1 < n {
                a[i][i + 1] = 1.0 + 0.1 * i as f64;
                a[i + 1][i] = -1.5;
            }
        }
        let mut lu = BandedLu::new(n, 1, 1);
        for (i, row) in a.iter().enumerate() {
            for (j, &v) in row.iter().enumerate() {
                if v != 0.0 {
                    lu.add(i, j, v);
                }
            }
        }
        let x: Vec<f64> = (0..n).map(|i| (i as f64).sin() + 0.5).collect();
        let mut b: Vec<f64> = (0..n)
            .map(|i| (0..n).map(|j| a[i][j] * x[j]).sum())
            .collect();
        lu.factor().unwrap();
        lu.solve(&mut b).unwrap();
        for i in 0..n {
            assert!((b[i] - x[i]).abs() < 1e-13, "{i}: {} vs {}", b[i], x[i]);
        }
    }

    #[test]
    fn singular_matrix_is_an_error() {
        let mut lu = BandedLu::new(3, 1, 1);
        lu.add(0, 0, 1.0);
        lu.add(2, 2, 1.0);
        assert_eq!(lu.factor(), Err(BandedError::Singular { column: 1 }));
    }

    #[test]
    fn rcm_orders_a_path_contiguously() {
        // A path 0-4-2-1-3 stored out of order: RCM places it with neighbours adjacent.
        let adj = vec![vec![4], vec![2, 3], vec![4, 1], vec![1], vec![0, 2]];
        let order = reverse_cuthill_mckee(&adj);
        let mut pos = [0; 5];
        for (k, &v) in order.iter().enumerate() {
            pos[v] = k as i64;
        }
        for (v, nb) in adj.iter().enumerate() {
            for &w in nb {
                assert_eq!((pos[v] - pos[w]).abs(), 1);
            }
        }
    }
}

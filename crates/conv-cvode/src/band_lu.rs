//! Band LU factorisation with partial pivoting that skips exact zeros.
//!
//! SUNDIALS' band solver (`SUNDlsMat_bandGBTRF` / `bandGBTRS`) treats every
//! column as if all `lower` sub-diagonals and all `stored_upper` super-diagonals
//! held values. A conveyor's Jacobian does not: the belt's nodes couple only to
//! their neighbours, and only the few columns next to a drive's block reach the
//! full bandwidth that the block forces on the whole matrix. Here each column is
//! worked only down to its last entry that is not exactly zero (and the
//! back-substitution only up from its first), which is where almost all of the
//! band solver's time went (docs/performance.md, "A band solver that skips
//! zeros").
//!
//! The arithmetic is SUNDIALS' own, operation for operation, on the same storage
//! (column `j` starts at `j * ldim`, its diagonal at offset `stored_upper`); the
//! only operations left out are those that add an exact zero (`x + m * 0.0`),
//! which do not change a value. The pivot is the same row, because an entry that
//! is zero is never larger than the largest so far. So the factors and solutions
//! are bit for bit those of SUNDIALS (the tests compare them), up to the sign of
//! a zero. That is why this is a replacement, not an approximation: a run gives
//! the same trace with either solver.

/// The shape of SUNDIALS' band storage for an `n x n` matrix: `stored_upper =
/// min(n - 1, upper + lower)` super-diagonals (room for the fill of pivoting)
/// and `ldim = stored_upper + lower + 1` values per column.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct BandShape {
    pub(crate) n: usize,
    pub(crate) upper: usize,
    pub(crate) lower: usize,
    pub(crate) stored_upper: usize,
    pub(crate) ldim: usize,
}

impl BandShape {
    pub(crate) fn new(n: usize, upper: usize, lower: usize) -> Self {
        assert!(n > 0, "a band matrix needs at least one row");
        let stored_upper = (n - 1).min(upper + lower);
        BandShape {
            n,
            upper,
            lower,
            stored_upper,
            ldim: stored_upper + lower + 1,
        }
    }

    /// Number of `f64` values of the band storage.
    pub(crate) fn storage_len(&self) -> usize {
        self.n * self.ldim
    }

    /// Index of entry `(i, j)` in the band storage (`j - stored_upper <= i <=
    /// j + lower`); the factorisation and solve compute the same offsets
    /// with pointers.
    #[cfg(test)]
    fn at(&self, i: usize, j: usize) -> usize {
        j * self.ldim + i + self.stored_upper - j
    }

    /// Writes `A = I - gamma J` into `a` from the saved Jacobian `jac` (the
    /// same band storage), as `SUNMatCopy` followed by `SUNMatScaleAddI(-gamma)`
    /// would: every entry of the true band is scaled, then one is added on the
    /// diagonal. The rows kept for fill are left to [`BandLu::factor`], which
    /// clears them.
    pub(crate) fn write_system(&self, gamma: f64, jac: &[f64], a: &mut [f64]) {
        assert_eq!(
            a.len(),
            self.storage_len(),
            "band storage has the wrong length"
        );
        assert_eq!(
            jac.len(),
            self.storage_len(),
            "band storage has the wrong length"
        );
        let scale = -gamma;
        let first = self.stored_upper - self.upper;
        let last = self.stored_upper + self.lower;
        for (col_a, col_j) in a
            .chunks_exact_mut(self.ldim)
            .zip(jac.chunks_exact(self.ldim))
        {
            for (out, &value) in col_a[first..=last].iter_mut().zip(&col_j[first..=last]) {
                *out = value * scale;
            }
            col_a[self.stored_upper] += 1.0;
        }
    }
}

/// The factors' bookkeeping: pivots and, per column, how far its non-zero
/// entries reach. The factors themselves stay in the caller's band storage.
#[derive(Debug, Clone)]
pub(crate) struct BandLu {
    shape: BandShape,
    /// Row interchanged with row `k` at step `k`.
    pivots: Vec<usize>,
    /// Per column `k`: the last row `i > k` whose multiplier `L[i, k]` may be
    /// non-zero (`k` when the column has none).
    last_multiplier_row: Vec<usize>,
    /// Per column `k`: the first row `i < k` with `U[i, k]` not exactly zero
    /// (`k` when the column has none above the diagonal).
    first_upper_row: Vec<usize>,
    /// Per row: a column at or beyond its last non-zero entry, updated as
    /// rows are interchanged and eliminated (scratch of `factor`).
    row_reach: Vec<usize>,
}

impl BandLu {
    pub(crate) fn new(shape: BandShape) -> Self {
        BandLu {
            shape,
            pivots: vec![0; shape.n],
            last_multiplier_row: (0..shape.n).collect(),
            first_upper_row: (0..shape.n).collect(),
            row_reach: (0..shape.n).collect(),
        }
    }

    pub(crate) fn shape(&self) -> BandShape {
        self.shape
    }

    /// Factors `a` in place (`P A = L U`, SUNDIALS' layout: the multipliers
    /// `-L[i, k]` below the diagonal, `U` on and above it). Returns
    /// `Err(k + 1)` when the pivot of column `k` is exactly zero, as SUNDIALS
    /// does.
    pub(crate) fn factor(&mut self, a: &mut [f64]) -> Result<(), usize> {
        let shape = self.shape;
        assert_eq!(
            a.len(),
            shape.storage_len(),
            "band storage has the wrong length"
        );
        let (n, smu, ml, ldim) = (shape.n, shape.stored_upper, shape.lower, shape.ldim);
        // The rows above the true band receive the fill of row interchanges;
        // they must start at zero.
        let fill_rows = smu - shape.upper;
        if fill_rows > 0 {
            for column in a.chunks_exact_mut(ldim) {
                column[..fill_rows].fill(0.0);
            }
        }
        self.bound_row_reach(a);
        for k in 0..n - 1 {
            let diag = k * ldim + smu;
            // The last row of column k that is not exactly zero: below it
            // there is nothing to pivot on, scale or eliminate with.
            let below = (n - 1).min(k + ml) - k;
            let count = a[diag + 1..diag + 1 + below]
                .iter()
                .rposition(|&value| value != 0.0)
                .map_or(0, |last| last + 1);
            let low = k + count;
            let mut pivot = k;
            let mut largest = a[diag].abs();
            for (offset, value) in a[diag + 1..diag + 1 + count].iter().enumerate() {
                if value.abs() > largest {
                    pivot = k + 1 + offset;
                    largest = value.abs();
                }
            }
            self.pivots[k] = pivot;
            self.last_multiplier_row[k] = low;
            if a[diag + (pivot - k)] == 0.0 {
                return Err(k + 1);
            }
            if count == 0 {
                // No multipliers (and so no interchange): the rows below are
                // not touched by this step.
                continue;
            }
            let swap = pivot != k;
            if swap {
                a.swap(diag + (pivot - k), diag);
                self.row_reach.swap(k, pivot);
            }
            let mult = -1.0 / a[diag];
            for value in &mut a[diag + 1..diag + 1 + count] {
                *value *= mult;
            }
            // Columns beyond the reach of both interchanged rows hold zeros
            // in rows k and `pivot`: nothing to swap or eliminate there.
            let reach = self.row_reach[k].max(self.row_reach[pivot]);
            let last_col = (k + smu).min(n - 1).min(reach);
            // The column loop is the factorisation's inner loop (a few
            // products per column, so bounds checks and loop set-up cost
            // more than the arithmetic): raw pointers into the storage.
            let base = a.as_mut_ptr();
            // SAFETY: `a` has `n * ldim` values (asserted). Entry (i, j) is at
            // `j * ldim + smu - j + i` and lies in column j's `ldim` values
            // for `j - smu <= i <= j + ml`. Here `k < j <= k + smu` and
            // `j < n`, the rows used are `k`, `pivot` and `k + 1 ..= low`
            // with `pivot, low <= k + ml`: all of them satisfy both bounds.
            // The multipliers (column k) and the targets (column j > k) are
            // distinct values of the one allocation, reached only through
            // `base`.
            unsafe {
                let multipliers = base.add(diag + 1) as *const f64;
                for j in k + 1..last_col + 1 {
                    let row_zero_of_j = base.add(j * ldim + smu - j);
                    let (at_pivot, at_k) = (row_zero_of_j.add(pivot), row_zero_of_j.add(k));
                    let a_kj = *at_pivot;
                    if swap {
                        *at_pivot = *at_k;
                        *at_k = a_kj;
                    }
                    if a_kj != 0.0 {
                        // Rows k + 1 ..= low of column j, against the
                        // multipliers of column k.
                        let targets = row_zero_of_j.add(k + 1);
                        for i in 0..count {
                            *targets.add(i) += a_kj * *multipliers.add(i);
                        }
                    }
                }
            }
            // The eliminated rows now reach as far as the pivot row does.
            let pivot_reach = self.row_reach[k];
            for r in &mut self.row_reach[k + 1..low + 1] {
                *r = (*r).max(pivot_reach);
            }
        }
        self.pivots[n - 1] = n - 1;
        self.last_multiplier_row[n - 1] = n - 1;
        if a[(n - 1) * ldim + smu] == 0.0 {
            return Err(n);
        }
        // The first non-zero row of each column of U: no row above the first
        // one whose reach (final once the row is eliminated) gets to the
        // column can hold an entry there, so the scan starts at that row.
        let mut column = 0;
        for (row, &reach) in self.row_reach.iter().enumerate() {
            while column <= reach.min(n - 1) && column < n {
                self.first_upper_row[column] = row.min(column);
                column += 1;
            }
        }
        for (k, column) in a.chunks_exact(ldim).enumerate() {
            let from = self.first_upper_row[k].max(k.saturating_sub(smu));
            let above = &column[smu - (k - from)..smu];
            self.first_upper_row[k] = from
                + above
                    .iter()
                    .position(|&value| value != 0.0)
                    .unwrap_or(k - from);
        }
        Ok(())
    }

    /// Sets `row_reach[i]` to a column at or beyond the last non-zero entry
    /// of row `i`: the largest column `j` whose first non-zero row is at or
    /// above `i` (a bound, since a column may have zeros inside its range).
    fn bound_row_reach(&mut self, a: &[f64]) {
        let shape = self.shape;
        self.row_reach
            .iter_mut()
            .enumerate()
            .for_each(|(i, r)| *r = i);
        for (j, column) in a.chunks_exact(shape.ldim).enumerate() {
            let from = j.saturating_sub(shape.upper);
            let above = &column[shape.stored_upper - (j - from)..shape.stored_upper];
            let top = from
                + above
                    .iter()
                    .position(|&value| value != 0.0)
                    .unwrap_or(j - from);
            self.row_reach[top] = self.row_reach[top].max(j);
        }
        for i in 1..shape.n {
            self.row_reach[i] = self.row_reach[i].max(self.row_reach[i - 1]);
        }
    }

    /// Solves `A x = b` in place with the factors from [`factor`](Self::factor).
    pub(crate) fn solve(&self, a: &[f64], b: &mut [f64]) {
        let (n, smu, ldim) = (self.shape.n, self.shape.stored_upper, self.shape.ldim);
        assert_eq!(
            a.len(),
            self.shape.storage_len(),
            "band storage has the wrong length"
        );
        assert_eq!(b.len(), n, "right-hand side has the wrong length");
        // The loops are short (a handful of entries per column), so bounds
        // checks and loop set-up were most of the solve's cost: it is
        // written with raw pointers, relying on the bookkeeping's invariants,
        // which `factor` keeps and `new` starts with (whatever a failed
        // factorisation left): `k <= pivots[k] <= min(n - 1, k + lower)`
        // once factored (0 before), `k <= last_multiplier_row[k] <= min(n -
        // 1, k + lower)`, `k - stored_upper <= first_upper_row[k] <= k`.
        debug_assert!(self.bookkeeping_in_bounds());
        let (a, b) = (a.as_ptr(), b.as_mut_ptr());
        // SAFETY: by the invariants above every index is below `n` for `b`
        // and inside column `k`'s `ldim` values (rows k - stored_upper ..= k
        // + lower of column k) for `a`, whose length was asserted to be
        // `n * ldim`; `a` and `b` are distinct slices.
        unsafe {
            // L y = P b.
            for k in 0..n - 1 {
                let pivot = *self.pivots.get_unchecked(k);
                let mult = *b.add(pivot);
                if pivot != k {
                    *b.add(pivot) = *b.add(k);
                    *b.add(k) = mult;
                }
                let count = *self.last_multiplier_row.get_unchecked(k) - k;
                let multipliers = a.add(k * ldim + smu + 1);
                let targets = b.add(k + 1);
                for i in 0..count {
                    *targets.add(i) += mult * *multipliers.add(i);
                }
            }
            // U x = y, from the last row up.
            for k in (0..n).rev() {
                let diag = a.add(k * ldim + smu);
                *b.add(k) /= *diag;
                let mult = -*b.add(k);
                let first = *self.first_upper_row.get_unchecked(k);
                let count = k - first;
                let above = diag.sub(count);
                let targets = b.add(first);
                for i in 0..count {
                    *targets.add(i) += mult * *above.add(i);
                }
            }
        }
    }

    /// The invariants [`solve`](Self::solve) relies on for its indices.
    fn bookkeeping_in_bounds(&self) -> bool {
        let (n, ml, smu) = (self.shape.n, self.shape.lower, self.shape.stored_upper);
        (0..n).all(|k| {
            let top = (n - 1).min(k + ml);
            self.pivots[k] <= top
                && (k..=top).contains(&self.last_multiplier_row[k])
                && (k.saturating_sub(smu)..=k).contains(&self.first_upper_row[k])
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use sundials_sys as sys;

    /// A small deterministic generator (no dependency for a test's noise).
    struct Lcg(u64);
    impl Lcg {
        fn next(&mut self) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((self.0 >> 11) as f64) / ((1u64 << 53) as f64)
        }
    }

    /// A band matrix shaped like a conveyor's: a narrow chain everywhere, a
    /// block that reaches the full bandwidth around one place, and some
    /// exact zeros inside the band; weak diagonals so that pivoting happens.
    fn conveyor_like(lu: &BandShape, seed: u64, block_at: usize) -> Vec<f64> {
        let mut rng = Lcg(seed);
        let mut a = vec![0.0; lu.storage_len()];
        for j in 0..lu.n {
            let top = j.saturating_sub(lu.upper);
            let bottom = (lu.n - 1).min(j + lu.lower);
            for i in top..=bottom {
                let near = i.abs_diff(j) <= 2;
                let in_block = i.abs_diff(block_at) <= lu.lower && j.abs_diff(block_at) <= lu.upper;
                if (near || in_block) && rng.next() > 0.15 {
                    let diagonal = if i == j { 0.2 } else { 0.0 };
                    a[lu.at(i, j)] = rng.next() * 2.0 - 1.0 + diagonal;
                }
            }
        }
        a
    }

    /// SUNDIALS' own factorisation and solve on a copy, for comparison.
    fn sundials_factor_solve(
        lu: &BandShape,
        a: &[f64],
        b: &[f64],
    ) -> (Vec<f64>, Vec<f64>, sys::sunindextype) {
        let mut a = a.to_vec();
        let mut b = b.to_vec();
        let base = a.as_mut_ptr();
        let mut cols: Vec<*mut f64> = (0..lu.n).map(|j| base.wrapping_add(j * lu.ldim)).collect();
        let mut pivots = vec![0 as sys::sunindextype; lu.n];
        let n = lu.n as sys::sunindextype;
        // SAFETY: `cols` points at `n` columns of `ldim` values each inside
        // `a`, which outlives both calls; `pivots` and `b` have `n` entries.
        let flag = unsafe {
            let flag = sys::SUNDlsMat_bandGBTRF(
                cols.as_mut_ptr(),
                n,
                lu.upper as sys::sunindextype,
                lu.lower as sys::sunindextype,
                lu.stored_upper as sys::sunindextype,
                pivots.as_mut_ptr(),
            );
            if flag == 0 {
                sys::SUNDlsMat_bandGBTRS(
                    cols.as_mut_ptr(),
                    n,
                    lu.stored_upper as sys::sunindextype,
                    lu.lower as sys::sunindextype,
                    pivots.as_mut_ptr(),
                    b.as_mut_ptr(),
                );
            }
            flag
        };
        (a, b, flag)
    }

    #[test]
    fn factors_and_solutions_are_bit_for_bit_sundials() {
        // The conveyor's own shape (56 states, 11 + 9), a few edge shapes, and
        // 300 drawn at random, each with the wide block at both ends and inside.
        let mut shapes = vec![
            (56, 11, 9),
            (40, 11, 9),
            (7, 3, 2),
            (25, 1, 1),
            (12, 0, 4),
            (30, 6, 0),
            (1, 0, 0),
        ];
        let mut rng = Lcg(2026);
        for _ in 0..300 {
            let n = 2 + (rng.next() * 60.0) as usize;
            let upper = ((rng.next() * 12.0) as usize).min(n - 1);
            let lower = ((rng.next() * 12.0) as usize).min(n - 1);
            shapes.push((n, upper, lower));
        }
        for (seed, (n, upper, lower)) in shapes.into_iter().enumerate() {
            for block_at in [0, n / 2, n - 1] {
                let shape = BandShape::new(n, upper, lower);
                let mut lu = BandLu::new(shape);
                let a0 = conveyor_like(&shape, seed as u64 * 31 + block_at as u64, block_at);
                let b0: Vec<f64> = (0..n).map(|i| (i as f64 * 0.37).sin() + 0.5).collect();
                let (a_ref, b_ref, flag) = sundials_factor_solve(&shape, &a0, &b0);
                let mut a = a0.clone();
                let mut b = b0.clone();
                let ours = lu.factor(&mut a);
                assert_eq!(ours.err().unwrap_or(0) as sys::sunindextype, flag);
                if flag != 0 {
                    continue;
                }
                lu.solve(&a, &mut b);
                // `==` on f64 treats -0.0 and 0.0 as equal, the one difference
                // skipping an exact zero may leave.
                for (k, (x, y)) in a.iter().zip(&a_ref).enumerate() {
                    let (i, j) = (k % shape.ldim, k / shape.ldim);
                    // Storage outside the matrix (above row 0, below row n - 1)
                    // is not part of the factors.
                    let row = (i + j) as isize - shape.stored_upper as isize;
                    if row < 0 || row >= n as isize {
                        continue;
                    }
                    assert!(
                        x == y,
                        "factor entry ({row}, {j}): {x} vs {y} (n {n}, block {block_at})"
                    );
                }
                for (i, (x, y)) in b.iter().zip(&b_ref).enumerate() {
                    assert!(x == y, "solution {i}: {x} vs {y} (n {n}, block {block_at})");
                }
            }
        }
    }

    #[test]
    fn solves_a_system_with_a_known_solution() {
        // Independent of SUNDIALS: A x = b with x chosen, b = A x by hand.
        let (n, upper, lower) = (9, 2, 3);
        let shape = BandShape::new(n, upper, lower);
        let mut lu = BandLu::new(shape);
        let a0 = conveyor_like(&shape, 7, 4);
        let x: Vec<f64> = (0..n).map(|i| 1.0 + i as f64).collect();
        let mut b = vec![0.0; n];
        for j in 0..n {
            for i in j.saturating_sub(upper)..=(n - 1).min(j + lower) {
                b[i] += a0[shape.at(i, j)] * x[j];
            }
        }
        let mut a = a0.clone();
        lu.factor(&mut a).expect("the test matrix is regular");
        lu.solve(&a, &mut b);
        for (i, (got, want)) in b.iter().zip(&x).enumerate() {
            assert!(
                (got - want).abs() < 1e-9 * want,
                "x[{i}] = {got}, want {want}"
            );
        }
    }

    #[test]
    fn a_zero_column_is_reported_as_sundials_does() {
        let shape = BandShape::new(4, 1, 1);
        let mut lu = BandLu::new(shape);
        let mut a = vec![0.0; shape.storage_len()];
        for j in 0..4 {
            if j != 2 {
                a[shape.at(j, j)] = 1.0;
            }
        }
        let (_, _, flag) = sundials_factor_solve(&shape, &a, &[1.0; 4]);
        assert_eq!(lu.factor(&mut a), Err(3));
        assert_eq!(flag, 3);
    }

    #[test]
    fn write_system_is_copy_then_scale_add_identity() {
        let lu = BandShape::new(6, 2, 1);
        let jac: Vec<f64> = (0..lu.storage_len())
            .map(|k| k as f64 * 0.25 - 3.0)
            .collect();
        let mut a = vec![f64::NAN; lu.storage_len()];
        lu.write_system(0.5, &jac, &mut a);
        for j in 0..6usize {
            for i in j.saturating_sub(2)..=(5usize).min(j + 1) {
                let want = jac[lu.at(i, j)] * -0.5 + if i == j { 1.0 } else { 0.0 };
                assert_eq!(a[lu.at(i, j)], want);
            }
        }
    }
}

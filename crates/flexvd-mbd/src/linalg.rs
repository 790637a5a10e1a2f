//! Allocation-free dense Cholesky factorization and solves on caller-owned storage.
//! nalgebra's `Cholesky` consumes and returns matrices, which would allocate in the step
//! loop with dynamically sized blocks; these few loops work in place instead.
//! Failures come back as data (the index of the first non-positive pivot).

use nalgebra::DMatrix;

/// Factor the symmetric positive definite `a` in place: on success the lower triangle
/// holds `L` with `a = L L^T` (the strict upper triangle is left untouched).
/// A pivot `d_k <= rel_tol * a_kk` (the squared sine of the angle between row `k` and the
/// span of rows `0..k`, in the metric of `a`) is reported as `Err(k)`.
pub fn cholesky_in_place(a: &mut DMatrix<f64>, rel_tol: f64) -> Result<(), usize> {
    let n = a.nrows();
    for j in 0..n {
        let orig = a[(j, j)];
        let mut d = orig;
        for k in 0..j {
            let l = a[(j, k)];
            d -= l * l;
        }
        if !(d > rel_tol * orig.abs()) || !(d > 0.0) {
            return Err(j);
        }
        let ljj = d.sqrt();
        a[(j, j)] = ljj;
        for i in (j + 1)..n {
            let mut s = a[(i, j)];
            for k in 0..j {
                s -= a[(i, k)] * a[(j, k)];
            }
            a[(i, j)] = s / ljj;
        }
    }
    Ok(())
}

/// Solve `L L^T x = b` in place with the factor from [`cholesky_in_place`]. Both sweeps
/// walk columns of `L` (contiguous in nalgebra's column-major storage): this solve runs
/// dozens of times per right-hand side (one per constraint row and body).
pub fn cholesky_solve_in_place(l: &DMatrix<f64>, b: &mut [f64]) {
    let n = l.nrows();
    cholesky_solve_columns_in_place(l, &mut b[..n]);
}

/// [`cholesky_solve_in_place`] for several right-hand sides at once, stored one after the
/// other in `b` (column-major, `l.nrows()` each; e.g. a `DMatrix`'s slice): one pass over
/// the factor for all of them. Each column sees the very operations of the single solve in
/// the same order (the same result bit for bit). The 7 x 7 blocks of rigid bodies get a
/// copy of the loops compiled for that size (fully unrolled).
pub fn cholesky_solve_columns_in_place(l: &DMatrix<f64>, b: &mut [f64]) {
    let n = l.nrows();
    if n == 0 {
        return;
    }
    debug_assert_eq!(b.len() % n, 0);
    match n {
        7 => solve_columns(l.as_slice(), 7, b),
        _ => solve_columns(l.as_slice(), n, b),
    }
}

/// [`cholesky_solve_in_place`] for `M` right-hand sides stored interleaved in `b`:
/// `b[i * M + r]` is entry `i` of column `r` (the slice of a column-major `M x n` matrix,
/// e.g. a joint's Jacobian block, is its transpose in this layout). The `M` columns go
/// through the sweeps side by side (SIMD lanes), each seeing the very operations of the
/// single solve in the same order, so each column's result is the same bit for bit
/// (the dot products start from -0.0 as `Iterator::sum` does).
pub fn cholesky_solve_interleaved<const M: usize>(l: &DMatrix<f64>, b: &mut [f64]) {
    let n = l.nrows();
    debug_assert_eq!(b.len(), n * M);
    match n {
        7 => solve_interleaved::<M>(l.as_slice(), 7, b),
        _ => solve_interleaved::<M>(l.as_slice(), n, b),
    }
}

/// `L y = b` in place (forward substitution) with the factor from [`cholesky_in_place`].
pub fn lower_solve_in_place(l: &DMatrix<f64>, b: &mut [f64]) {
    let n = l.nrows();
    let a = l.as_slice();
    for k in 0..n {
        let col = &a[k * n..(k + 1) * n];
        let yk = b[k] / col[k];
        b[k] = yk;
        for (bi, lik) in b[k + 1..n].iter_mut().zip(&col[k + 1..]) {
            *bi -= lik * yk;
        }
    }
}

/// `L^T x = y` in place (back substitution) with the factor from [`cholesky_in_place`]:
/// after [`lower_solve_in_place`], the solve of `L L^T x = b`.
pub fn upper_solve_in_place(l: &DMatrix<f64>, b: &mut [f64]) {
    let n = l.nrows();
    let a = l.as_slice();
    for i in (0..n).rev() {
        let col = &a[i * n..(i + 1) * n];
        let s: f64 = col[i + 1..]
            .iter()
            .zip(&b[i + 1..n])
            .map(|(l, x)| l * x)
            .sum();
        b[i] = (b[i] - s) / col[i];
    }
}

#[inline(always)]
fn solve_interleaved<const M: usize>(a: &[f64], n: usize, b: &mut [f64]) {
    let b = &mut b[..n * M];
    // L y = b: column-oriented forward substitution.
    for k in 0..n {
        let col = &a[k * n..(k + 1) * n];
        let mut yk = [0.0; M];
        for r in 0..M {
            yk[r] = b[k * M + r] / col[k];
            b[k * M + r] = yk[r];
        }
        for i in k + 1..n {
            let lik = col[i];
            let bi = &mut b[i * M..(i + 1) * M];
            for r in 0..M {
                bi[r] -= lik * yk[r];
            }
        }
    }
    // L^T x = y: row i of L^T is column i of L.
    for i in (0..n).rev() {
        let col = &a[i * n..(i + 1) * n];
        let mut s = [-0.0; M];
        for j in i + 1..n {
            let l = col[j];
            let bj = &b[j * M..(j + 1) * M];
            for r in 0..M {
                s[r] += l * bj[r];
            }
        }
        for r in 0..M {
            b[i * M + r] = (b[i * M + r] - s[r]) / col[i];
        }
    }
}

#[inline(always)]
fn solve_columns(a: &[f64], n: usize, b: &mut [f64]) {
    // L y = b: column-oriented forward substitution.
    for k in 0..n {
        let col = &a[k * n..(k + 1) * n];
        for x in b.chunks_exact_mut(n) {
            let yk = x[k] / col[k];
            x[k] = yk;
            for (bi, lik) in x[k + 1..].iter_mut().zip(&col[k + 1..]) {
                *bi -= lik * yk;
            }
        }
    }
    // L^T x = y: row i of L^T is column i of L.
    for i in (0..n).rev() {
        let col = &a[i * n..(i + 1) * n];
        for x in b.chunks_exact_mut(n) {
            let s: f64 = col[i + 1..]
                .iter()
                .zip(&x[i + 1..])
                .map(|(l, x)| l * x)
                .sum();
            x[i] = (x[i] - s) / col[i];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_an_spd_system_and_flags_a_dependent_row() {
        let b = DMatrix::from_row_slice(3, 3, &[2.0, 1.0, 0.0, 1.0, 3.0, 1.0, 0.0, 1.0, 4.0]);
        let mut l = b.clone();
        cholesky_in_place(&mut l, 1e-12).unwrap();
        let mut x = [1.0, 2.0, 3.0];
        cholesky_solve_in_place(&l, &mut x);
        let r = &b * nalgebra::DVector::from_column_slice(&x)
            - nalgebra::DVector::from_column_slice(&[1.0, 2.0, 3.0]);
        // Round-off on a matrix with condition number ~5.
        assert!(r.norm() < 1e-14);
        // Rank 2: the third row of a Gram matrix of (e1, e2, e1 + e2).
        let g = DMatrix::from_row_slice(3, 3, &[1.0, 0.0, 1.0, 0.0, 1.0, 1.0, 1.0, 1.0, 2.0]);
        let mut l = g.clone();
        assert_eq!(cholesky_in_place(&mut l, 1e-12), Err(2));
    }

    /// The single solve as it was written before the multi-right-hand-side versions.
    fn solve_one(l: &DMatrix<f64>, b: &mut [f64]) {
        let n = l.nrows();
        let a = l.as_slice();
        for k in 0..n {
            let col = &a[k * n..(k + 1) * n];
            let yk = b[k] / col[k];
            b[k] = yk;
            for (bi, lik) in b[k + 1..].iter_mut().zip(&col[k + 1..]) {
                *bi -= lik * yk;
            }
        }
        for i in (0..n).rev() {
            let col = &a[i * n..(i + 1) * n];
            let s: f64 = col[i + 1..]
                .iter()
                .zip(&b[i + 1..])
                .map(|(l, x)| l * x)
                .sum();
            b[i] = (b[i] - s) / col[i];
        }
    }

    /// Column-stacked and interleaved solves give each column exactly the single solve's
    /// bits (sizes 1, 7 (the unrolled copy), 11; right sides with signed zeros).
    #[test]
    fn multi_right_hand_side_solves_match_single_solves_bit_for_bit() {
        let bits = |a: &[f64]| a.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        for n in [1usize, 7, 11] {
            let r = DMatrix::from_fn(n, n, |i, j| ((i * 7 + j * 3) as f64 * 0.37).sin());
            let mut l = &r * r.transpose() + DMatrix::identity(n, n) * n as f64;
            cholesky_in_place(&mut l, 1e-12).unwrap();
            let cols: Vec<Vec<f64>> = (0..5)
                .map(|c| {
                    (0..n)
                        .map(|i| {
                            if (i + c) % 4 == 0 {
                                -0.0
                            } else {
                                ((i * 5 + c) as f64).cos()
                            }
                        })
                        .collect()
                })
                .collect();
            let singles: Vec<Vec<f64>> = cols
                .iter()
                .map(|c| {
                    let mut x = c.clone();
                    solve_one(&l, &mut x);
                    x
                })
                .collect();
            let mut stacked: Vec<f64> = cols.concat();
            cholesky_solve_columns_in_place(&l, &mut stacked);
            let mut inter = vec![0.0; 5 * n];
            for (c, col) in cols.iter().enumerate() {
                for i in 0..n {
                    inter[i * 5 + c] = col[i];
                }
            }
            cholesky_solve_interleaved::<5>(&l, &mut inter);
            for c in 0..5 {
                assert_eq!(
                    bits(&stacked[c * n..(c + 1) * n]),
                    bits(&singles[c]),
                    "n {n}"
                );
                let x: Vec<f64> = (0..n).map(|i| inter[i * 5 + c]).collect();
                assert_eq!(bits(&x), bits(&singles[c]), "n {n}");
            }
        }
    }
}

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
    let a = l.as_slice();
    let b = &mut b[..n];
    // L y = b: column-oriented forward substitution.
    for k in 0..n {
        let col = &a[k * n..(k + 1) * n];
        let yk = b[k] / col[k];
        b[k] = yk;
        for (bi, lik) in b[k + 1..].iter_mut().zip(&col[k + 1..]) {
            *bi -= lik * yk;
        }
    }
    // L^T x = y: row i of L^T is column i of L.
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
}

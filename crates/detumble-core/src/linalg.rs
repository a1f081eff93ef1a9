//! In-place dense Cholesky factorisation and solves on preallocated column-major buffers.
//!
//! Written by hand because nalgebra's `Cholesky` consumes its matrix (a move per call, and for
//! dynamic sizes a fresh allocation when the matrix is rebuilt); the step loop needs a factor
//! that lives in the workspace and is overwritten in place. The factor is stored as the upper
//! triangle U (`A = Uᵀ U`) so that every inner loop runs over a contiguous column slice.
//! Owns only numerics, no model types.

use nalgebra::DMatrix;

#[inline]
fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Overwrites the upper triangle of the `n x n` matrix `a` with U, `A = Uᵀ U` (only the upper
/// triangle of `A` is read). Returns the index of the first non-positive pivot if `A` is not
/// positive definite. The strict lower triangle is left untouched. `inv_diag[i]` receives
/// `1 / U[i,i]`: divisions dominate a small factorisation, so they are done once here.
pub fn cholesky_in_place(
    a: &mut DMatrix<f64>,
    n: usize,
    inv_diag: &mut [f64],
) -> Result<(), usize> {
    debug_assert!(a.nrows() == n && a.ncols() == n);
    let s = a.as_mut_slice();
    for j in 0..n {
        let (left, right) = s.split_at_mut(j * n);
        let col_j = &mut right[..n];
        for i in 0..j {
            let col_i = &left[i * n..i * n + n];
            let v = (col_j[i] - dot(&col_i[..i], &col_j[..i])) * inv_diag[i];
            col_j[i] = v;
        }
        let d = col_j[j] - dot(&col_j[..j], &col_j[..j]);
        if d.is_nan() || d <= 0.0 {
            return Err(j);
        }
        let r = d.sqrt();
        col_j[j] = r;
        inv_diag[j] = 1.0 / r;
    }
    Ok(())
}

/// Solves `Uᵀ U x = b` in place (`b` becomes `x`) with the factor left by [`cholesky_in_place`].
pub fn cholesky_solve_in_place(u: &DMatrix<f64>, inv_diag: &[f64], n: usize, b: &mut [f64]) {
    let s = u.as_slice();
    for i in 0..n {
        let col = &s[i * n..i * n + n];
        b[i] = (b[i] - dot(&col[..i], &b[..i])) * inv_diag[i];
    }
    for i in (0..n).rev() {
        let col = &s[i * n..i * n + n];
        let x = b[i] * inv_diag[i];
        b[i] = x;
        for (bk, uk) in b[..i].iter_mut().zip(&col[..i]) {
            *bk -= uk * x;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use nalgebra::DVector;

    #[test]
    fn solves_spd_system() {
        let m = DMatrix::from_row_slice(
            4,
            4,
            &[
                4.0, 1.0, 0.5, 0.1, 1.0, 3.0, 0.2, -0.3, 0.5, 0.2, 2.0, 0.4, 0.1, -0.3, 0.4, 5.0,
            ],
        );
        let b = DVector::from_vec(vec![1.0, -2.0, 0.5, 3.0]);
        let mut f = m.clone();
        let mut inv = [0.0; 4];
        cholesky_in_place(&mut f, 4, &mut inv).unwrap();
        let mut x = b.clone();
        cholesky_solve_in_place(&f, &inv, 4, x.as_mut_slice());
        assert_relative_eq!(&m * &x, b, epsilon = 1e-14);
    }

    #[test]
    fn rejects_indefinite() {
        let mut m = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 1.0]);
        assert_eq!(cholesky_in_place(&mut m, 2, &mut [0.0; 2]), Err(1));
    }
}

//! In-place dense Cholesky factorisation and solves on preallocated column-major buffers.
//!
//! Written by hand because nalgebra's `Cholesky` consumes its matrix (a move per call, and for
//! dynamic sizes a fresh allocation when the matrix is rebuilt); the step loop needs a factor
//! that lives in the workspace and is overwritten in place. Owns only numerics, no model types.

use nalgebra::DMatrix;

/// Overwrites the lower triangle of the `n x n` leading block of `a` with its Cholesky factor L
/// (`A = L Lᵀ`). Returns the index of the first non-positive pivot if `A` is not positive
/// definite. The strict upper triangle is left untouched.
pub fn cholesky_in_place(a: &mut DMatrix<f64>, n: usize) -> Result<(), usize> {
    for j in 0..n {
        let mut d = a[(j, j)];
        for k in 0..j {
            let l = a[(j, k)];
            d -= l * l;
        }
        if d.is_nan() || d <= 0.0 {
            return Err(j);
        }
        let d = d.sqrt();
        a[(j, j)] = d;
        let inv = 1.0 / d;
        for i in (j + 1)..n {
            let mut s = a[(i, j)];
            for k in 0..j {
                s -= a[(i, k)] * a[(j, k)];
            }
            a[(i, j)] = s * inv;
        }
    }
    Ok(())
}

/// Solves `L Lᵀ x = b` in place (`b` becomes `x`) with the factor left by [`cholesky_in_place`].
pub fn cholesky_solve_in_place(l: &DMatrix<f64>, n: usize, b: &mut [f64]) {
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= l[(i, k)] * b[k];
        }
        b[i] = s / l[(i, i)];
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in (i + 1)..n {
            s -= l[(k, i)] * b[k];
        }
        b[i] = s / l[(i, i)];
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use nalgebra::DVector;

    #[test]
    fn solves_spd_system() {
        let m = DMatrix::from_row_slice(3, 3, &[4.0, 1.0, 0.5, 1.0, 3.0, 0.2, 0.5, 0.2, 2.0]);
        let b = DVector::from_vec(vec![1.0, -2.0, 0.5]);
        let mut f = m.clone();
        cholesky_in_place(&mut f, 3).unwrap();
        let mut x = b.clone();
        cholesky_solve_in_place(&f, 3, x.as_mut_slice());
        assert_relative_eq!(&m * &x, b, epsilon = 1e-14);
    }

    #[test]
    fn rejects_indefinite() {
        let mut m = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 1.0]);
        assert_eq!(cholesky_in_place(&mut m, 2), Err(1));
    }
}

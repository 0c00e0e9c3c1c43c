//! Small dense solves on fixed-size matrices, without a panicking path: the Cholesky
//! factorization and its solve/inverse (the EKF's innovation, the estimator's normal
//! equations, the paper method's damped Gauss–Newton step) and the LU solve with partial
//! pivoting (the exact outgoing-velocity solver's Newton step).
//!
//! nalgebra's `cholesky()`, `lu()` and `symmetric_eigenvalues()` are generic over dynamic
//! shapes and keep their shape asserts and bounds checks in the image (the firmware's
//! `panic_bounds_check`, `assert_failed` and `unwrap_failed`: `docs/firmware.md`). These are
//! the same algorithms on `[[T; N]; N]` column arrays (nalgebra's `ArrayStorage` layout), with
//! **the same floating-point operations in the same order**, so the results are bit for bit
//! nalgebra's (checked in the tests): nothing the controller computes changes.

use nalgebra::{SMatrix, SVector};

use crate::math::Real;

/// The Cholesky factor `L` (lower triangle, column-major; the strict upper triangle is
/// left as given and never read) of the symmetric matrix `a`, of which only the lower
/// triangle is read. `None` when a pivot is zero, negative or NaN (not positive definite):
/// nalgebra's `Cholesky::new`.
pub fn cholesky<T: Real, const N: usize>(a: &SMatrix<T, N, N>) -> Option<Cholesky<T, N>> {
    let mut cols = a.data.0;
    for j in 0..N {
        let (left, right) = cols.split_at_mut_checked(j)?;
        let col_j = right.first_mut()?;
        for col_k in left.iter() {
            let factor = -*col_k.get(j)?;
            for (y, x) in col_j.iter_mut().zip(col_k.iter()).skip(j) {
                *y = factor * *x + *y;
            }
        }
        let diag = *col_j.get(j)?;
        // simba's `try_sqrt`: `None` below zero and for NaN; nalgebra also refuses zero.
        if diag.partial_cmp(&T::zero()) != Some(core::cmp::Ordering::Greater) {
            return None;
        }
        let denom = diag.sqrt();
        *col_j.get_mut(j)? = denom;
        for y in col_j.iter_mut().skip(j + 1) {
            *y /= denom;
        }
    }
    Some(Cholesky { cols })
}

/// A Cholesky factorization `A = L Lᵀ` ([`cholesky`]).
#[derive(Clone, Copy, Debug)]
pub struct Cholesky<T: Real, const N: usize> {
    /// `L` column by column.
    cols: [[T; N]; N],
}

impl<T: Real, const N: usize> Cholesky<T, N> {
    /// `x` with `A x = b`: `L y = b` forward, then `Lᵀ x = y` backward (nalgebra's
    /// `Cholesky::solve`).
    pub fn solve(&self, b: &SVector<T, N>) -> SVector<T, N> {
        let mut x = b.data.0;
        if let Some(col) = x.first_mut() {
            self.solve_in_place(col);
        }
        SVector::from_data(nalgebra::ArrayStorage(x))
    }

    /// `A⁻¹` (nalgebra's `Cholesky::inverse`: the solve of each column of the identity).
    pub fn inverse(&self) -> SMatrix<T, N, N> {
        let mut cols = [[T::zero(); N]; N];
        for (j, col) in cols.iter_mut().enumerate() {
            if let Some(one) = col.get_mut(j) {
                *one = T::one();
            }
            self.solve_in_place(col);
        }
        SMatrix::from_data(nalgebra::ArrayStorage(cols))
    }

    fn solve_in_place(&self, b: &mut [T; N]) {
        // L y = b.
        for (i, col) in self.cols.iter().enumerate() {
            let (Some(bi), Some(lii)) = (b.get_mut(i), col.get(i)) else {
                return;
            };
            let coeff = *bi / *lii;
            *bi = coeff;
            for (y, l) in b.iter_mut().zip(col.iter()).skip(i + 1) {
                *y = -coeff * *l + *y;
            }
        }
        // Lᵀ x = y: nalgebra's dot product of the column below the diagonal with the
        // solved part, summed from zero in order.
        for (i, col) in self.cols.iter().enumerate().rev() {
            let dot = col
                .iter()
                .zip(b.iter())
                .skip(i + 1)
                .fold(T::zero(), |s, (l, x)| s + *l * *x);
            let (Some(bi), Some(lii)) = (b.get_mut(i), col.get(i)) else {
                return;
            };
            *bi = (*bi - dot) / *lii;
        }
    }
}

/// `true` when the symmetric `a` (lower triangle read) is positive definite.
pub fn positive_definite<T: Real, const N: usize>(a: &SMatrix<T, N, N>) -> bool {
    cholesky(a).is_some()
}

/// `x` with `A x = b` by LU with partial pivoting (nalgebra's `a.lu().solve(b)`: the
/// largest magnitude of the column as the pivot, the first one on a tie; a zero column
/// skipped), `None` when `U` has a zero on its diagonal (singular).
pub fn lu_solve<T: Real, const N: usize>(
    a: &SMatrix<T, N, N>,
    b: &SVector<T, N>,
) -> Option<SVector<T, N>> {
    let mut cols = a.data.0;
    let [mut x] = b.data.0;
    for i in 0..N {
        let col_i = cols.get(i)?;
        let mut piv = i;
        let mut best = col_i.get(i)?.abs();
        for (r, v) in col_i.iter().enumerate().skip(i + 1) {
            if v.abs() > best {
                best = v.abs();
                piv = r;
            }
        }
        let diag = *col_i.get(piv)?;
        if diag.is_zero() {
            continue;
        }
        if piv != i {
            // The row swap of every column, and of the right-hand side (nalgebra applies
            // the recorded swaps to it in the same order).
            for row in cols.iter_mut().chain(core::iter::once(&mut x)) {
                if let Ok([a, b]) = row.get_disjoint_mut([i, piv]) {
                    core::mem::swap(a, b);
                }
            }
        }
        let inv_diag = T::one() / diag;
        let (left, right) = cols.split_at_mut_checked(i + 1)?;
        let coeffs = left.last_mut()?;
        for c in coeffs.iter_mut().skip(i + 1) {
            *c *= inv_diag;
        }
        for col_k in right.iter_mut() {
            let p = -*col_k.get(i)?;
            for (y, c) in col_k.iter_mut().zip(coeffs.iter()).skip(i + 1) {
                *y = p * *c + *y;
            }
        }
    }
    // L y = P b (unit diagonal: nalgebra divides by one, exactly).
    for (i, col) in cols.iter().enumerate() {
        let coeff = *x.get(i)?;
        for (y, l) in x.iter_mut().zip(col.iter()).skip(i + 1) {
            *y = -coeff * *l + *y;
        }
    }
    // U x = y, refused on a zero pivot.
    if cols
        .iter()
        .enumerate()
        .any(|(i, col)| col.get(i).is_none_or(|d| d.is_zero()))
    {
        return None;
    }
    for (i, col) in cols.iter().enumerate().rev() {
        let xi = x.get_mut(i)?;
        let coeff = *xi / *col.get(i)?;
        *xi = coeff;
        for (y, u) in x.iter_mut().zip(col.iter()).take(i) {
            *y = -coeff * *u + *y;
        }
    }
    Some(SVector::from_data(nalgebra::ArrayStorage([x])))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::Rng;
    use nalgebra::{Matrix3, SMatrix, SVector, Vector3};

    fn random<const N: usize>(rng: &mut Rng) -> SMatrix<f64, N, N> {
        SMatrix::from_fn(|_, _| rng.range(-2.0, 2.0))
    }

    /// Bit for bit nalgebra's results (the controller's numbers must not move).
    #[test]
    fn cholesky_matches_nalgebra_bitwise() {
        let mut rng = Rng::new(0x11a1_9e00_0016);
        let (mut pd, mut not) = (0, 0);
        for k in 0..2000 {
            let g = random::<7>(&mut rng);
            // SPD most of the time; indefinite every 4th.
            let a = if k % 4 == 0 {
                g + g.transpose()
            } else {
                g * g.transpose()
            };
            let b = SVector::<f64, 7>::from_fn(|_, _| rng.range(-1.0, 1.0));
            let ours = cholesky(&a);
            assert_eq!(ours.is_some(), a.cholesky().is_some(), "{a}");
            assert_eq!(positive_definite(&a), ours.is_some());
            if let (Some(o), Some(n)) = (ours, a.cholesky()) {
                assert_eq!(o.solve(&b), n.solve(&b));
                assert_eq!(o.inverse(), n.inverse());
                pd += 1;
            } else {
                not += 1;
            }
            let a3: Matrix3<f64> = a.fixed_view::<3, 3>(0, 0).into_owned();
            if let (Some(o), Some(n)) = (cholesky(&a3), a3.cholesky()) {
                assert_eq!(o.inverse(), n.inverse());
            }
        }
        assert!(pd > 1000 && not > 100, "{pd} {not}");
        assert!(cholesky(&Matrix3::<f64>::zeros()).is_none());
        assert!(cholesky(&Matrix3::from_element(f64::NAN)).is_none());
    }

    #[test]
    fn lu_solve_matches_nalgebra_bitwise() {
        let mut rng = Rng::new(0x10_5e1f_0016);
        for k in 0..4000 {
            let mut a: Matrix3<f64> = random(&mut rng);
            if k % 10 == 0 {
                // Singular: a repeated column, or a zero one.
                let c = a.column(0).into_owned();
                a.set_column(2, &if k % 20 == 0 { c } else { Vector3::zeros() });
            }
            let b = Vector3::from_fn(|_, _| rng.range(-1.0, 1.0));
            let ours = lu_solve(&a, &b);
            let theirs = a.lu().solve(&b);
            assert_eq!(ours, theirs, "{a}");
            let a7: SMatrix<f64, 7, 7> = random(&mut rng);
            let b7 = SVector::<f64, 7>::from_fn(|_, _| rng.range(-1.0, 1.0));
            assert_eq!(lu_solve(&a7, &b7), a7.lu().solve(&b7));
        }
        let f: Matrix3<f32> = Matrix3::new(0.0, 2.0, 1.0, 1.0, 0.0, 3.0, 4.0, 1.0, 0.0);
        let b = Vector3::new(1.0f32, 2.0, 3.0);
        assert_eq!(lu_solve(&f, &b), f.lu().solve(&b));
        assert!(lu_solve(&Matrix3::<f64>::zeros(), &b.cast()).is_none());
    }
}

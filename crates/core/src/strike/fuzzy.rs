//! The generic multi-objective fuzzy decision of Su et al. (eqs 1-7).
//!
//! `n` criteria (rows, smaller is better) are evaluated on `m` candidates (columns). Each
//! row is normalised to relative deviations δ ∈ [0, 1] from its best value, the rows are
//! weighted, and the candidate closest to the ideal (every criterion at its row minimum) wins.

use super::error::StrikeError;
use crate::math::{Real, lit};

/// Chooses the best of `m` candidates under `n` criteria (Su, eqs 1-7).
///
/// - `criteria`: the matrix F of eq 2 in row-major order, `criteria[i * m + j]` = f_ij, the
///   i-th criterion of the j-th candidate; smaller is better.
/// - `weights`: the fuzzy importance subset A = (a_1 … a_n) of eq 5, one per criterion,
///   `a_i ≥ 0`, not all zero.
/// - `distances`: output, length `m`: d_j of eq 6 for every candidate.
///
/// Returns the index j* of the smallest d_j (eq 7); ties go to the lowest index.
///
/// Eq 3 normalises δ_ij = (f_ij − min_j f_ij) / (max_j f_ij − min_j f_ij); a row whose values
/// are all equal carries no information and gives δ_ij = 0 (our reading, `seed-notes.md`).
/// Eq 6: d_j = (1/ā) sqrt(Σ_i (a_i δ_ij)²) with ā = (Σ_i a_i)/n; it is evaluated as
/// sqrt(Σ_i ((a_i/ā) δ_ij)²), the same value without overflow for huge weights.
///
/// Errors ([`StrikeError::InvalidInput`]): `n` or `m` zero, `criteria.len() != n·m`,
/// `weights.len() != n`, `distances.len() != m`, a NaN or infinite criterion or weight, a
/// negative weight, or a zero mean weight.
pub fn fuzzy_decide<T: Real>(
    criteria: &[T],
    n: usize,
    m: usize,
    weights: &[T],
    distances: &mut [T],
) -> Result<usize, StrikeError> {
    if n == 0 {
        return Err(StrikeError::InvalidInput("no criteria (n = 0)"));
    }
    if m == 0 {
        return Err(StrikeError::InvalidInput("no candidates (m = 0)"));
    }
    if n.checked_mul(m) != Some(criteria.len()) {
        return Err(StrikeError::InvalidInput("criteria length is not n·m"));
    }
    if weights.len() != n {
        return Err(StrikeError::InvalidInput("weights length is not n"));
    }
    if distances.len() != m {
        return Err(StrikeError::InvalidInput("distances length is not m"));
    }
    if criteria.iter().any(|f| !f.is_finite()) {
        return Err(StrikeError::InvalidInput("criterion is NaN or infinite"));
    }
    if weights.iter().any(|a| !a.is_finite()) {
        return Err(StrikeError::InvalidInput("weight is NaN or infinite"));
    }
    if weights.iter().any(|a| *a < T::zero()) {
        return Err(StrikeError::InvalidInput("weight is negative"));
    }
    // ā = Σ a_i / n (eq 6), summed as Σ (a_i / n) so that it cannot overflow.
    let n_t: T = count_as_real(n);
    let mean = weights.iter().fold(T::zero(), |acc, a| acc + *a / n_t);
    if mean <= T::zero() {
        return Err(StrikeError::InvalidInput("mean weight is zero"));
    }

    distances.iter_mut().for_each(|d| *d = T::zero());
    let half = lit::<T>(0.5);
    for (row, a) in criteria.chunks_exact(m).zip(weights.iter()) {
        // f_i,min and f_i,max (eq 3).
        let Some(first) = row.first() else { continue };
        let (lo, hi) = row
            .iter()
            .fold((*first, *first), |(lo, hi), f| (lo.min(*f), hi.max(*f)));
        // Halved so that the range of two finite values cannot overflow (exact scaling).
        let range = hi * half - lo * half;
        let w = *a / mean;
        for (d, f) in distances.iter_mut().zip(row.iter()) {
            // Su, eq. 3 (an all-equal row gives δ = 0).
            let delta = if range > T::zero() {
                (*f * half - lo * half) / range
            } else {
                T::zero()
            };
            let term = w * delta;
            *d += term * term;
        }
    }
    // Su, eq. 6, then eq. 7: argmin, the first of equals.
    let mut best = 0;
    let mut best_d = T::zero();
    for (j, d) in distances.iter_mut().enumerate() {
        *d = d.sqrt();
        if j == 0 || *d < best_d {
            best = j;
            best_d = *d;
        }
    }
    Ok(best)
}

/// [`fuzzy_decide`] for a matrix whose size is in its type: `criteria[i][j]` = f_ij (N
/// criteria, M candidates). Returns the chosen index and every d_j.
pub fn fuzzy_decide_fixed<T: Real, const N: usize, const M: usize>(
    criteria: &[[T; M]; N],
    weights: &[T; N],
) -> Result<(usize, [T; M]), StrikeError> {
    let mut distances = [T::zero(); M];
    let best = fuzzy_decide(criteria.as_flattened(), N, M, weights, &mut distances)?;
    Ok((best, distances))
}

/// `n` as a scalar (exact up to 2^24 for `f32`, far beyond any candidate count).
fn count_as_real<T: Real>(n: usize) -> T {
    // usize → f64 is exact for every count a no_std caller can hold in memory here.
    lit::<T>(n as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close<T: Real>(a: T, b: f64, tol: f64) -> bool {
        (crate::math::to_f64(a) - b).abs() <= tol
    }

    fn hand_case<T: Real>() {
        // f1 = [1, 2, 3] → δ1 = [0, ½, 1]; f2 = [3, 1, 2] → δ2 = [1, 0, ½].
        let f: [[T; 3]; 2] = [
            [lit(1.0), lit(2.0), lit(3.0)],
            [lit(3.0), lit(1.0), lit(2.0)],
        ];
        // Equal weights: ā = 1, d = [1, ½, √1.25].
        let (best, d) = fuzzy_decide_fixed(&f, &[lit(1.0), lit(1.0)]).unwrap();
        assert_eq!(best, 1);
        assert!(close(d[0], 1.0, 1e-6));
        assert!(close(d[1], 0.5, 1e-6));
        assert!(close(d[2], 1.25f64.sqrt(), 1e-6));
        // Weights (3, 1): ā = 2, d_j = ½ sqrt((3δ1)² + δ2²) = [½, ¾, ½√9.25].
        let (best, d) = fuzzy_decide_fixed(&f, &[lit(3.0), lit(1.0)]).unwrap();
        assert_eq!(best, 0);
        assert!(close(d[0], 0.5, 1e-6));
        assert!(close(d[1], 0.75, 1e-6));
        assert!(close(d[2], 0.5 * 9.25f64.sqrt(), 1e-6));
        // Scaling every weight leaves d unchanged (the 1/ā of eq 6).
        let (_, d2) = fuzzy_decide_fixed(&f, &[lit(300.0), lit(100.0)]).unwrap();
        for (a, b) in d.iter().zip(d2.iter()) {
            assert!(close(*a, crate::math::to_f64(*b), 1e-6));
        }
    }

    #[test]
    fn hand_worked_f32_f64() {
        hand_case::<f32>();
        hand_case::<f64>();
    }

    #[test]
    fn constant_row_contributes_nothing() {
        // Row 2 is constant: δ = 0, so only row 1 decides; a zero weight also silences a row.
        let f = [[4.0f64, 1.0, 2.0], [7.0, 7.0, 7.0]];
        let (best, d) = fuzzy_decide_fixed(&f, &[1.0, 5.0]).unwrap();
        assert_eq!(best, 1);
        // ā = 3: d = (1/3) · 1 · [1, 0, ⅓].
        assert!((d[0] - 1.0 / 3.0).abs() < 1e-12);
        assert_eq!(d[1], 0.0);
        assert!((d[2] - 1.0 / 9.0).abs() < 1e-12);
        let g = [[1.0f64, 2.0], [2.0, 1.0]];
        let (best, _) = fuzzy_decide_fixed(&g, &[0.0, 1.0]).unwrap();
        assert_eq!(best, 1);
    }

    #[test]
    fn ties_go_to_the_lowest_index() {
        let f = [[1.0f64, 0.0, 0.0, 1.0], [0.0, 1.0, 1.0, 0.0]];
        let (best, d) = fuzzy_decide_fixed(&f, &[1.0, 1.0]).unwrap();
        assert_eq!(best, 0);
        assert!(d.iter().all(|x| (*x - 1.0).abs() < 1e-12));
        let all_equal = [[2.0f32; 5]; 3];
        let (best, d) = fuzzy_decide_fixed(&all_equal, &[1.0, 2.0, 3.0]).unwrap();
        assert_eq!(best, 0);
        assert!(d.iter().all(|x| *x == 0.0));
        // A single candidate always wins.
        let (best, d) = fuzzy_decide_fixed(&[[5.0f64], [-1.0]], &[1.0, 1.0]).unwrap();
        assert_eq!((best, d[0]), (0, 0.0));
    }

    #[test]
    fn extreme_values_do_not_overflow() {
        let f = [[-1e308f64, 0.0, 1e308], [0.0, 0.0, 0.0]];
        let (best, d) = fuzzy_decide_fixed(&f, &[1e300, 1e300]).unwrap();
        assert_eq!(best, 0);
        assert!(d.iter().all(|x| x.is_finite()));
        assert!((d[2] - 1.0).abs() < 1e-12); // ā = 1e300, w = 1: d = δ = [0, ½, 1]
        assert!((d[1] - 0.5).abs() < 1e-12);
    }

    #[test]
    fn invalid_inputs_are_typed() {
        let mut d = [0.0f64; 2];
        let ok = [1.0, 2.0, 3.0, 4.0];
        let w = [1.0, 1.0];
        assert!(matches!(
            fuzzy_decide(&ok, 0, 2, &[], &mut d),
            Err(StrikeError::InvalidInput(_))
        ));
        assert!(matches!(
            fuzzy_decide(&[], 2, 0, &w, &mut []),
            Err(StrikeError::InvalidInput(_))
        ));
        assert!(matches!(
            fuzzy_decide(&ok[..3], 2, 2, &w, &mut d),
            Err(StrikeError::InvalidInput(_))
        ));
        assert!(matches!(
            fuzzy_decide(&ok, 2, 2, &w[..1], &mut d),
            Err(StrikeError::InvalidInput(_))
        ));
        assert!(matches!(
            fuzzy_decide(&ok, 2, 2, &w, &mut d[..1]),
            Err(StrikeError::InvalidInput(_))
        ));
        assert!(matches!(
            fuzzy_decide(&ok, usize::MAX, 2, &w, &mut d),
            Err(StrikeError::InvalidInput(_))
        ));
        let nan = [1.0, f64::NAN, 3.0, 4.0];
        assert_eq!(
            fuzzy_decide(&nan, 2, 2, &w, &mut d),
            Err(StrikeError::InvalidInput("criterion is NaN or infinite"))
        );
        let inf = [1.0, f64::INFINITY, 3.0, 4.0];
        assert!(fuzzy_decide(&inf, 2, 2, &w, &mut d).is_err());
        assert_eq!(
            fuzzy_decide(&ok, 2, 2, &[1.0, f64::NAN], &mut d),
            Err(StrikeError::InvalidInput("weight is NaN or infinite"))
        );
        assert_eq!(
            fuzzy_decide(&ok, 2, 2, &[1.0, -0.5], &mut d),
            Err(StrikeError::InvalidInput("weight is negative"))
        );
        assert_eq!(
            fuzzy_decide(&ok, 2, 2, &[0.0, 0.0], &mut d),
            Err(StrikeError::InvalidInput("mean weight is zero"))
        );
    }
}

//! `C = A B` for the joint matrices of a step (`M^-1 (C + B_v)`,
//! `M^-1 R^-1 M^-1`, `M^-1 K_22`), one column-axpy loop for every size:
//! nalgebra's product of dynamic-size matrices packs its operands into
//! buffers it allocates on each call, which a control step must not do.

use nalgebra::{DefaultAllocator, Dim, OMatrix};

/// `out = a b` (`n x n` each), column by column:
/// `out_j = sum_k a_k b_kj` in increasing `k`.
pub(crate) fn mul_into<J: Dim>(
    a: &OMatrix<f64, J, J>,
    b: &OMatrix<f64, J, J>,
    out: &mut OMatrix<f64, J, J>,
) where
    DefaultAllocator: nalgebra::allocator::Allocator<J, J>,
{
    let n = a.nrows();
    let (a, b, out) = (a.as_slice(), b.as_slice(), out.as_mut_slice());
    for j in 0..n {
        let col = &mut out[j * n..(j + 1) * n];
        let b0 = b[j * n];
        for (o, x) in col.iter_mut().zip(&a[..n]) {
            *o = x * b0;
        }
        for k in 1..n {
            let bk = b[j * n + k];
            for (o, x) in col.iter_mut().zip(&a[k * n..(k + 1) * n]) {
                *o += x * bk;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::DMatrix;

    #[test]
    fn matches_the_definition() {
        let a = DMatrix::from_fn(5, 5, |i, j| (i as f64 - 2.0) * 0.3 + j as f64);
        let b = DMatrix::from_fn(5, 5, |i, j| ((i * j) % 3) as f64 - 1.0);
        let mut c = DMatrix::zeros(5, 5);
        super::mul_into(&a, &b, &mut c);
        for i in 0..5 {
            for j in 0..5 {
                let e: f64 = (0..5).map(|k| a[(i, k)] * b[(k, j)]).sum();
                assert!((c[(i, j)] - e).abs() < 1e-13);
            }
        }
    }
}

//! numpy <-> nalgebra conversion, with the dtype, shape and finiteness
//! checks done at the door so that a bad array becomes a `DTypeError`,
//! `ShapeError` or `NonFiniteError`, never a panic or a silent cast.

use nalgebra::DMatrix;
use numpy::ndarray::{Array1, Array2, ArrayViewD};
use numpy::{
    AllowTypeChange, IntoPyArray, PyArray1, PyArray2, PyArrayDescrMethods, PyArrayLikeDyn,
    PyUntypedArray, PyUntypedArrayMethods,
};
use pyo3::prelude::*;

use crate::errors::{err, Kind};

/// Any real array-like, converted to float64 by numpy. A complex one
/// (numpy would drop its imaginary part) is remembered and refused with a
/// `DTypeError` naming the argument when it is read.
pub(crate) struct ArrayIn<'py> {
    array: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
    /// The dtype of a complex input.
    complex: Option<String>,
}

impl<'a, 'py> FromPyObject<'a, 'py> for ArrayIn<'py> {
    type Error = PyErr;

    fn extract(ob: Borrowed<'a, 'py, PyAny>) -> PyResult<Self> {
        let complex = match ob.cast::<PyUntypedArray>() {
            Ok(a) => is_complex(&a.dtype())?,
            // A list or scalar: the dtype numpy would give it.
            Err(_) => {
                let a = ob.py().import("numpy")?.call_method1("asarray", (ob,))?;
                is_complex(&a.cast::<PyUntypedArray>()?.dtype())?
            }
        };
        if complex.is_some() {
            // Nothing to convert: the argument is refused when read.
            let empty = numpy::PyArray1::<f64>::zeros(ob.py(), 0, false);
            return Ok(Self {
                array: empty.into_any().extract()?,
                complex,
            });
        }
        Ok(Self {
            array: ob.extract()?,
            complex: None,
        })
    }
}

/// `Some(dtype name)` for a complex dtype.
fn is_complex(dtype: &Bound<'_, numpy::PyArrayDescr>) -> PyResult<Option<String>> {
    Ok((dtype.kind() == b'c').then(|| dtype.to_string()))
}

impl ArrayIn<'_> {
    /// The values, or a `DTypeError` for a complex input.
    fn values(&self, name: &str) -> PyResult<ArrayViewD<'_, f64>> {
        match &self.complex {
            Some(dtype) => Err(err(
                Kind::DType,
                format!(
                    "{name} has dtype {dtype}: complex matrices are not supported \
                     (pass a real array, e.g. {name}.real when the imaginary part is zero)"
                ),
            )),
            None => Ok(self.array.as_array()),
        }
    }
}

pub(crate) fn check_finite(name: &str, values: impl IntoIterator<Item = f64>) -> PyResult<()> {
    if values.into_iter().all(f64::is_finite) {
        Ok(())
    } else {
        Err(err(
            Kind::NonFinite,
            format!("{name} has a NaN or infinite entry"),
        ))
    }
}

/// A 2-D array as a matrix (finite entries, no empty dimension).
pub(crate) fn matrix(name: &str, a: &ArrayIn<'_>) -> PyResult<DMatrix<f64>> {
    read_matrix(name, a, false)
}

/// A 2-D array as a matrix (finite entries); a dimension may be 0 (the
/// solvers' empty problems).
pub(crate) fn matrix0(name: &str, a: &ArrayIn<'_>) -> PyResult<DMatrix<f64>> {
    read_matrix(name, a, true)
}

fn read_matrix(name: &str, a: &ArrayIn<'_>, empty: bool) -> PyResult<DMatrix<f64>> {
    let v = a.values(name)?;
    if v.ndim() != 2 {
        return Err(err(
            Kind::Shape,
            format!(
                "{name} must be a 2-D array, got {} dimension(s) with shape {:?}",
                v.ndim(),
                v.shape()
            ),
        ));
    }
    let (r, c) = (v.shape()[0], v.shape()[1]);
    if !empty && (r == 0 || c == 0) {
        return Err(err(
            Kind::Shape,
            format!("{name} is empty (shape ({r}, {c}))"),
        ));
    }
    let m = DMatrix::from_iterator(
        r,
        c,
        (0..c)
            .flat_map(|j| (0..r).map(move |i| (i, j)))
            .map(|(i, j)| v[[i, j]]),
    );
    check_finite(name, m.iter().copied())?;
    Ok(m)
}

/// A square 2-D array, optionally of a given size.
pub(crate) fn square(name: &str, a: &ArrayIn<'_>, n: Option<usize>) -> PyResult<DMatrix<f64>> {
    check_square(name, matrix(name, a)?, n)
}

/// [`square`], 0 x 0 allowed.
pub(crate) fn square0(name: &str, a: &ArrayIn<'_>, n: Option<usize>) -> PyResult<DMatrix<f64>> {
    check_square(name, matrix0(name, a)?, n)
}

fn check_square(name: &str, m: DMatrix<f64>, n: Option<usize>) -> PyResult<DMatrix<f64>> {
    if m.nrows() != m.ncols() {
        return Err(err(
            Kind::Shape,
            format!(
                "{name} must be square, got shape ({}, {})",
                m.nrows(),
                m.ncols()
            ),
        ));
    }
    if let Some(n) = n {
        if m.nrows() != n {
            return Err(err(
                Kind::Shape,
                format!(
                    "{name} must be {n} x {n}, got ({}, {})",
                    m.nrows(),
                    m.ncols()
                ),
            ));
        }
    }
    Ok(m)
}

/// A matrix with `rows` rows.
pub(crate) fn rows(name: &str, a: &ArrayIn<'_>, rows: usize) -> PyResult<DMatrix<f64>> {
    check_rows(name, matrix(name, a)?, rows)
}

/// A matrix of shape `(rows, cols)`, a dimension may be 0.
pub(crate) fn shaped0(
    name: &str,
    a: &ArrayIn<'_>,
    rows: usize,
    cols: usize,
) -> PyResult<DMatrix<f64>> {
    let m = matrix0(name, a)?;
    if m.shape() != (rows, cols) {
        return Err(err(
            Kind::Shape,
            format!(
                "{name} must have shape ({rows}, {cols}), got ({}, {})",
                m.nrows(),
                m.ncols()
            ),
        ));
    }
    Ok(m)
}

/// [`rows`], a dimension may be 0.
pub(crate) fn rows0(name: &str, a: &ArrayIn<'_>, rows: usize) -> PyResult<DMatrix<f64>> {
    check_rows(name, matrix0(name, a)?, rows)
}

fn check_rows(name: &str, m: DMatrix<f64>, rows: usize) -> PyResult<DMatrix<f64>> {
    if m.nrows() != rows {
        return Err(err(
            Kind::Shape,
            format!(
                "{name} must have {rows} rows, got shape ({}, {})",
                m.nrows(),
                m.ncols()
            ),
        ));
    }
    Ok(m)
}

/// A 1-D array of length `n` (finite entries).
pub(crate) fn vector(name: &str, a: &ArrayIn<'_>, n: usize) -> PyResult<Vec<f64>> {
    let v = a.values(name)?;
    if v.ndim() != 1 || v.len() != n {
        return Err(err(
            Kind::Shape,
            format!(
                "{name} must be a 1-D array of length {n}, got shape {:?}",
                v.shape()
            ),
        ));
    }
    let out: Vec<f64> = v.iter().copied().collect();
    check_finite(name, out.iter().copied())?;
    Ok(out)
}

/// A finite scalar.
pub(crate) fn scalar(name: &str, x: f64) -> PyResult<f64> {
    check_finite(name, [x])?;
    Ok(x)
}

/// A matrix (anything indexable by `(i, j)`) as a new float64 array.
pub(crate) fn to_py2<'py>(
    py: Python<'py>,
    r: usize,
    c: usize,
    f: impl Fn(usize, usize) -> f64,
) -> Bound<'py, PyArray2<f64>> {
    Array2::from_shape_fn((r, c), |(i, j)| f(i, j)).into_pyarray(py)
}

/// A `DMatrix` as a new float64 array.
pub(crate) fn dmat<'py>(py: Python<'py>, m: &DMatrix<f64>) -> Bound<'py, PyArray2<f64>> {
    to_py2(py, m.nrows(), m.ncols(), |i, j| m[(i, j)])
}

/// A slice as a new 1-D float64 array.
pub(crate) fn vec1<'py>(py: Python<'py>, v: &[f64]) -> Bound<'py, PyArray1<f64>> {
    Array1::from(v.to_vec()).into_pyarray(py)
}

/// A 1-D array of exactly `N` finite entries, copied into a fixed array
/// (no heap allocation on the Rust side).
pub(crate) fn fixed<const N: usize>(name: &str, a: &ArrayIn<'_>) -> PyResult<[f64; N]> {
    let v = a.values(name)?;
    if v.ndim() != 1 || v.len() != N {
        return Err(err(
            Kind::Shape,
            format!(
                "{name} must be a 1-D array of length {N}, got shape {:?}",
                v.shape()
            ),
        ));
    }
    let mut out = [0.0; N];
    for (o, x) in out.iter_mut().zip(v.iter()) {
        *o = *x;
    }
    check_finite(name, out)?;
    Ok(out)
}

/// A 2-D array of exactly `R` x `C` finite entries, copied row by row into
/// fixed arrays (no heap allocation on the Rust side).
pub(crate) fn fixed2<const R: usize, const C: usize>(
    name: &str,
    a: &ArrayIn<'_>,
) -> PyResult<[[f64; C]; R]> {
    let v = a.values(name)?;
    if v.shape() != [R, C] {
        return Err(err(
            Kind::Shape,
            format!(
                "{name} must have shape ({R}, {C}), got shape {:?}",
                v.shape()
            ),
        ));
    }
    let mut out = [[0.0; C]; R];
    for (i, row) in out.iter_mut().enumerate() {
        for (j, o) in row.iter_mut().enumerate() {
            *o = v[[i, j]];
        }
    }
    check_finite(name, out.iter().flatten().copied())?;
    Ok(out)
}

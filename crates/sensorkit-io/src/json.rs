//! The one JSON encoding of the shared vocabulary: a pose is `[x, y, theta]`, a matrix a row-major
//! nested array (`INTERFACES.md`, "Conventions for every format").
//!
//! Every file format of this crate and every command's output go through these helpers, so the
//! encoding lives in one place. The `serialize`/`deserialize` pairs plug into serde derives with
//! `#[serde(with = "…")]`; [`pose_json`] and [`matrix_json`] give plain serializable values for
//! outputs built ad hoc. JSON objects are written with their keys in alphabetical order
//! ([`to_sorted_string`]), the order sensorkit has always written, so outputs stay byte-identical.

#[cfg(test)]
use nalgebra::Matrix2;
use nalgebra::{Dim, Matrix, RawStorage};
use sensorkit_core::geometry::Pose2;
use serde::de::Error as _;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// A pose as `[x, y, theta]`.
pub fn pose_json(p: &Pose2) -> [f64; 3] {
    [p.x, p.y, p.theta]
}

/// A matrix as a row-major nested array, `[[m00, m01, …], [m10, …], …]`.
pub fn matrix_json<R: Dim, C: Dim, S: RawStorage<f64, R, C>>(m: &Matrix<f64, R, C, S>) -> Vec<Vec<f64>> {
    (0..m.nrows()).map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect()).collect()
}

/// A serializable value as compact JSON with the keys of every object in alphabetical order.
///
/// serde derives write fields in declaration order; going through `serde_json::Value`, whose
/// objects are sorted maps, gives the order every sensorkit output has used. A value that cannot
/// be represented (a map with non-string keys) is a bug of this crate, reported as `null`.
pub fn to_sorted_string<T: Serialize>(value: &T) -> String {
    serde_json::to_value(value).map(|v| v.to_string()).unwrap_or_else(|_| "null".into())
}

/// The same, pretty-printed (two-space indent), for whole-file outputs such as maps.
pub fn to_sorted_string_pretty<T: Serialize>(value: &T) -> String {
    serde_json::to_value(value).and_then(|v| serde_json::to_string_pretty(&v)).unwrap_or_else(|_| "null".into())
}

fn finite_array<'de, D: Deserializer<'de>, const N: usize>(d: D, what: &str) -> Result<[f64; N], D::Error> {
    let v = Vec::<f64>::deserialize(d)?;
    match <[f64; N]>::try_from(v) {
        Ok(a) if a.iter().all(|x| x.is_finite()) => Ok(a),
        _ => Err(D::Error::custom(format!("{what} must be an array of {N} numbers"))),
    }
}

/// `#[serde(with = "pose")]`: a [`Pose2`] as `[x, y, theta]`.
pub(crate) mod pose {
    use super::*;

    pub fn serialize<S: Serializer>(p: &Pose2, s: S) -> Result<S::Ok, S::Error> {
        pose_json(p).serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Pose2, D::Error> {
        let [x, y, theta] = finite_array::<D, 3>(d, "a pose [x, y, theta]")?;
        Ok(Pose2::new(x, y, theta))
    }
}

/// `#[serde(with = "opt_cov")]`: an optional N×N covariance as a row-major nested array (absent
/// or `null` is `None`); use with `#[serde(default, skip_serializing_if = "Option::is_none")]`.
pub(crate) mod opt_cov {
    use super::*;
    use nalgebra::SMatrix;

    pub fn serialize<S: Serializer, const N: usize>(m: &Option<SMatrix<f64, N, N>>, s: S) -> Result<S::Ok, S::Error> {
        m.as_ref().map(matrix_json).serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>, const N: usize>(
        d: D,
    ) -> Result<Option<SMatrix<f64, N, N>>, D::Error> {
        match Option::<Vec<Vec<f64>>>::deserialize(d)? {
            None => Ok(None),
            Some(rows) => square::<N>(&rows).map(|m| Some(SMatrix::from(m))).map_err(D::Error::custom),
        }
    }
}

/// An N×N row-major nested array as nalgebra's column-major `[[col0], [col1], …]`.
fn square<const N: usize>(rows: &[Vec<f64>]) -> Result<[[f64; N]; N], String> {
    let bad = || format!("a covariance must be a {N}×{N} nested array of numbers");
    if rows.len() != N || rows.iter().any(|r| r.len() != N || r.iter().any(|x| !x.is_finite())) {
        return Err(bad());
    }
    let mut cols = [[0.0; N]; N];
    for (i, row) in rows.iter().enumerate() {
        for (j, &x) in row.iter().enumerate() {
            cols[j][i] = x;
        }
    }
    Ok(cols)
}

/// `#[serde(with = "nullable")]`: an `f64` whose `null` is NaN (and NaN or ±∞ is written as
/// `null`); the field must be present.
pub(crate) mod nullable {
    use super::*;

    pub fn serialize<S: Serializer>(x: &f64, s: S) -> Result<S::Ok, S::Error> {
        x.is_finite().then_some(*x).serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matrices_are_row_major_and_keys_come_out_sorted() {
        let m = Matrix2::new(1.0, 2.0, 3.0, 4.0);
        assert_eq!(matrix_json(&m), vec![vec![1.0, 2.0], vec![3.0, 4.0]]);
        #[derive(Serialize)]
        struct Out {
            z: u8,
            a: [f64; 3],
        }
        let text = to_sorted_string(&Out { z: 1, a: pose_json(&Pose2::new(0.5, -1.0, 2.0)) });
        assert_eq!(text, r#"{"a":[0.5,-1.0,2.0],"z":1}"#);
    }

    #[test]
    fn covariances_read_row_major_and_reject_wrong_shapes() {
        let c = square::<2>(&[vec![1.0, 2.0], vec![3.0, 4.0]]).unwrap();
        assert_eq!(Matrix2::from(c), Matrix2::new(1.0, 2.0, 3.0, 4.0));
        assert!(square::<2>(&[vec![1.0, 2.0]]).is_err());
        assert!(square::<2>(&[vec![1.0, 2.0], vec![3.0]]).is_err());
    }
}

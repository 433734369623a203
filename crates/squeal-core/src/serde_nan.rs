//! Reading back numbers that JSON cannot hold: serde_json writes a NaN or an
//! infinite `f64` as `null` (a missing value: a mode that does not exist at
//! some μ, an error with nothing to compare). These deserializers read `null`
//! as NaN, so that a result file reads back what was written. Use them with
//! `#[serde(deserialize_with = "…")]` on fields that may be non-finite.

use serde::{Deserialize, Deserializer};

/// An `f64`, `null` read as NaN.
pub fn f64<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

/// A `Vec<f64>` whose `null` entries are read as NaN.
pub fn vec<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
    Ok(Vec::<Option<f64>>::deserialize(d)?
        .into_iter()
        .map(|x| x.unwrap_or(f64::NAN))
        .collect())
}

/// A `Vec<Vec<f64>>` whose `null` entries are read as NaN.
pub fn vec_vec<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<Vec<f64>>, D::Error> {
    Ok(Vec::<Vec<Option<f64>>>::deserialize(d)?
        .into_iter()
        .map(|r| r.into_iter().map(|x| x.unwrap_or(f64::NAN)).collect())
        .collect())
}

/// A `Vec<[f64; 2]>` whose `null` entries are read as NaN.
pub fn vec_pair<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<[f64; 2]>, D::Error> {
    Ok(Vec::<[Option<f64>; 2]>::deserialize(d)?
        .into_iter()
        .map(|[a, b]| [a.unwrap_or(f64::NAN), b.unwrap_or(f64::NAN)])
        .collect())
}

/// A `Vec<(f64, f64)>` whose `null` entries are read as NaN.
pub fn vec_tuple<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<(f64, f64)>, D::Error> {
    Ok(Vec::<(Option<f64>, Option<f64>)>::deserialize(d)?
        .into_iter()
        .map(|(a, b)| (a.unwrap_or(f64::NAN), b.unwrap_or(f64::NAN)))
        .collect())
}

#[cfg(test)]
mod tests {
    #[derive(serde::Serialize, serde::Deserialize)]
    struct Row {
        #[serde(deserialize_with = "super::f64")]
        x: f64,
        #[serde(deserialize_with = "super::vec")]
        v: Vec<f64>,
    }

    #[test]
    fn nan_written_as_null_reads_back_as_nan() {
        let text = serde_json::to_string(&Row {
            x: f64::NAN,
            v: vec![1.0, f64::INFINITY],
        })
        .unwrap();
        assert_eq!(text, r#"{"x":null,"v":[1.0,null]}"#);
        let r: Row = serde_json::from_str(&text).unwrap();
        assert!(r.x.is_nan() && r.v[0] == 1.0 && r.v[1].is_nan());
    }
}

//! Comparing models in their JSON form (leaf by leaf, with paths that name model fields), and
//! the number format of written values.

use super::ROUND_TRIP_TOLERANCE;
use crate::model::DriveModel;
use serde_json::Value;

/// A number in its shortest round-trip form: `0.25`, `1.37e8`, `32`.
pub(super) fn number(x: f64) -> String {
    let plain = format!("{x}");
    let sci = format!("{x:e}");
    if sci.len() < plain.len() {
        sci
    } else {
        plain
    }
}

pub(super) fn json(m: &DriveModel) -> Value {
    // plain data with string keys and finite numbers (validated): serialisation cannot fail
    serde_json::to_value(m).unwrap_or(Value::Null)
}

/// One step of a path into the model's JSON form.
#[derive(Debug, Clone, PartialEq)]
pub(super) enum Seg {
    Key(String),
    Index(usize),
}

/// `nut.ball_sets[0].phi_end`.
pub(super) fn field_name(path: &[Seg]) -> String {
    let mut s = String::new();
    for p in path {
        match p {
            Seg::Key(k) if s.is_empty() => s.push_str(k),
            Seg::Key(k) => {
                s.push('.');
                s.push_str(k);
            }
            Seg::Index(i) => s.push_str(&format!("[{i}]")),
        }
    }
    s
}

pub(super) fn value_at<'v>(v: &'v Value, path: &[Seg]) -> &'v Value {
    path.iter().fold(v, |v, p| match p {
        Seg::Key(k) => v.get(k).unwrap_or(&Value::Null),
        Seg::Index(i) => v.get(i).unwrap_or(&Value::Null),
    })
}

/// The paths at which `a` and `b` differ (a whole array if the lengths differ, a whole object
/// if one side is `null`).
pub(super) fn diff(a: &Value, b: &Value, path: &mut Vec<Seg>, out: &mut Vec<Vec<Seg>>) {
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            for (k, vb) in y {
                path.push(Seg::Key(k.clone()));
                diff(x.get(k).unwrap_or(&Value::Null), vb, path, out);
                path.pop();
            }
        }
        (Value::Array(x), Value::Array(y)) if x.len() == y.len() => {
            for (i, (va, vb)) in x.iter().zip(y).enumerate() {
                path.push(Seg::Index(i));
                diff(va, vb, path, out);
                path.pop();
            }
        }
        _ if a != b => out.push(path.clone()),
        _ => {}
    }
}

/// The first path at which `got` and `want` differ by more than the tolerance, with the value
/// read back.
pub(super) fn mismatch(
    got: &Value,
    want: &Value,
    path: &mut Vec<Seg>,
    scale: f64,
) -> Option<String> {
    match (got, want) {
        (Value::Object(x), Value::Object(y)) => y.iter().find_map(|(k, vw)| {
            path.push(Seg::Key(k.clone()));
            let r = mismatch(x.get(k).unwrap_or(&Value::Null), vw, path, 0.0);
            if r.is_none() {
                path.pop();
            }
            r
        }),
        (Value::Array(x), Value::Array(y)) if x.len() == y.len() => {
            let s = x
                .iter()
                .chain(y)
                .filter_map(Value::as_f64)
                .fold(0.0, |m: f64, v| m.max(v.abs()));
            x.iter().zip(y).enumerate().find_map(|(i, (vg, vw))| {
                path.push(Seg::Index(i));
                let r = mismatch(vg, vw, path, s);
                if r.is_none() {
                    path.pop();
                }
                r
            })
        }
        (Value::Number(p), Value::Number(q)) => {
            let (p, q) = (p.as_f64()?, q.as_f64()?);
            let tol = ROUND_TRIP_TOLERANCE * p.abs().max(q.abs()).max(scale);
            ((p - q).abs() > tol).then(|| got.to_string())
        }
        _ => (got != want).then(|| got.to_string()),
    }
}

/// A value for a message (long arrays cut).
pub(super) fn short(v: &Value) -> String {
    let s = v.to_string();
    if s.chars().count() > 120 {
        format!("{}…", s.chars().take(120).collect::<String>())
    } else {
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_round_trip_in_their_shortest_form() {
        // Rust's `{}` and `{:e}` print the shortest digits that parse back to the same f64
        // (core::fmt, Grisu/Ryu); the shorter of the two is written
        for x in [
            0.25,
            1.37e8,
            32.0,
            9.65e-5,
            1.0 / 3.0,
            6.02214076e23,
            -0.0,
            1e-300,
        ] {
            let s = number(x);
            assert_eq!(
                s.parse::<f64>().unwrap().to_bits(),
                x.to_bits(),
                "{x} -> {s}"
            );
        }
        assert_eq!(number(0.25), "0.25");
        assert_eq!(number(1.37e8), "1.37e8");
        assert_eq!(number(32.0), "32");
    }

    #[test]
    fn diff_and_mismatch_name_the_leaf() {
        let a: Value = serde_json::json!({"nut": {"k": 1.0, "sets": [{"phi": 2.0}]}, "e": ["a"]});
        let b: Value =
            serde_json::json!({"nut": {"k": 1.0, "sets": [{"phi": 2.5}]}, "e": ["a", "b"]});
        let mut out = Vec::new();
        diff(&a, &b, &mut Vec::new(), &mut out);
        let names: Vec<String> = out.iter().map(|p| field_name(p)).collect();
        assert_eq!(names, ["e", "nut.sets[0].phi"]);
        let mut path = Vec::new();
        assert_eq!(mismatch(&a, &b, &mut path, 0.0).as_deref(), Some("[\"a\"]"));
        // within an array, the tolerance is relative to its largest entry
        let (m1, m2) = (
            serde_json::json!([1.0, 1e-20]),
            serde_json::json!([1.0, 2e-20]),
        );
        assert!(mismatch(&m1, &m2, &mut Vec::new(), 0.0).is_none());
        let m3 = serde_json::json!([1.0, 1e-11]);
        assert!(mismatch(&m1, &m3, &mut Vec::new(), 0.0).is_some());
    }
}

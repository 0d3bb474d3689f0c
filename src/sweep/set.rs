//! `--set POINTER=VALUE`: a JSON pointer (RFC 6901) into a case and a JSON value put there.
//!
//! The pointer may name a field the case leaves at its default (`/sph/kernel` in a case without
//! `sph`): missing objects on the way are created. Whether the field exists at all is decided
//! by validating the result as a case file (every object rejects unknown fields), so
//! [`apply_all`] followed by [`crate::config::Case::from_json_in`] is the whole check.

use serde_json::Value;

/// A `--set` that cannot be applied.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("--set {pointer}: {message}")]
pub struct SetError {
    pub pointer: String,
    pub message: String,
}

fn err(pointer: &str, message: impl Into<String>) -> SetError {
    SetError {
        pointer: pointer.into(),
        message: message.into(),
    }
}

/// Splits `POINTER=VALUE` and parses VALUE as JSON.
pub fn parse(arg: &str) -> Result<(String, Value), SetError> {
    let (pointer, value) = arg
        .split_once('=')
        .ok_or_else(|| err(arg, "expected POINTER=VALUE, e.g. /particle_spacing=0.0025"))?;
    let value: Value = serde_json::from_str(value).map_err(|e| {
        err(
            pointer,
            format!("the value {value:?} is not JSON ({e}); a string needs quotes: '/sph/kernel=\"cubic_spline\"'"),
        )
    })?;
    Ok((pointer.to_string(), value))
}

/// The reference tokens of a pointer, unescaped (`~1` is `/`, `~0` is `~`).
fn tokens(pointer: &str) -> Result<Vec<String>, SetError> {
    if pointer.is_empty() {
        return Err(err(
            pointer,
            "the pointer is empty; it must name a field, e.g. /particle_spacing",
        ));
    }
    let rest = pointer
        .strip_prefix('/')
        .ok_or_else(|| err(pointer, "a JSON pointer starts with '/'"))?;
    Ok(rest
        .split('/')
        .map(|t| t.replace("~1", "/").replace("~0", "~"))
        .collect())
}

/// Puts `value` at `pointer` in `doc`, creating missing objects on the way. Array elements must
/// exist (an index names an element, it does not grow the array).
pub fn apply(doc: &mut Value, pointer: &str, value: Value) -> Result<(), SetError> {
    let toks = tokens(pointer)?;
    let mut node = doc;
    let mut at = String::new();
    for (i, tok) in toks.iter().enumerate() {
        let last = i + 1 == toks.len();
        if node.is_null() {
            *node = Value::Object(Default::default());
        }
        node = match node {
            Value::Object(map) => {
                if last {
                    map.insert(tok.clone(), value);
                    return Ok(());
                }
                map.entry(tok.clone()).or_insert(Value::Null)
            }
            Value::Array(items) => {
                let n = items.len();
                let k: usize = tok.parse().map_err(|_| {
                    err(
                        pointer,
                        format!("{at} is an array; '{tok}' is not an index"),
                    )
                })?;
                let slot = items.get_mut(k).ok_or_else(|| {
                    err(
                        pointer,
                        format!("{at} has {n} elements; index {k} names none"),
                    )
                })?;
                if last {
                    *slot = value;
                    return Ok(());
                }
                slot
            }
            other => {
                return Err(err(
                    pointer,
                    format!(
                        "{} is {}, not an object or array, so '{tok}' names nothing in it",
                        if at.is_empty() { "the case" } else { &at },
                        other
                    ),
                ))
            }
        };
        at.push('/');
        at.push_str(tok);
    }
    unreachable!("the loop returns at the last token")
}

/// Applies every `(pointer, value)` in order.
pub fn apply_all(doc: &mut Value, sets: &[(String, Value)]) -> Result<(), SetError> {
    for (p, v) in sets {
        apply(doc, p, v.clone())?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn sets_existing_missing_and_array_fields() {
        let mut d = json!({"particle_spacing": 0.01, "tank": {"max": [1.0, 2.0]}});
        apply(&mut d, "/particle_spacing", json!(0.005)).unwrap();
        apply(&mut d, "/sph/kernel", json!("cubic_spline")).unwrap();
        apply(&mut d, "/tank/max/1", json!(3.0)).unwrap();
        assert_eq!(
            d,
            json!({"particle_spacing": 0.005, "sph": {"kernel": "cubic_spline"}, "tank": {"max": [1.0, 3.0]}})
        );
    }

    #[test]
    fn refuses_what_names_nothing() {
        let mut d = json!({"particle_spacing": 0.01, "tank": {"max": [1.0, 2.0]}});
        let e = apply(&mut d, "/tank/max/2", json!(1.0)).unwrap_err();
        assert!(e.to_string().contains("index 2 names none"), "{e}");
        let e = apply(&mut d, "/particle_spacing/x", json!(1.0)).unwrap_err();
        assert!(
            e.to_string().starts_with("--set /particle_spacing/x"),
            "{e}"
        );
        assert!(apply(&mut d, "particle_spacing", json!(1.0)).is_err());
        assert!(apply(&mut d, "", json!(1.0)).is_err());
        let e = parse("/sph/kernel=cubic_spline").unwrap_err();
        assert!(e.to_string().contains("needs quotes"), "{e}");
        assert_eq!(parse("/a~1b=1").unwrap(), ("/a~1b".to_string(), json!(1)));
    }
}

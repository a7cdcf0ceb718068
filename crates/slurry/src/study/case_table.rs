//! The `[case]` table of a config file laid over a model's parameters.

use super::fast_error::{invalid, FastStudyError};
use serde::de::DeserializeOwned;
use serde::Serialize;

/// `base` with every key of `table` replacing its field (`None`: `base` unchanged); an
/// unknown key or a value of the wrong type is an error that names it (the parameter
/// structs deny unknown fields).
pub(crate) fn with_case_table<T: Serialize + DeserializeOwned>(
    base: T,
    table: Option<&toml::Table>,
) -> Result<T, FastStudyError> {
    let Some(t) = table else {
        return Ok(base);
    };
    let mut v = toml::Table::try_from(&base).map_err(|e| invalid(e.to_string()))?;
    for (k, x) in t {
        v.insert(k.clone(), x.clone());
    }
    toml::Value::Table(v)
        .try_into::<T>()
        .map_err(|e| invalid(format!("in the [case] table of the config: {e}")))
}

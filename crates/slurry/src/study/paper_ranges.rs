//! The paper's stated sensitivity ranges (§5.5, `[sensitivity_paper]` of the built-in
//! paper data) for a parameter and an output.

use crate::paper::PAPER_DATA_TOML;

/// The paper's range for `parameter` and `output` (names as in
/// [`crate::sensitivity::SensitivityRow`]): the text ("±20", "±10–15", "<5") and the
/// (low, high) percent; `None` where the paper states none.
pub fn paper_sensitivity_range(parameter: &str, output: &str) -> Option<(String, f64, f64)> {
    let v: toml::Value = toml::from_str(PAPER_DATA_TOML).ok()?;
    let s = v.get("sensitivity_paper")?;
    let (t, k, below) = table_key(parameter, output)?;
    let r = pair(s.get(t)?, k)?;
    Some(if below {
        (format!("<{}", r.0), 0.0, r.0)
    } else if r.0 == r.1 {
        (format!("±{}", r.0), r.0, r.1)
    } else {
        (format!("±{}–{}", r.0, r.1), r.0, r.1)
    })
}

/// The `[sensitivity_paper]` table and key of a (parameter, output), and whether the
/// paper states an upper bound only.
fn table_key(parameter: &str, output: &str) -> Option<(&'static str, &'static str, bool)> {
    Some(match (parameter, output) {
        ("yield_stress", "spread") => ("yield_stress_pm20", "spread_percent", false),
        ("yield_stress", "bleeding") => ("yield_stress_pm20", "bleeding_percent", false),
        ("plastic_viscosity", "stoppage_time") => {
            ("plastic_viscosity_pm20", "stoppage_time_percent", false)
        }
        ("plastic_viscosity", "spread" | "bleeding") => (
            "plastic_viscosity_pm20",
            "spread_or_bleeding_percent_below",
            true,
        ),
        ("critical_shear_rate", "spread" | "stoppage_time") => {
            ("critical_shear_rate_pm50", "flow_percent", false)
        }
        ("settling_diameter", "bleeding") => {
            ("bleeding_particle_size_pm30", "bleeding_percent", false)
        }
        _ => return None,
    })
}

/// A number or a [low, high] array of numbers as (low, high).
fn pair(t: &toml::Value, k: &str) -> Option<(f64, f64)> {
    let num = |x: &toml::Value| x.as_float().or(x.as_integer().map(|i| i as f64));
    let a = t.get(k)?;
    match a.as_array() {
        Some(arr) => Some((num(arr.first()?)?, num(arr.last()?)?)),
        None => num(a).map(|x| (x, x)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_yield_stress_range_of_the_spread_is_stated_and_others_are_not() {
        let (text, lo, hi) = paper_sensitivity_range("yield_stress", "spread").unwrap();
        assert!(text.starts_with('±'));
        assert!(lo > 0.0 && hi >= lo, "{lo} {hi}");
        let (text, lo, _) = paper_sensitivity_range("plastic_viscosity", "spread").unwrap();
        assert!(text.starts_with('<') && lo == 0.0);
        assert!(paper_sensitivity_range("settling_diameter", "spread").is_none());
    }
}

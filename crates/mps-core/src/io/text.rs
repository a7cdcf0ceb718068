//! Small text helpers shared by the XML (VTU, PVD) and CSV code: round-trip number
//! formatting, XML escaping and a minimal tag/attribute scanner for reading back the
//! files this module writes.

use std::fmt;

/// Displays an `f64` so that `str::parse::<f64>` gives back the same value bit for bit
/// (NaN payloads aside).
///
/// Uses Rust's shortest round-trip `{}` formatting, switching to `{:e}` for magnitudes
/// below 1e-5 or from 1e16 on, so that e.g. 1e-300 does not print 300 zeros.
pub(crate) struct Num(pub f64);

impl fmt::Display for Num {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let x = self.0;
        if x == 0.0 || !x.is_finite() || (1e-5..1e16).contains(&x.abs()) {
            write!(f, "{x}")
        } else {
            write!(f, "{x:e}")
        }
    }
}

/// Escape `&`, `<`, `>`, `"` and `'` for use in an XML attribute value.
pub(crate) fn escape_xml(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c => out.push(c),
        }
    }
    out
}

/// Inverse of [`escape_xml`]; also decodes numeric references (`&#65;`, `&#x41;`).
/// Unknown entities are kept literally.
pub(crate) fn unescape_xml(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    let mut rest = s;
    while let Some(amp) = rest.find('&') {
        out.push_str(&rest[..amp]);
        rest = &rest[amp..];
        let decoded = rest.find(';').and_then(|semi| {
            let ent = &rest[1..semi];
            let c = match ent {
                "amp" => Some('&'),
                "lt" => Some('<'),
                "gt" => Some('>'),
                "quot" => Some('"'),
                "apos" => Some('\''),
                _ => {
                    let code = if let Some(hex) = ent.strip_prefix("#x") {
                        u32::from_str_radix(hex, 16).ok()
                    } else if let Some(dec) = ent.strip_prefix('#') {
                        dec.parse().ok()
                    } else {
                        None
                    };
                    code.and_then(char::from_u32)
                }
            };
            c.map(|c| (c, semi + 1))
        });
        match decoded {
            Some((c, len)) => {
                out.push(c);
                rest = &rest[len..];
            }
            None => {
                out.push('&');
                rest = &rest[1..];
            }
        }
    }
    out.push_str(rest);
    out
}

/// One opening (or self-closing) XML tag found by [`find_tags`].
#[derive(Debug)]
pub(crate) struct Tag {
    /// Byte offset just past the closing `>`.
    pub end: usize,
    /// Attributes in order of appearance, values unescaped.
    pub attrs: Vec<(String, String)>,
}

impl Tag {
    /// Value of attribute `key`, if present.
    pub fn get(&self, key: &str) -> Option<&str> {
        self.attrs
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
    }
}

/// All opening tags `<name ...>` / `<name .../>` in `text`, in order. Closing tags,
/// and tags whose name merely starts with `name`, are not matched.
pub(crate) fn find_tags(text: &str, name: &str) -> Vec<Tag> {
    let pat = format!("<{name}");
    let mut tags = Vec::new();
    let mut from = 0;
    while let Some(rel) = text[from..].find(&pat) {
        let start = from + rel;
        let after = start + pat.len();
        from = after;
        match text[after..].chars().next() {
            Some(c) if c.is_whitespace() || c == '/' || c == '>' => {}
            _ => continue,
        }
        let Some(body_len) = tag_body_len(&text[after..]) else {
            break;
        };
        let body = &text[after..after + body_len];
        tags.push(Tag {
            end: after + body_len + 1,
            attrs: parse_attrs(body),
        });
        from = after + body_len + 1;
    }
    tags
}

/// Length of a tag body up to (not including) its closing `>`, skipping quoted values.
fn tag_body_len(s: &str) -> Option<usize> {
    let mut quote = None;
    for (i, c) in s.char_indices() {
        match (quote, c) {
            (None, '"' | '\'') => quote = Some(c),
            (Some(q), c) if c == q => quote = None,
            (None, '>') => return Some(i),
            _ => {}
        }
    }
    None
}

/// Parse `key="value" key2='value2'` pairs; stops at the first malformed item.
fn parse_attrs(body: &str) -> Vec<(String, String)> {
    let mut attrs = Vec::new();
    let mut rest = body.trim_start();
    loop {
        rest = rest.trim_start_matches(|c: char| c.is_whitespace() || c == '/');
        let Some(eq) = rest.find('=') else { break };
        let key = rest[..eq].trim();
        if key.is_empty() || key.contains(char::is_whitespace) {
            break;
        }
        let after = rest[eq + 1..].trim_start();
        let Some(q) = after.chars().next().filter(|&c| c == '"' || c == '\'') else {
            break;
        };
        let Some(close) = after[1..].find(q) else {
            break;
        };
        attrs.push((key.to_string(), unescape_xml(&after[1..1 + close])));
        rest = &after[close + 2..];
    }
    attrs
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_round_trip_bit_exactly() {
        let vals = [
            0.0,
            -0.0,
            1.0,
            0.1,
            1.0 / 3.0,
            -2.5e-7,
            1e-300,
            f64::MIN_POSITIVE,
            5e-324,
            1e16,
            f64::MAX,
            123456.789,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ];
        for v in vals {
            let s = Num(v).to_string();
            let back: f64 = s.parse().unwrap();
            assert_eq!(back.to_bits(), v.to_bits(), "{v} -> {s}");
            assert!(s.len() < 30, "{s}");
        }
        assert!(Num(f64::NAN).to_string().parse::<f64>().unwrap().is_nan());
        assert_eq!(Num(0.25).to_string(), "0.25");
        assert_eq!(Num(1e-7).to_string(), "1e-7");
    }

    #[test]
    fn xml_escape_round_trips() {
        let s = "a&b<c>\"d'e &unknown; ü";
        assert_eq!(unescape_xml(&escape_xml(s)), s);
        assert_eq!(unescape_xml("&#65;&#x42;&bogus"), "AB&bogus");
    }

    #[test]
    fn finds_tags_and_attributes() {
        let t = r#"<A x="1"><AB y="2"/><A  z = 'a>b' w="&amp;"/></A>"#;
        let tags = find_tags(t, "A");
        assert_eq!(tags.len(), 2);
        assert_eq!(tags[0].get("x"), Some("1"));
        assert_eq!(tags[1].get("z"), Some("a>b"));
        assert_eq!(tags[1].get("w"), Some("&"));
        assert_eq!(&t[tags[1].end..], "</A>");
        assert_eq!(find_tags(t, "AB")[0].get("y"), Some("2"));
    }
}

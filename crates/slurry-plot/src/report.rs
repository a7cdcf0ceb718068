//! A report builder that writes `report.md` and a self-contained `report.html`.
//!
//! A [`Report`] is a title and a list of blocks: headings, paragraphs, tables, figures
//! and notes/warnings. Paragraphs, table cells, captions and notes take plain text with
//! two bits of inline markdown, `` `code` `` and `**bold**`; everything else is literal
//! (and HTML-escaped in the HTML). Figures refer to a path stem relative to the report
//! directory, as written by [`crate::plot::Figure::render`]: the markdown links
//! `STEM.png` (and the SVG), the HTML embeds the PNG as a base64 `data:` URI, so the
//! HTML file can be mailed or archived on its own.

// A small general plotting/report API: some builder options (column alignments) are
// exercised only by this module's tests, not yet by a command. Kept deliberately.
#![allow(dead_code)]

use std::fmt::Write as _;
use std::path::{Component, Path, PathBuf};

use anyhow::{bail, Context, Result};

use crate::plot::with_suffix;

/// Horizontal alignment of a table column.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Align {
    /// Left (default; text).
    #[default]
    Left,
    /// Centred.
    Center,
    /// Right (numbers).
    Right,
}

/// A table: a header row and rows of cells (strings, already formatted).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Table {
    header: Vec<String>,
    align: Vec<Align>,
    rows: Vec<Vec<String>>,
}

impl Table {
    /// A table with these column headers, all left-aligned.
    pub fn new<S: Into<String>>(header: impl IntoIterator<Item = S>) -> Self {
        let header: Vec<String> = header.into_iter().map(Into::into).collect();
        let align = vec![Align::Left; header.len()];
        Self {
            header,
            align,
            rows: Vec::new(),
        }
    }

    /// Column alignments; missing entries stay left, extra ones are ignored.
    pub fn align(mut self, align: impl IntoIterator<Item = Align>) -> Self {
        for (slot, a) in self.align.iter_mut().zip(align) {
            *slot = a;
        }
        self
    }

    /// Append a row.
    ///
    /// # Panics
    /// If the row does not have one cell per header column (a programming error).
    pub fn row<S: Into<String>>(mut self, cells: impl IntoIterator<Item = S>) -> Self {
        let cells: Vec<String> = cells.into_iter().map(Into::into).collect();
        assert_eq!(
            cells.len(),
            self.header.len(),
            "table row {:?} has {} cells for {} columns",
            cells,
            cells.len(),
            self.header.len()
        );
        self.rows.push(cells);
        self
    }

    /// Number of body rows.
    pub fn len(&self) -> usize {
        self.rows.len()
    }

    /// Whether the table has no body rows.
    pub fn is_empty(&self) -> bool {
        self.rows.is_empty()
    }
}

#[derive(Debug, Clone, PartialEq, Eq)]
enum Block {
    Heading { level: u8, text: String },
    Paragraph(String),
    Table(Table),
    Figure { stem: PathBuf, caption: String },
    Note { warning: bool, text: String },
}

/// The files [`Report::write`] wrote.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ReportFiles {
    /// `DIR/report.md`.
    pub markdown: PathBuf,
    /// `DIR/report.html`.
    pub html: PathBuf,
}

/// A report: title plus blocks in order. See the module documentation.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Report {
    title: String,
    blocks: Vec<Block>,
}

impl Report {
    /// An empty report.
    pub fn new(title: impl Into<String>) -> Self {
        Self {
            title: title.into(),
            blocks: Vec::new(),
        }
    }

    /// A section heading; `level` 2 (section) to 4, clamped (level 1 is the title).
    pub fn heading(&mut self, level: u8, text: impl Into<String>) -> &mut Self {
        self.blocks.push(Block::Heading {
            level: level.clamp(2, 4),
            text: text.into(),
        });
        self
    }

    /// A paragraph (inline `code` and **bold** allowed).
    pub fn paragraph(&mut self, text: impl Into<String>) -> &mut Self {
        self.blocks.push(Block::Paragraph(text.into()));
        self
    }

    /// A table.
    pub fn table(&mut self, table: Table) -> &mut Self {
        self.blocks.push(Block::Table(table));
        self
    }

    /// A figure: `stem` relative to the report directory (the PNG must exist when the
    /// report is written), with a caption. Figures are numbered in order.
    pub fn figure(&mut self, stem: impl Into<PathBuf>, caption: impl Into<String>) -> &mut Self {
        self.blocks.push(Block::Figure {
            stem: stem.into(),
            caption: caption.into(),
        });
        self
    }

    /// A note (informational box).
    pub fn note(&mut self, text: impl Into<String>) -> &mut Self {
        self.blocks.push(Block::Note {
            warning: false,
            text: text.into(),
        });
        self
    }

    /// A warning (highlighted box), e.g. a result outside its acceptance band.
    pub fn warning(&mut self, text: impl Into<String>) -> &mut Self {
        self.blocks.push(Block::Note {
            warning: true,
            text: text.into(),
        });
        self
    }

    /// Check figure stems: relative, without `..`.
    fn check_stems(&self) -> Result<()> {
        for b in &self.blocks {
            if let Block::Figure { stem, .. } = b {
                let ok = !stem.as_os_str().is_empty()
                    && stem.components().all(|c| matches!(c, Component::Normal(_)));
                if !ok {
                    bail!(
                        "figure stem {} must be a relative path inside the report directory",
                        stem.display()
                    );
                }
            }
        }
        Ok(())
    }

    /// The markdown text.
    pub fn to_markdown(&self) -> String {
        let mut md = String::new();
        let _ = writeln!(md, "# {}\n", md_plain(&one_line(&self.title)));
        let mut fig = 0;
        for b in &self.blocks {
            match b {
                Block::Heading { level, text } => {
                    let _ = writeln!(
                        md,
                        "{} {}\n",
                        "#".repeat(*level as usize),
                        md_plain(&one_line(text))
                    );
                }
                Block::Paragraph(text) => {
                    let _ = writeln!(md, "{}\n", md_inline(text.trim()));
                }
                Block::Table(t) => {
                    md_row(&mut md, &t.header);
                    md.push('|');
                    for a in &t.align {
                        md.push_str(match a {
                            Align::Left => "---|",
                            Align::Center => ":---:|",
                            Align::Right => "---:|",
                        });
                    }
                    md.push('\n');
                    for r in &t.rows {
                        md_row(&mut md, r);
                    }
                    md.push('\n');
                }
                Block::Figure { stem, caption } => {
                    fig += 1;
                    let png = md_link_target(&with_suffix(stem, "png"));
                    let svg = md_link_target(&with_suffix(stem, "svg"));
                    let _ = writeln!(
                        md,
                        "![Figure {fig}]({png})\n\n*Figure {fig}.* {} ([SVG]({svg}))\n",
                        md_inline(&one_line(caption))
                    );
                }
                Block::Note { warning, text } => {
                    let tag = if *warning { "Warning" } else { "Note" };
                    let body = md_inline(text.trim()).replace('\n', "\n> ");
                    let _ = writeln!(md, "> **{tag}:** {body}\n");
                }
            }
        }
        while md.ends_with("\n\n") {
            md.pop();
        }
        md
    }

    /// The self-contained HTML; figure PNGs are read from `dir` and embedded.
    pub fn to_html(&self, dir: &Path) -> Result<String> {
        self.check_stems()?;
        let mut h = String::new();
        let _ = write!(
            h,
            "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
             <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
             <title>{}</title>\n<style>\n{CSS}</style>\n</head>\n<body>\n<main>\n<h1>{}</h1>\n",
            escape(&self.title),
            escape(&self.title)
        );
        let mut fig = 0;
        for b in &self.blocks {
            match b {
                Block::Heading { level, text } => {
                    let _ = writeln!(h, "<h{level}>{}</h{level}>", escape(text));
                }
                Block::Paragraph(text) => {
                    let _ = writeln!(h, "<p>{}</p>", inline_html(text.trim()));
                }
                Block::Table(t) => {
                    h.push_str("<table>\n<thead><tr>");
                    for (c, a) in t.header.iter().zip(&t.align) {
                        let _ = write!(h, "<th{}>{}</th>", align_attr(*a), inline_html(c));
                    }
                    h.push_str("</tr></thead>\n<tbody>\n");
                    for r in &t.rows {
                        h.push_str("<tr>");
                        for (c, a) in r.iter().zip(&t.align) {
                            let _ = write!(h, "<td{}>{}</td>", align_attr(*a), inline_html(c));
                        }
                        h.push_str("</tr>\n");
                    }
                    h.push_str("</tbody>\n</table>\n");
                }
                Block::Figure { stem, caption } => {
                    fig += 1;
                    let png = dir.join(with_suffix(stem, "png"));
                    let bytes = std::fs::read(&png)
                        .with_context(|| format!("embedding figure {}", png.display()))?;
                    let svg_href = url_path(&with_suffix(stem, "svg"));
                    let _ = writeln!(
                        h,
                        "<figure>\n<img src=\"data:image/png;base64,{}\" alt=\"Figure {fig}: {}\">\n\
                         <figcaption><b>Figure {fig}.</b> {} <a href=\"{}\">SVG</a></figcaption>\n</figure>",
                        base64(&bytes),
                        escape(caption),
                        inline_html(caption),
                        escape(&svg_href)
                    );
                }
                Block::Note { warning, text } => {
                    let (class, tag) = if *warning {
                        ("warning", "Warning")
                    } else {
                        ("note", "Note")
                    };
                    let _ = writeln!(
                        h,
                        "<div class=\"{class}\"><b>{tag}:</b> {}</div>",
                        inline_html(text.trim())
                    );
                }
            }
        }
        h.push_str("</main>\n</body>\n</html>\n");
        Ok(h)
    }

    /// Write `dir/report.md` and `dir/report.html`, each atomically. Figures must have
    /// been rendered into `dir` first. Errors name the file.
    pub fn write(&self, dir: &Path) -> Result<ReportFiles> {
        self.check_stems()?;
        let markdown = dir.join("report.md");
        let html = dir.join("report.html");
        let page = self
            .to_html(dir)
            .with_context(|| format!("rendering {}", html.display()))?;
        let md = self.to_markdown();
        mps_core::io::write_atomic(&markdown, md.as_bytes())?;
        mps_core::io::write_atomic(&html, page.as_bytes())?;
        Ok(ReportFiles { markdown, html })
    }
}

const CSS: &str = "\
body { font-family: system-ui, -apple-system, 'Segoe UI', 'DejaVu Sans', sans-serif; color: #1b1b1b; background: #fff; margin: 0; line-height: 1.5; }
main { max-width: 980px; margin: 0 auto; padding: 1.5rem 1.25rem 3rem; }
h1 { font-size: 1.7rem; border-bottom: 2px solid #1f77b4; padding-bottom: .3rem; }
h2 { font-size: 1.35rem; margin-top: 2rem; border-bottom: 1px solid #ddd; }
h3 { font-size: 1.15rem; } h4 { font-size: 1rem; }
code { font-family: 'DejaVu Sans Mono', Menlo, Consolas, monospace; background: #f3f3f3; padding: 0 .25em; border-radius: 3px; font-size: .92em; }
table { border-collapse: collapse; margin: 1rem 0; font-size: .95rem; }
th, td { border: 1px solid #ccc; padding: .3rem .6rem; vertical-align: top; }
th { background: #f0f4f8; }
tbody tr:nth-child(even) { background: #fafafa; }
td.r, th.r { text-align: right; font-variant-numeric: tabular-nums; }
td.c, th.c { text-align: center; }
figure { margin: 1.5rem 0; }
figure img { max-width: 100%; height: auto; border: 1px solid #eee; }
figcaption { font-size: .92rem; color: #444; }
.note, .warning { padding: .6rem .9rem; margin: 1rem 0; border-left: 4px solid; border-radius: 3px; }
.note { background: #eef5fb; border-color: #1f77b4; }
.warning { background: #fdf0e6; border-color: #d62728; }
";

fn align_attr(a: Align) -> &'static str {
    match a {
        Align::Left => "",
        Align::Center => " class=\"c\"",
        Align::Right => " class=\"r\"",
    }
}

/// Collapse newlines (headings, captions and cells are one line in markdown).
fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

fn md_row(md: &mut String, cells: &[String]) {
    md.push('|');
    for c in cells {
        let c = md_inline(&one_line(c)).replace('|', "\\|");
        let _ = write!(md, " {c} |");
    }
    md.push('\n');
}

/// Markdown for plain text (title, headings): markup characters backslash-escaped.
fn md_plain(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        if matches!(c, '\\' | '`' | '*' | '_' | '<' | '[' | ']') {
            out.push('\\');
        }
        out.push(c);
    }
    out
}

/// Markdown for inline text: `code` and **bold** pass through; `<` outside code spans
/// is escaped so that no HTML tag gets interpreted.
fn md_inline(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    let mut rest = s;
    while let Some(a) = rest.find('`') {
        match rest[a + 1..].find('`') {
            Some(b) if b > 0 => {
                out.push_str(&rest[..a].replace('<', "\\<"));
                out.push_str(&rest[a..a + b + 2]);
                rest = &rest[a + b + 2..];
            }
            _ => break,
        }
    }
    out.push_str(&rest.replace('<', "\\<"));
    out
}

/// A relative path with `/` separators.
fn url_path(p: &Path) -> String {
    p.components()
        .map(|c| c.as_os_str().to_string_lossy())
        .collect::<Vec<_>>()
        .join("/")
}

/// A markdown link target; wrapped in `<>` when it has spaces or parentheses.
fn md_link_target(p: &Path) -> String {
    let s = url_path(p);
    if s.contains([' ', '(', ')']) {
        format!("<{s}>")
    } else {
        s
    }
}

/// HTML-escape text for element content and attribute values.
pub fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            _ => out.push(c),
        }
    }
    out
}

/// Minimal inline markdown to HTML: `` `code` `` and `**bold**`; all text escaped.
/// Unmatched markers stay literal; nothing is interpreted inside code spans.
pub fn inline_html(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 16);
    let mut rest = s;
    while !rest.is_empty() {
        let tick = rest.find('`');
        let star = rest.find("**");
        let (pos, is_code) = match (tick, star) {
            (Some(t), Some(b)) if t < b => (t, true),
            (Some(t), None) => (t, true),
            (_, Some(b)) => (b, false),
            (None, None) => break,
        };
        out.push_str(&escape(&rest[..pos]));
        let (marker, open, close) = if is_code {
            ("`", "<code>", "</code>")
        } else {
            ("**", "<strong>", "</strong>")
        };
        let after = &rest[pos + marker.len()..];
        match after.find(marker) {
            Some(end) if end > 0 => {
                let inner = &after[..end];
                out.push_str(open);
                if is_code {
                    out.push_str(&escape(inner));
                } else {
                    out.push_str(&inline_html(inner));
                }
                out.push_str(close);
                rest = &after[end + marker.len()..];
            }
            _ => {
                out.push_str(&escape(marker));
                rest = after;
            }
        }
    }
    out.push_str(&escape(rest));
    out
}

/// Standard base64 (RFC 4648 §4, with padding).
pub fn base64(bytes: &[u8]) -> String {
    const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            chunk.get(1).copied().unwrap_or(0),
            chunk.get(2).copied().unwrap_or(0),
        ];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        let sextet = |k: u32| ALPHABET[((n >> (18 - 6 * k)) & 63) as usize] as char;
        out.push(sextet(0));
        out.push(sextet(1));
        out.push(if chunk.len() > 1 { sextet(2) } else { '=' });
        out.push(if chunk.len() > 2 { sextet(3) } else { '=' });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plot::{Figure, LineChart, Series};

    /// Reference decoder for the round trip (strict: padded, canonical alphabet).
    fn decode_base64(s: &str) -> Vec<u8> {
        let val = |c: u8| -> u32 {
            match c {
                b'A'..=b'Z' => (c - b'A') as u32,
                b'a'..=b'z' => (c - b'a') as u32 + 26,
                b'0'..=b'9' => (c - b'0') as u32 + 52,
                b'+' => 62,
                b'/' => 63,
                _ => panic!("bad base64 char {c}"),
            }
        };
        assert_eq!(s.len() % 4, 0);
        let mut out = Vec::new();
        for q in s.as_bytes().chunks(4) {
            let pad = q.iter().filter(|&&c| c == b'=').count();
            let mut n = 0u32;
            for &c in q {
                n = (n << 6) | if c == b'=' { 0 } else { val(c) };
            }
            let bytes = [(n >> 16) as u8, (n >> 8) as u8, n as u8];
            out.extend_from_slice(&bytes[..3 - pad]);
        }
        out
    }

    #[test]
    fn base64_rfc4648_vectors() {
        for (input, expected) in [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ] {
            assert_eq!(base64(input.as_bytes()), expected, "{input:?}");
            assert_eq!(decode_base64(expected), input.as_bytes());
        }
    }

    #[test]
    fn base64_round_trip_all_bytes() {
        // Every byte value, at every length modulo 3.
        let data: Vec<u8> = (0..=255u8).cycle().take(3 * 256 + 2).collect();
        for len in [0, 1, 2, 3, 255, 256, 257, data.len()] {
            let enc = base64(&data[..len]);
            assert_eq!(enc.len(), len.div_ceil(3) * 4);
            assert_eq!(decode_base64(&enc), &data[..len]);
        }
        assert_eq!(base64(&[0xfb, 0xff]), "+/8=");
    }

    #[test]
    fn inline_markup_and_escaping() {
        assert_eq!(
            escape(r#"<a href="x">&'"#),
            "&lt;a href=&quot;x&quot;&gt;&amp;&#39;"
        );
        assert_eq!(
            inline_html("run `a<b` then **w/c & 0.8**"),
            "run <code>a&lt;b</code> then <strong>w/c &amp; 0.8</strong>"
        );
        assert_eq!(inline_html("**`x`**"), "<strong><code>x</code></strong>");
        assert_eq!(inline_html("`**not bold**`"), "<code>**not bold**</code>");
        assert_eq!(inline_html("2 * 3 ** 4 `x"), "2 * 3 ** 4 `x");
        assert_eq!(inline_html("a ``b"), "a ``b");
        assert_eq!(inline_html("plain"), "plain");
    }

    fn sample(dir: &Path) -> Report {
        LineChart::new("Front")
            .axes("t (s)", "z (m)")
            .series(Series::line("MPS", vec![(0.0, 0.0), (1.0, 1.0)]))
            .render(dir.join("figs/front"))
            .unwrap();
        let mut r = Report::new("Reproduction <Inazumi et al. 2025>");
        r.heading(2, "Flow test")
            .paragraph("Case `Case-1`, **60 min** after mixing & resting.")
            .table(
                Table::new(["case", "flow (mm)", "note"])
                    .align([Align::Left, Align::Right, Align::Center])
                    .row(["Case-1", "212", "<ok> & \"fine\""])
                    .row(["Case|2", "180", "**bold** cell"]),
            )
            .figure("figs/front", "Surge front, `MPS` vs data")
            .note("Reference from Table 3.")
            .warning("Flow <b>outside</b> the band");
        r
    }

    #[test]
    fn report_writes_markdown_and_self_contained_html() {
        let dir = std::env::temp_dir().join(format!("slurry-mps-report-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let r = sample(&dir);
        let files = r.write(&dir).unwrap();
        assert_eq!(files.markdown, dir.join("report.md"));

        let md = std::fs::read_to_string(&files.markdown).unwrap();
        assert!(md.starts_with("# Reproduction \\<Inazumi et al. 2025>\n\n## Flow test\n"));
        assert!(md.contains("| case | flow (mm) | note |\n|---|---:|:---:|\n"));
        assert!(md.contains("| Case\\|2 | 180 | **bold** cell |"));
        assert!(md.contains("![Figure 1](figs/front.png)"));
        assert!(md.contains("*Figure 1.* Surge front, `MPS` vs data ([SVG](figs/front.svg))"));
        assert!(md.contains("> **Note:** Reference from Table 3."));
        assert!(md.contains("> **Warning:** Flow \\<b>outside\\</b> the band"));
        assert!(md.ends_with("the band\n"));

        let html = std::fs::read_to_string(&files.html).unwrap();
        assert!(html.starts_with("<!DOCTYPE html>"));
        assert!(html.contains("<h1>Reproduction &lt;Inazumi et al. 2025&gt;</h1>"));
        assert!(html.contains("<td class=\"c\">&lt;ok&gt; &amp; &quot;fine&quot;</td>"));
        assert!(html.contains("<td>Case|2</td><td class=\"r\">180</td>"));
        assert!(html.contains("<td class=\"c\"><strong>bold</strong> cell</td>"));
        assert!(html.contains("<th class=\"r\">flow (mm)</th>"));
        assert!(html.contains(
            "<p>Case <code>Case-1</code>, <strong>60 min</strong> after mixing &amp; resting.</p>"
        ));
        assert!(html.contains("Flow &lt;b&gt;outside&lt;/b&gt; the band"));
        assert!(!html.contains("<b>outside</b>"));
        // The PNG is embedded byte for byte.
        let png = std::fs::read(dir.join("figs/front.png")).unwrap();
        let start = html.find("data:image/png;base64,").unwrap() + 22;
        let end = start + html[start..].find('"').unwrap();
        assert_eq!(decode_base64(&html[start..end]), png);
        assert!(html.contains("<a href=\"figs/front.svg\">SVG</a>"));
        // Nothing external but the SVG link: no stylesheet or script references.
        assert!(!html.contains("<link") && !html.contains("<script"));
        // No temporaries left next to the reports.
        let mut names: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .collect();
        names.sort();
        assert_eq!(names, ["figs", "report.html", "report.md"]);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn missing_figure_and_bad_stems_are_errors() {
        let dir =
            std::env::temp_dir().join(format!("slurry-mps-report-bad-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let mut r = Report::new("r");
        r.figure("nope", "missing");
        let err = format!("{:#}", r.write(&dir).unwrap_err());
        assert!(err.contains("nope.png"), "{err}");
        assert!(!dir.join("report.md").exists(), "nothing written on error");
        for stem in ["/abs/fig", "../up", ""] {
            let mut r = Report::new("r");
            r.figure(stem, "c");
            assert!(r.to_html(&dir).is_err(), "{stem:?} accepted");
        }
    }

    #[test]
    #[should_panic(expected = "2 cells for 3 columns")]
    fn short_table_row_panics() {
        let _ = Table::new(["a", "b", "c"]).row(["1", "2"]);
    }

    #[test]
    fn heading_levels_are_clamped_and_markdown_is_stable() {
        let mut r = Report::new("T");
        r.heading(1, "one").heading(9, "nine").paragraph("p\n");
        assert_eq!(r.to_markdown(), "# T\n\n## one\n\n#### nine\n\np\n");
        assert_eq!(md_link_target(Path::new("a b/c")), "<a b/c>");
        assert_eq!(md_inline("a<b `x<y` c"), "a\\<b `x<y` c");
        assert_eq!(md_plain("w_c *x*"), "w\\_c \\*x\\*");
        assert!(Table::new(["x"]).is_empty());
    }
}

//! HTML building blocks: escaping, tables, inline figures and the page frame (inline
//! CSS, a content-security policy that forbids every network load, and the small
//! render check that the headless-browser test reads).

use crate::plot::{Chart, render_svg};
use anyhow::Result;
use std::fmt::Write as _;

/// Escapes text for HTML character data and attribute values.
pub fn esc(text: &str) -> String {
    crate::plot::xml_escape(text)
}

/// A data table: the first column is a label, the others right-aligned numbers.
/// Header and cells are HTML fragments (escape text with [`esc`]).
pub fn table(header: &[&str], rows: &[Vec<String>]) -> String {
    table_with_class("data", header, rows)
}

/// A table of text columns (parameters), left-aligned.
pub fn text_table(header: &[&str], rows: &[Vec<String>]) -> String {
    table_with_class("text", header, rows)
}

fn table_with_class(class: &str, header: &[&str], rows: &[Vec<String>]) -> String {
    let mut out = format!("<table class=\"{class}\">\n<thead><tr>");
    for h in header {
        let _ = write!(out, "<th>{h}</th>");
    }
    out.push_str("</tr></thead>\n<tbody>\n");
    for row in rows {
        out.push_str("<tr>");
        for cell in row {
            let _ = write!(out, "<td>{cell}</td>");
        }
        out.push_str("</tr>\n");
    }
    out.push_str("</tbody>\n</table>\n");
    out
}

/// A chart drawn as inline SVG in a `<figure>` with its caption (HTML).
pub fn figure(id: &str, chart: &Chart, caption: &str) -> Result<String> {
    let svg = render_svg(chart)?;
    // Inline SVG in HTML is in the SVG namespace without the attribute; dropping it
    // leaves the page without a single URL.
    let svg = svg.replacen(" xmlns=\"http://www.w3.org/2000/svg\"", "", 1);
    let svg = svg.replacen("<svg ", "<svg role=\"img\" ", 1);
    Ok(format!(
        "<figure id=\"{id}\">\n<div class=\"chart\">{svg}</div>\n<figcaption>{caption}</figcaption>\n</figure>\n"
    ))
}

/// A section with its heading.
pub fn section(id: &str, heading: &str, body: &str) -> String {
    format!("<section id=\"{id}\">\n<h2>{heading}</h2>\n{body}</section>\n")
}

/// The inline style sheet.
const CSS: &str = r#"
:root { --ink: #1d1d1f; --muted: #5b5b66; --rule: #d8d8de; --band: #f5f5f8;
        --accent: #1f5fa8; --assumed: #8a5300; --assumed-bg: #fff4e0; }
* { box-sizing: border-box; }
html { background: #ffffff; }
body { margin: 0 auto; max-width: 1040px; padding: 28px 32px 60px; color: var(--ink);
       font: 16px/1.5 "DejaVu Sans", "Liberation Sans", Verdana, Arial, sans-serif; }
header { border-bottom: 3px solid var(--accent); padding-bottom: 12px; margin-bottom: 18px; }
h1 { font-size: 27px; line-height: 1.25; margin: 0 0 8px; }
h2 { font-size: 21px; margin: 34px 0 10px; padding-bottom: 4px; border-bottom: 1px solid var(--rule); }
h3 { font-size: 17px; margin: 22px 0 8px; }
p { margin: 8px 0; }
.citation { color: var(--muted); margin: 4px 0 10px; }
.meta { color: var(--muted); font-size: 14px; }
.note { color: var(--muted); font-size: 14px; }
.warning { background: var(--assumed-bg); border-left: 4px solid var(--assumed); padding: 8px 12px; }
nav ol { columns: 2; margin: 6px 0; padding-left: 22px; }
nav a { color: var(--accent); text-decoration: none; }
table { border-collapse: collapse; margin: 10px 0 14px; font-size: 13.5px; }
th, td { padding: 4px 8px; border-bottom: 1px solid var(--rule); vertical-align: top; }
th { text-align: left; background: var(--band); border-bottom: 2px solid var(--rule); font-weight: 600; }
table.data td { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
table.data td:first-child { text-align: left; white-space: normal; }
table.text td { text-align: left; }
table.text td:first-child { min-width: 13em; }
tr.assumed td { background: var(--assumed-bg); }
.badge { display: inline-block; font-size: 12px; font-weight: 600; padding: 0 6px; border-radius: 3px;
         color: var(--assumed); border: 1px solid var(--assumed); background: var(--assumed-bg); }
.ok { color: #1b7a32; font-weight: 600; }
.off { color: #9b1c1c; font-weight: 600; }
.roundoff { color: var(--muted); }
figure { margin: 16px 0 22px; }
.chart svg { display: block; width: 100%; height: auto; border: 1px solid var(--rule); }
figcaption { font-size: 14px; color: var(--muted); margin-top: 6px; }
code { font-family: "DejaVu Sans Mono", monospace; font-size: 13px; background: var(--band); padding: 0 3px; }
footer { margin-top: 40px; border-top: 1px solid var(--rule); padding-top: 10px; }
"#;

/// Collects script errors from the start of the page.
const ERROR_TRAP: &str = r#"window.flexarmErrors = [];
window.addEventListener("error", function (e) { window.flexarmErrors.push(String(e.message)); });"#;

/// Checks, after layout, that every figure drew something: writes the outcome into
/// `body[data-render-check]` and the console (read by `tests/cli_report.rs`).
const RENDER_CHECK: &str = r#"(function () {
  var svgs = document.querySelectorAll("svg"), empty = 0;
  for (var i = 0; i < svgs.length; i++) {
    var box = svgs[i].getBoundingClientRect(), ink = svgs[i].getBBox();
    if (!(box.width > 0 && box.height > 0 && ink.width > 0 && ink.height > 0)) { empty++; }
  }
  var ok = svgs.length > 0 && empty === 0 && window.flexarmErrors.length === 0;
  var status = (ok ? "ok" : "fail") + " svg=" + svgs.length + " empty=" + empty +
    " errors=" + window.flexarmErrors.length;
  document.body.setAttribute("data-render-check", status);
  console.log("flexarm-report-check: " + status);
})();"#;

/// The whole page.
pub fn page(title: &str, body: &str) -> String {
    format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
         <meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; \
         style-src 'unsafe-inline'; script-src 'unsafe-inline'\">\n\
         <title>{}</title>\n<style>{CSS}</style>\n<script>{ERROR_TRAP}</script>\n</head>\n\
         <body>\n{body}<script>{RENDER_CHECK}</script>\n</body>\n</html>\n",
        esc(title)
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plot::Series;

    #[test]
    fn escapes_markup() {
        assert_eq!(
            esc("a < b & \"c\" > d"),
            "a &lt; b &amp; &quot;c&quot; &gt; d"
        );
    }

    #[test]
    fn figures_are_inline_svg_without_urls() {
        let chart = Chart::new("t", "x (m)", "y (m)")
            .with_series(Series::line("s", [(0.0, 0.0), (1.0, 1.0)]));
        let f = figure("fig", &chart, "caption").unwrap();
        assert!(f.contains("<svg role=\"img\" "));
        assert!(!f.contains("http"));
        assert!(f.contains("<figcaption>caption</figcaption>"));
    }

    #[test]
    fn tables_have_one_cell_per_value() {
        let t = table(&["a", "b"], &[vec!["1".into(), "2".into()]]);
        assert_eq!(t.matches("<td>").count(), 2);
        assert_eq!(t.matches("<th>").count(), 2);
    }
}

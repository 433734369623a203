//! A self-contained HTML page of sections, paragraphs, tables and figures
//! (the study report of `squeal run`). Only string building: the caller
//! writes the file. Text is escaped; figure and CSV paths are relative links.

use std::fmt::Write;

/// One block of the page.
#[derive(Clone, Debug)]
enum Block {
    Heading(usize, String),
    Paragraph(String),
    Table {
        header: Vec<String>,
        rows: Vec<Vec<String>>,
        csv: Option<String>,
    },
    Figure {
        png: String,
        svg: String,
        caption: String,
    },
    Note(String),
}

/// The page being built.
#[derive(Clone, Debug, Default)]
pub struct Page {
    title: String,
    blocks: Vec<Block>,
}

/// `&`, `<`, `>` and `"` replaced by entities.
pub fn escape(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            _ => o.push(c),
        }
    }
    o
}

const STYLE: &str = "body{font-family:system-ui,sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;color:#222;line-height:1.45}\
h1{border-bottom:2px solid #0072b2}h2{margin-top:2em;border-bottom:1px solid #ccc}\
table{border-collapse:collapse;margin:1em 0;font-size:0.92em}th,td{border:1px solid #bbb;padding:0.25em 0.6em;text-align:right}\
th{background:#eef4f8}td:first-child,th:first-child{text-align:left}\
figure{margin:1.2em 0}figure img{max-width:100%;border:1px solid #ddd}figcaption{font-size:0.9em;color:#444}\
.note{background:#fff8e1;border-left:4px solid #e69f00;padding:0.5em 1em}.csv{font-size:0.85em}";

impl Page {
    pub fn new(title: impl Into<String>) -> Self {
        Page {
            title: title.into(),
            blocks: Vec::new(),
        }
    }

    /// A section heading (level 2) or sub-heading (level 3).
    pub fn heading(&mut self, level: usize, text: impl Into<String>) -> &mut Self {
        self.blocks.push(Block::Heading(level.clamp(2, 4), text.into()));
        self
    }

    pub fn paragraph(&mut self, text: impl Into<String>) -> &mut Self {
        self.blocks.push(Block::Paragraph(text.into()));
        self
    }

    /// A highlighted remark (a failure, a deviation from the paper).
    pub fn note(&mut self, text: impl Into<String>) -> &mut Self {
        self.blocks.push(Block::Note(text.into()));
        self
    }

    /// A table; `csv` is the relative path of the same table as CSV, linked below it.
    pub fn table(&mut self, header: Vec<String>, rows: Vec<Vec<String>>, csv: Option<&str>) -> &mut Self {
        self.blocks.push(Block::Table {
            header,
            rows,
            csv: csv.map(str::to_string),
        });
        self
    }

    /// A figure from its relative stem (`case1/gchbm/limit_cycles` → `.png` shown, `.svg` linked).
    pub fn figure(&mut self, stem: &str, caption: impl Into<String>) -> &mut Self {
        self.blocks.push(Block::Figure {
            png: format!("{stem}.png"),
            svg: format!("{stem}.svg"),
            caption: caption.into(),
        });
        self
    }

    /// The whole page.
    pub fn render(&self) -> String {
        let mut o = String::new();
        let _ = write!(
            o,
            "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{}</title><style>{STYLE}</style></head><body>\n<h1>{}</h1>\n",
            escape(&self.title),
            escape(&self.title)
        );
        for b in &self.blocks {
            match b {
                Block::Heading(l, t) => {
                    let _ = writeln!(o, "<h{l}>{}</h{l}>", escape(t));
                }
                Block::Paragraph(t) => {
                    let _ = writeln!(o, "<p>{}</p>", escape(t));
                }
                Block::Note(t) => {
                    let _ = writeln!(o, "<p class=\"note\">{}</p>", escape(t));
                }
                Block::Table { header, rows, csv } => {
                    o.push_str("<table><thead><tr>");
                    for h in header {
                        let _ = write!(o, "<th>{}</th>", escape(h));
                    }
                    o.push_str("</tr></thead><tbody>\n");
                    for r in rows {
                        o.push_str("<tr>");
                        for c in r {
                            let _ = write!(o, "<td>{}</td>", escape(c));
                        }
                        o.push_str("</tr>\n");
                    }
                    o.push_str("</tbody></table>\n");
                    if let Some(c) = csv {
                        let _ = writeln!(o, "<p class=\"csv\"><a href=\"{0}\">{0}</a></p>", escape(c));
                    }
                }
                Block::Figure { png, svg, caption } => {
                    let _ = writeln!(
                        o,
                        "<figure><a href=\"{1}\"><img src=\"{0}\" alt=\"{2}\"></a><figcaption>{2} (<a href=\"{1}\">SVG</a>)</figcaption></figure>",
                        escape(png),
                        escape(svg),
                        escape(caption)
                    );
                }
            }
        }
        o.push_str("</body></html>\n");
        o
    }
}

/// The page's figures: the relative PNG and SVG paths it links.
impl Page {
    pub fn figure_paths(&self) -> Vec<String> {
        self.blocks
            .iter()
            .filter_map(|b| match b {
                Block::Figure { png, svg, .. } => Some([png.clone(), svg.clone()]),
                _ => None,
            })
            .flatten()
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn escapes_and_links() {
        let mut p = Page::new("A <b> & c");
        p.heading(2, "x < y")
            .paragraph("μ = 0.3 \"quoted\"")
            .table(
                vec!["a".into(), "b".into()],
                vec![vec!["1".into(), "<2>".into()]],
                Some("t.csv"),
            )
            .figure("case1/fig", "cap & more");
        let h = p.render();
        assert!(h.contains("<title>A &lt;b&gt; &amp; c</title>"));
        assert!(h.contains("<h2>x &lt; y</h2>"));
        assert!(h.contains("&quot;quoted&quot;"));
        assert!(h.contains("<td>&lt;2&gt;</td>"));
        assert!(h.contains("src=\"case1/fig.png\"") && h.contains("href=\"case1/fig.svg\""));
        assert!(h.contains("href=\"t.csv\""));
        assert_eq!(p.figure_paths(), vec!["case1/fig.png", "case1/fig.svg"]);
        assert!(!h.contains("<b>"));
    }
}

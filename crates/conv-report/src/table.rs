//! A small table model shared by the text, Markdown and HTML reports, so
//! that the three show the same columns in the same order.

/// A table: a header row, an optional unit row, and body rows of cells.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Table {
    pub header: Vec<String>,
    /// One unit per column ("" where none applies).
    pub units: Vec<String>,
    pub rows: Vec<Vec<String>>,
    /// How many leading columns hold words (left-aligned); the rest hold
    /// numbers (right-aligned).
    pub left: usize,
}

impl Table {
    pub fn new(columns: &[(&str, &str)]) -> Table {
        Table {
            header: columns.iter().map(|c| c.0.to_string()).collect(),
            units: columns.iter().map(|c| c.1.to_string()).collect(),
            rows: Vec::new(),
            left: 1,
        }
    }

    /// Left-aligns the first `n` columns.
    pub fn left(mut self, n: usize) -> Table {
        self.left = n.max(1);
        self
    }

    pub fn push(&mut self, row: Vec<String>) {
        self.rows.push(row);
    }

    fn has_units(&self) -> bool {
        self.units.iter().any(|u| !u.is_empty())
    }

    /// Column-aligned plain text: the first column left-aligned (it names the
    /// row), the rest right-aligned (they hold numbers).
    pub fn to_text(&self, indent: &str) -> String {
        let n = self.header.len();
        let units: Vec<String> = self
            .units
            .iter()
            .map(|u| {
                if u.is_empty() {
                    String::new()
                } else {
                    format!("[{u}]")
                }
            })
            .collect();
        let mut width = vec![0usize; n];
        let all = std::iter::once(&self.header)
            .chain(std::iter::once(&units))
            .chain(self.rows.iter());
        for row in all {
            for (w, cell) in width.iter_mut().zip(row) {
                *w = (*w).max(cell.chars().count());
            }
        }
        let line = |row: &[String]| {
            let mut s = String::from(indent);
            for (i, w) in width.iter().enumerate() {
                let cell = row.get(i).map_or("", String::as_str);
                if i > 0 {
                    s.push_str("  ");
                }
                if i < self.left {
                    s.push_str(&format!("{cell:<w$}"));
                } else {
                    s.push_str(&format!("{cell:>w$}"));
                }
            }
            s.truncate(s.trim_end().len());
            s.push('\n');
            s
        };
        let mut out = line(&self.header);
        if self.has_units() {
            out.push_str(&line(&units));
        }
        for r in &self.rows {
            out.push_str(&line(r));
        }
        out
    }

    /// A GitHub-flavoured Markdown pipe table; units join the header cells.
    pub fn to_markdown(&self) -> String {
        let cell = |s: &str| s.replace('|', "\\|");
        let head: Vec<String> = self
            .header
            .iter()
            .zip(&self.units)
            .map(|(h, u)| {
                if u.is_empty() {
                    cell(h)
                } else {
                    format!("{} [{}]", cell(h), cell(u))
                }
            })
            .collect();
        let mut out = format!("| {} |\n", head.join(" | "));
        let align: Vec<&str> = (0..self.header.len())
            .map(|i| if i < self.left { ":--" } else { "--:" })
            .collect();
        out.push_str(&format!("| {} |\n", align.join(" | ")));
        for r in &self.rows {
            let cells: Vec<String> = r.iter().map(|c| cell(c)).collect();
            out.push_str(&format!("| {} |\n", cells.join(" | ")));
        }
        out
    }

    /// An HTML table; every cell is escaped.
    pub fn to_html(&self, class: &str) -> String {
        let mut out = format!("<table class=\"{class}\">\n<thead><tr>");
        for (h, u) in self.header.iter().zip(&self.units) {
            if u.is_empty() {
                out.push_str(&format!("<th>{}</th>", escape(h)));
            } else {
                out.push_str(&format!(
                    "<th>{}<br><span class=\"unit\">[{}]</span></th>",
                    escape(h),
                    escape(u)
                ));
            }
        }
        out.push_str("</tr></thead>\n<tbody>\n");
        for r in &self.rows {
            out.push_str("<tr>");
            for (i, c) in r.iter().enumerate() {
                if i < self.left {
                    out.push_str(&format!("<td class=\"l\">{}</td>", escape(c)));
                } else {
                    out.push_str(&format!("<td>{}</td>", escape(c)));
                }
            }
            out.push_str("</tr>\n");
        }
        out.push_str("</tbody>\n</table>\n");
        out
    }
}

/// Escapes text for HTML element content and attribute values.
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_alignment_and_markdown_escaping() {
        let mut t = Table::new(&[("gear", ""), ("speed", "m/s")]);
        t.push(vec!["1".into(), "0.540".into()]);
        t.push(vec!["a|b".into(), "4.32".into()]);
        assert_eq!(
            t.to_text(""),
            "gear  speed\n      [m/s]\n1     0.540\na|b    4.32\n"
        );
        assert!(t.to_markdown().contains("| a\\|b | 4.32 |"));
        assert!(t
            .to_html("x")
            .contains("<th>speed<br><span class=\"unit\">[m/s]</span></th>"));
    }
}

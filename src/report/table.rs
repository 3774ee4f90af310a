//! Markdown tables (GitHub-flavoured): a header row, an alignment per column, string cells.

/// Column alignment.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Align {
    Left,
    Right,
    Center,
}

/// A markdown table. Cells are escaped (`|` and newlines) when written.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Table {
    pub headers: Vec<String>,
    pub align: Vec<Align>,
    pub rows: Vec<Vec<String>>,
}

impl Table {
    /// A table with these column headers, all left-aligned.
    pub fn new<S: Into<String>>(headers: impl IntoIterator<Item = S>) -> Self {
        let headers: Vec<String> = headers.into_iter().map(Into::into).collect();
        let align = vec![Align::Left; headers.len()];
        Self { headers, align, rows: Vec::new() }
    }

    /// Sets the alignment of every column (missing entries stay as they were).
    pub fn with_align(mut self, align: &[Align]) -> Self {
        for (a, b) in self.align.iter_mut().zip(align) {
            *a = *b;
        }
        self
    }

    /// Appends a row; short rows are padded with empty cells, long rows are an error.
    pub fn push<S: Into<String>>(&mut self, row: impl IntoIterator<Item = S>) -> &mut Self {
        let mut r: Vec<String> = row.into_iter().map(Into::into).collect();
        assert!(r.len() <= self.headers.len(), "row of {} cells in a table of {} columns", r.len(), self.headers.len());
        r.resize(self.headers.len(), String::new());
        self.rows.push(r);
        self
    }

    fn escape(s: &str) -> String {
        s.replace('|', "\\|").replace('\n', " ")
    }

    /// The table as markdown text, one line per row, ending with a newline.
    pub fn to_markdown(&self) -> String {
        let mut out = String::new();
        let line = |cells: &[String]| {
            let mut l = String::from("|");
            for c in cells {
                l.push(' ');
                l.push_str(&Self::escape(c));
                l.push_str(" |");
            }
            l.push('\n');
            l
        };
        out.push_str(&line(&self.headers));
        out.push('|');
        for a in &self.align {
            out.push_str(match a {
                Align::Left => " --- |",
                Align::Right => " ---: |",
                Align::Center => " :---: |",
            });
        }
        out.push('\n');
        for r in &self.rows {
            out.push_str(&line(r));
        }
        out
    }
}

/// A float in scientific notation with `digits` significant digits after the point, the
/// format the reports use for measured/expected figures (`-` for NaN).
pub fn sci(x: f64, digits: usize) -> String {
    if x.is_nan() {
        "-".into()
    } else {
        format!("{x:.digits$e}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn markdown_layout_and_escaping() {
        let mut t = Table::new(["name", "value"]).with_align(&[Align::Left, Align::Right]);
        t.push(["a|b", "1"]);
        t.push(["c"]);
        assert_eq!(t.to_markdown(), "| name | value |\n| --- | ---: |\n| a\\|b | 1 |\n| c |  |\n");
        assert_eq!(sci(1234.5, 2), "1.23e3");
        assert_eq!(sci(f64::NAN, 2), "-");
    }
}

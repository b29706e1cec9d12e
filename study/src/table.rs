//! The one table type of the report, and its three renderers: Markdown and HTML for people,
//! CSV for scripts.
//!
//! A table is built once. Each cell holds its value (what the CSV writes, at full precision)
//! and how the pages show it (rounded, signed, in words, bold). A column can be on the pages
//! only (a combined view such as `τ1ma / τ2ma`) or in the CSV only (the parts of it), so the
//! people's table and the scripts' table come from the same rows.

use std::fmt::Write as _;

/// Where a column appears.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Show {
    Both,
    Page,
    Csv,
}

/// Horizontal alignment on the pages.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Align {
    Left,
    Right,
}

/// A column: its title on the pages, its name in the CSV header.
#[derive(Clone, Debug)]
pub struct Column {
    title: String,
    key: String,
    align: Align,
    show: Show,
}

impl Column {
    /// A column titled `title` on the pages and `key` in the CSV.
    pub fn new(title: impl Into<String>, key: impl Into<String>) -> Self {
        Self {
            title: title.into(),
            key: key.into(),
            align: Align::Left,
            show: Show::Both,
        }
    }

    /// A column of the pages only.
    pub fn page(title: impl Into<String>) -> Self {
        Self {
            show: Show::Page,
            ..Self::new(title, "")
        }
    }

    /// A column of the CSV only.
    pub fn csv(key: impl Into<String>) -> Self {
        Self {
            show: Show::Csv,
            ..Self::new("", key)
        }
    }

    /// Right-aligned on the pages (numbers).
    pub fn right(mut self) -> Self {
        self.align = Align::Right;
        self
    }
}

/// What a cell holds, as the CSV writes it.
#[derive(Clone, Debug, PartialEq)]
enum Value {
    /// No value: empty in the CSV, a dash on the pages.
    Missing,
    Text(String),
    /// Written in the CSV at full precision (Rust's shortest round-trip form).
    Number(f64),
    Integer(i64),
    Flag(bool),
}

/// How the pages show a number.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// As in the CSV.
    Full,
    /// `digits` decimals.
    Fixed(usize),
    /// `digits` decimals with a sign, for differences.
    Signed(usize),
}

/// One cell: its value and its look on the pages.
#[derive(Clone, Debug)]
pub struct Cell {
    value: Value,
    format: Format,
    /// Shown on the pages instead of the formatted value.
    shown: Option<String>,
    strong: bool,
}

impl Cell {
    fn of(value: Value) -> Self {
        Self {
            value,
            format: Format::Full,
            shown: None,
            strong: false,
        }
    }

    pub fn missing() -> Self {
        Self::of(Value::Missing)
    }

    pub fn text(text: impl Into<String>) -> Self {
        Self::of(Value::Text(text.into()))
    }

    /// A number shown in `format`.
    pub fn number(value: f64, format: Format) -> Self {
        Self {
            format,
            ..Self::of(Value::Number(value))
        }
    }

    /// A number shown with `digits` decimals, or a missing cell.
    pub fn fixed(value: Option<f64>, digits: usize) -> Self {
        value.map_or_else(Self::missing, |v| Self::number(v, Format::Fixed(digits)))
    }

    pub fn integer(n: i64) -> Self {
        Self::of(Value::Integer(n))
    }

    /// A count, such as simulations.
    pub fn count(n: usize) -> Self {
        Self::integer(i64::try_from(n).expect("a count fits in an i64"))
    }

    /// A flag: `true`/`false` in the CSV, `yes` or `no` on the pages.
    pub fn flag(value: bool, yes: &str, no: &str) -> Self {
        Self::of(Value::Flag(value)).shown(if value { yes } else { no })
    }

    /// Shows `text` on the pages; the CSV keeps the value.
    pub fn shown(mut self, text: impl Into<String>) -> Self {
        self.shown = Some(text.into());
        self
    }

    /// Bold on the pages.
    pub fn strong(mut self) -> Self {
        self.strong = true;
        self
    }

    /// The text on the pages, before escaping and emphasis.
    fn page_text(&self) -> String {
        if let Some(text) = &self.shown {
            return text.clone();
        }
        match (&self.value, self.format) {
            (Value::Missing, _) => "—".to_owned(),
            (Value::Text(text), _) => text.clone(),
            (Value::Number(v), Format::Full) => v.to_string(),
            (Value::Number(v), Format::Fixed(digits)) => format!("{v:.digits$}"),
            // Round first so a tiny negative difference prints as +0.000, not -0.000.
            (Value::Number(v), Format::Signed(digits)) => {
                let scale = 10f64.powi(digits as i32);
                format!("{:+.digits$}", (v * scale).round() / scale + 0.0)
            }
            (Value::Integer(n), _) => n.to_string(),
            (Value::Flag(b), _) => b.to_string(),
        }
    }

    /// The CSV field, before quoting.
    fn csv_text(&self) -> String {
        match &self.value {
            Value::Missing => String::new(),
            Value::Text(text) => text.clone(),
            Value::Number(v) => v.to_string(),
            Value::Integer(n) => n.to_string(),
            Value::Flag(b) => b.to_string(),
        }
    }
}

/// A row, with an optional HTML class for styling (`ours`, `paper`, …).
#[derive(Clone, Debug)]
struct Row {
    cells: Vec<Cell>,
    class: Option<&'static str>,
}

/// Columns and rows of cells.
#[derive(Clone, Debug)]
pub struct Table {
    columns: Vec<Column>,
    rows: Vec<Row>,
}

impl Table {
    pub fn new(columns: Vec<Column>) -> Self {
        Self {
            columns,
            rows: Vec::new(),
        }
    }

    /// Appends a row, one cell per column.
    ///
    /// # Panics
    /// If the row does not have one cell per column: a bug in the table's builder.
    pub fn push(&mut self, cells: Vec<Cell>) {
        self.push_classed(None, cells);
    }

    /// Appends a row with an HTML class.
    ///
    /// # Panics
    /// As [`Table::push`].
    pub fn push_classed(&mut self, class: Option<&'static str>, cells: Vec<Cell>) {
        assert_eq!(
            cells.len(),
            self.columns.len(),
            "a row needs one cell per column"
        );
        self.rows.push(Row { cells, class });
    }

    /// One table of `parts` with the same columns, each row led by its part's cell in a new
    /// first column (one CSV for all scenarios from one table per scenario).
    pub fn stack(first: Column, parts: impl IntoIterator<Item = (Cell, Table)>) -> Table {
        let mut stacked: Option<Table> = None;
        for (lead, part) in parts {
            let table = stacked.get_or_insert_with(|| {
                let columns = std::iter::once(first.clone())
                    .chain(part.columns.iter().cloned())
                    .collect();
                Table::new(columns)
            });
            for row in part.rows {
                let cells = std::iter::once(lead.clone()).chain(row.cells).collect();
                table.push_classed(row.class, cells);
            }
        }
        stacked.unwrap_or_else(|| Table::new(vec![first]))
    }

    /// The columns (and their indices) a page or the CSV shows.
    fn shown(&self, page: bool) -> impl Iterator<Item = (usize, &Column)> {
        let hidden = if page { Show::Csv } else { Show::Page };
        self.columns
            .iter()
            .enumerate()
            .filter(move |(_, c)| c.show != hidden)
    }

    /// A GitHub-flavoured Markdown table.
    pub fn markdown(&self) -> String {
        let columns: Vec<(usize, &Column)> = self.shown(true).collect();
        let mut out = String::new();
        let titles: Vec<String> = columns.iter().map(|(_, c)| md_escape(&c.title)).collect();
        let _ = writeln!(out, "| {} |", titles.join(" | "));
        let rules: Vec<&str> = columns
            .iter()
            .map(|(_, c)| match c.align {
                Align::Left => "---",
                Align::Right => "---:",
            })
            .collect();
        let _ = writeln!(out, "|{}|", rules.join("|"));
        for row in &self.rows {
            let cells: Vec<String> = columns
                .iter()
                .map(|&(i, _)| {
                    let cell = &row.cells[i];
                    let text = md_escape(&cell.page_text());
                    if cell.strong && !text.is_empty() {
                        format!("**{text}**")
                    } else {
                        text
                    }
                })
                .collect();
            let _ = writeln!(out, "| {} |", cells.join(" | "));
        }
        out
    }

    /// An HTML `<table>`; right-aligned cells have the class `num`.
    pub fn html(&self) -> String {
        let columns: Vec<(usize, &Column)> = self.shown(true).collect();
        let class = |c: &Column| match c.align {
            Align::Left => "",
            Align::Right => " class=\"num\"",
        };
        let mut out = String::from("<table>\n<thead><tr>");
        for (_, c) in &columns {
            let _ = write!(out, "<th{}>{}</th>", class(c), html_escape(&c.title));
        }
        out.push_str("</tr></thead>\n<tbody>\n");
        for row in &self.rows {
            match row.class {
                Some(name) => {
                    let _ = write!(out, "<tr class=\"{}\">", html_escape(name));
                }
                None => out.push_str("<tr>"),
            }
            for &(i, c) in &columns {
                let cell = &row.cells[i];
                let text = html_escape(&cell.page_text());
                if cell.strong {
                    let _ = write!(out, "<td{}><strong>{text}</strong></td>", class(c));
                } else {
                    let _ = write!(out, "<td{}>{text}</td>", class(c));
                }
            }
            out.push_str("</tr>\n");
        }
        out.push_str("</tbody>\n</table>\n");
        out
    }

    /// CSV (RFC 4180 quoting, `\n` line ends), values at full precision.
    pub fn csv(&self) -> String {
        let columns: Vec<(usize, &Column)> = self.shown(false).collect();
        let mut out = String::new();
        let keys: Vec<String> = columns.iter().map(|(_, c)| csv_field(&c.key)).collect();
        let _ = writeln!(out, "{}", keys.join(","));
        for row in &self.rows {
            let fields: Vec<String> = columns
                .iter()
                .map(|&(i, _)| csv_field(&row.cells[i].csv_text()))
                .collect();
            let _ = writeln!(out, "{}", fields.join(","));
        }
        out
    }
}

/// Escapes what would end a Markdown table cell or start markup in it; `_` inside words and a
/// lone `[` stay literal in CommonMark, so titles like `x_em [m]` read as written.
pub(crate) fn md_escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '\\' | '|' | '*' | '`' | '<' => {
                out.push('\\');
                out.push(c);
            }
            '\n' | '\r' => out.push(' '),
            c => out.push(c),
        }
    }
    out
}

/// Escapes text for HTML content and attribute values.
pub fn html_escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    // pulldown-cmark's own escaper, already built for the prose.
    pulldown_cmark_escape::escape_html(&mut out, text).expect("writing to a String cannot fail");
    out
}

/// Quotes a CSV field when it holds a comma, a quote or a line break.
fn csv_field(text: &str) -> String {
    if text.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", text.replace('"', "\"\""))
    } else {
        text.to_owned()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A table whose cells need escaping in every format.
    fn tricky() -> Table {
        let mut table = Table::new(vec![
            Column::new("name", "name"),
            Column::new("x [m]", "x").right(),
            Column::page("note"),
            Column::csv("ok"),
        ]);
        table.push_classed(
            Some("ours"),
            vec![
                Cell::text(r#"a|b, "c" <d> & *e* \f"#),
                Cell::number(-0.0001, Format::Signed(3)),
                Cell::text("fine").strong(),
                Cell::flag(true, "kept", "exceeded"),
            ],
        );
        table.push(vec![
            Cell::text("line\nbreak"),
            Cell::fixed(None, 3),
            Cell::flag(false, "kept", "exceeded"),
            Cell::count(7),
        ]);
        table
    }

    #[test]
    fn markdown_escapes_cells_and_keeps_one_line_per_row() {
        let md = tricky().markdown();
        let lines: Vec<&str> = md.lines().collect();
        assert_eq!(lines.len(), 4, "{md}");
        assert_eq!(lines[0], "| name | x [m] | note |");
        assert_eq!(lines[1], "|---|---:|---|");
        assert_eq!(
            lines[2],
            r#"| a\|b, "c" \<d> & \*e\* \\f | +0.000 | **fine** |"#
        );
        assert_eq!(lines[3], "| line break | — | exceeded |");
    }

    #[test]
    fn markdown_cells_read_back_literally() {
        // A CommonMark parser with tables must see exactly the cell text, not markup.
        use pulldown_cmark::{Event, Options, Parser, Tag, TagEnd};
        let md = tricky().markdown();
        let mut cells = Vec::new();
        let mut current: Option<String> = None;
        for event in Parser::new_ext(&md, Options::ENABLE_TABLES) {
            match event {
                Event::Start(Tag::TableCell) => current = Some(String::new()),
                Event::End(TagEnd::TableCell) => cells.extend(current.take()),
                Event::Text(t) | Event::Code(t) => {
                    if let Some(c) = current.as_mut() {
                        c.push_str(&t);
                    }
                }
                Event::Start(Tag::Emphasis) => panic!("markup leaked from a cell: {md}"),
                _ => {}
            }
        }
        assert_eq!(
            cells,
            [
                "name",
                "x [m]",
                "note",
                r#"a|b, "c" <d> & *e* \f"#,
                "+0.000",
                "fine",
                "line break",
                "—",
                "exceeded"
            ]
        );
    }

    #[test]
    fn html_escapes_text_and_marks_classes_and_numbers() {
        let html = tricky().html();
        assert!(
            html.contains(
                "<thead><tr><th>name</th><th class=\"num\">x [m]</th><th>note</th></tr></thead>"
            ),
            "{html}"
        );
        assert!(
            html.contains(
                "<tr class=\"ours\"><td>a|b, &quot;c&quot; &lt;d&gt; &amp; *e* \\f</td>\
                 <td class=\"num\">+0.000</td><td><strong>fine</strong></td></tr>"
            ),
            "{html}"
        );
        let second = "<tr><td>line\nbreak</td><td class=\"num\">—</td><td>exceeded</td></tr>";
        assert!(html.contains(second), "{html}");
        assert!(!html.contains("ok"), "a CSV-only column leaked: {html}");
    }

    #[test]
    fn csv_quotes_only_what_needs_it_and_keeps_full_precision() {
        let csv = tricky().csv();
        assert_eq!(
            csv,
            "name,x,ok\n\"a|b, \"\"c\"\" <d> & *e* \\f\",-0.0001,true\n\"line\nbreak\",,7\n"
        );
    }

    #[test]
    fn numbers_format_on_the_pages_and_not_in_the_csv() {
        let third = 1.0 / 3.0;
        let mut table = Table::new(vec![
            Column::new("full", "full"),
            Column::new("fixed", "fixed"),
            Column::new("signed", "signed"),
        ]);
        table.push(vec![
            Cell::number(0.1, Format::Full),
            Cell::number(third, Format::Fixed(2)),
            Cell::number(third, Format::Signed(4)),
        ]);
        assert!(table.markdown().ends_with("| 0.1 | 0.33 | +0.3333 |\n"));
        assert!(table.csv().ends_with(&format!("0.1,{third},{third}\n")));
    }

    #[test]
    fn stacking_leads_each_row_with_its_part() {
        let part = |v: f64| {
            let mut t = Table::new(vec![Column::new("v", "v")]);
            t.push(vec![Cell::number(v, Format::Full)]);
            t
        };
        let all = Table::stack(
            Column::csv("scenario"),
            [(Cell::text("a"), part(1.0)), (Cell::text("b"), part(2.5))],
        );
        assert_eq!(all.csv(), "scenario,v\na,1\nb,2.5\n");
        assert_eq!(
            all.markdown().lines().count(),
            4,
            "the lead column is CSV-only"
        );
    }
}

//! A page of the report as blocks, rendered to Markdown (`report.md`, `tables/*.md`) and to a
//! standalone HTML document (`index.html`): one content, two formats.

use std::fmt::Write as _;

use pulldown_cmark::{html::push_html, Parser};

use crate::table::{html_escape, md_escape, Table};

/// One block of a page.
#[derive(Clone, Debug)]
pub enum Block {
    /// A heading of level 1–6, plain text; in HTML its id is GitHub's anchor for it, so the
    /// same `#links` work in both formats.
    Heading(u8, String),
    /// CommonMark: paragraphs, lists, `**bold**`, `` `code` ``, links.
    Prose(String),
    Table(Table),
    /// An image file relative to the page, with its caption.
    Figure {
        file: String,
        caption: String,
    },
}

/// The blocks as Markdown.
pub fn markdown(blocks: &[Block]) -> String {
    let mut out = String::new();
    for block in blocks {
        match block {
            Block::Heading(level, text) => {
                let hashes = "#".repeat(usize::from(*level));
                let _ = write!(out, "{hashes} {}\n\n", md_escape(text));
            }
            Block::Prose(text) => {
                let _ = write!(out, "{}\n\n", text.trim_end());
            }
            Block::Table(table) => {
                out.push_str(&table.markdown());
                out.push('\n');
            }
            Block::Figure { file, caption } => {
                let caption = md_escape(caption).replace('[', "\\[").replace(']', "\\]");
                let _ = write!(out, "![{caption}]({})\n\n*{caption}*\n\n", href(file));
            }
        }
    }
    // One line end at the end of the file, not a blank line.
    out.truncate(out.trim_end().len());
    out.push('\n');
    out
}

/// Styles of `index.html`: the tables' row classes and right-aligned numbers.
const STYLE: &str = "\
body{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;color:#222}
table{border-collapse:collapse;margin:1em 0;font-size:14px}
th,td{border:1px solid #ccc;padding:3px 8px;text-align:left}
th.num,td.num{text-align:right}
tr.paper td{color:#555}tr.diff td{color:#777;font-size:12px}
tr.ours{border-top:2px solid #888}
figure{margin:1.5em 0}img{max-width:100%;border:1px solid #eee}
figcaption{font-style:italic;color:#444}
";

/// The blocks as a standalone HTML document titled `title`.
pub fn html(title: &str, blocks: &[Block]) -> String {
    let mut out = format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <title>{}</title>\n<style>\n{STYLE}</style>\n</head>\n<body>\n",
        html_escape(title)
    );
    for block in blocks {
        match block {
            Block::Heading(level, text) => {
                let _ = writeln!(
                    out,
                    "<h{level} id=\"{}\">{}</h{level}>",
                    html_escape(&anchor(text)),
                    html_escape(text)
                );
            }
            Block::Prose(text) => push_html(&mut out, Parser::new(text)),
            Block::Table(table) => out.push_str(&table.html()),
            Block::Figure { file, caption } => {
                // Safe in a quoted attribute: escape_href also encodes `&`, `'` and `"`.
                let href = href(file);
                let caption = html_escape(caption);
                let _ = writeln!(
                    out,
                    "<figure><a href=\"{href}\"><img src=\"{href}\" alt=\"{caption}\"></a>\
                     <figcaption>{caption}</figcaption></figure>"
                );
            }
        }
    }
    out.push_str("</body>\n</html>\n");
    out
}

/// A file path as a link target: spaces and non-ASCII percent-encoded.
fn href(file: &str) -> String {
    let mut out = String::new();
    pulldown_cmark_escape::escape_href(&mut out, file).expect("writing to a String cannot fail");
    out
}

/// GitHub's anchor of a heading: lower case, spaces to `-`, other punctuation dropped.
fn anchor(text: &str) -> String {
    text.chars()
        .filter_map(|c| match c {
            ' ' => Some('-'),
            '-' | '_' => Some(c),
            c if c.is_alphanumeric() => Some(c),
            _ => None,
        })
        .flat_map(char::to_lowercase)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::table::{Cell, Column};

    fn page() -> Vec<Block> {
        let mut table = Table::new(vec![Column::new("a", "a")]);
        table.push(vec![Cell::text("1 < 2")]);
        vec![
            Block::Heading(2, "Why the numbers differ (from the paper)".to_owned()),
            Block::Prose("- **no**: see `a < b` and [files](#files)\n- two".to_owned()),
            Block::Table(table),
            Block::Figure {
                file: "figures/a b.svg".to_owned(),
                caption: "x \"quoted\" & <b> [1]".to_owned(),
            },
        ]
    }

    #[test]
    fn markdown_is_the_blocks_in_order() {
        assert_eq!(
            markdown(&page()),
            "## Why the numbers differ (from the paper)\n\n\
             - **no**: see `a < b` and [files](#files)\n- two\n\n\
             | a |\n|---|\n| 1 \\< 2 |\n\n\
             ![x \"quoted\" & \\<b> \\[1\\]](figures/a%20b.svg)\n\n\
             *x \"quoted\" & \\<b> \\[1\\]*\n"
        );
    }

    #[test]
    fn html_renders_prose_with_pulldown_cmark_and_escapes_the_rest() {
        let html = html("t & u", &page());
        assert!(html.contains("<title>t &amp; u</title>"), "{html}");
        assert!(
            html.contains(
                "<h2 id=\"why-the-numbers-differ-from-the-paper\">\
                 Why the numbers differ (from the paper)</h2>"
            ),
            "{html}"
        );
        assert!(
            html.contains(
                "<li><strong>no</strong>: see <code>a &lt; b</code> and \
                 <a href=\"#files\">files</a></li>"
            ),
            "{html}"
        );
        assert!(html.contains("<td>1 &lt; 2</td>"), "{html}");
        assert!(
            html.contains(
                "<img src=\"figures/a%20b.svg\" alt=\"x &quot;quoted&quot; &amp; &lt;b&gt; [1]\">"
            ),
            "{html}"
        );
        assert!(html.ends_with("</body>\n</html>\n"));
    }

    #[test]
    fn anchors_follow_github() {
        assert_eq!(anchor("Global methods"), "global-methods");
        assert_eq!(
            anchor("Why the numbers differ from the paper"),
            "why-the-numbers-differ-from-the-paper"
        );
        assert_eq!(
            anchor("Table 1: circle (τ1m = 2 N·m)"),
            "table-1-circle-τ1m--2-nm"
        );
    }
}

//! A tabulated reference: a table file the tuner reads and gives to the FMU as the text of its
//! String parameter `reference.table`, with `reference.source = table` (docs/MODEL.md §2).
//!
//! A config names it as `[reference] table = "FILE"` (relative to the config), the command line
//! as `--reference FILE`, where FILE is a table, or a `.toml` snippet (as `wmr-tuner reference`
//! writes one beside its table) naming the table and the start pose `xd0`, `yd0`, `thetad0`.
//! The FMU checks the rows when it initialises; the tuner only reads the last sample's time,
//! the stop time of a config that sets none. The Python driver's twin is
//! python/src/wmr_fmu/reference.py, with the same messages.

use std::path::{Path, PathBuf};

use thiserror::Error;

use crate::fmu::io_text;

/// The FMU's String parameter that holds the table's text.
pub const TABLE_VARIABLE: &str = "reference.table";
/// The FMU's Enumeration that picks where the reference velocities come from.
pub const SOURCE_VARIABLE: &str = "reference.source";
/// The `table` item of `reference.source`.
pub const SOURCE_TABLE: i64 = 3;
/// The start pose's parameters, as a snippet names them without the `reference.` prefix.
pub const POSE: [&str; 3] = ["xd0", "yd0", "thetad0"];

/// A table file, read.
#[derive(Clone, Debug, PartialEq)]
pub struct Table {
    /// Where it was read from (as resolved: a config's relative path joined to its folder).
    pub path: PathBuf,
    /// Its text, as the FMU takes it.
    pub text: String,
}

/// A table or snippet that cannot be used; each names the file.
#[derive(Debug, Error)]
pub enum ReferenceError {
    #[error("cannot read table {}: {why}", .path.display())]
    Read { path: PathBuf, why: String },
    #[error("table {} is not UTF-8 text", .path.display())]
    NotUtf8 { path: PathBuf },
    #[error("table {} contains a NUL character, which a String parameter cannot hold", .path.display())]
    Nul { path: PathBuf },
    #[error("cannot read reference snippet {}: {why}", .path.display())]
    ReadSnippet { path: PathBuf, why: String },
    #[error("reference snippet {}: {why}", .path.display())]
    Snippet { path: PathBuf, why: String },
}

impl Table {
    /// Reads the table file at `path`.
    pub fn read(path: &Path) -> Result<Self, ReferenceError> {
        let bytes = std::fs::read(path).map_err(|e| ReferenceError::Read {
            path: path.to_path_buf(),
            why: io_text(&e),
        })?;
        let text = String::from_utf8(bytes).map_err(|_| ReferenceError::NotUtf8 {
            path: path.to_path_buf(),
        })?;
        if text.contains('\0') {
            return Err(ReferenceError::Nul {
                path: path.to_path_buf(),
            });
        }
        Ok(Self {
            path: path.to_path_buf(),
            text,
        })
    }

    /// The time of the last sample, if a row has one; the FMU says what is wrong otherwise.
    pub fn last_time(&self) -> Option<f64> {
        last_time(&self.text)
    }
}

/// The first number of the last row that starts with one: rows are lines, `#` starts a
/// comment, numbers are separated by spaces, commas or tabs (the FMU's own reading).
pub fn last_time(text: &str) -> Option<f64> {
    // From the end: the last row with a time is the first found.
    text.lines().rev().find_map(|line| {
        let data = line.split('#').next().unwrap_or("");
        let first = data
            .split([' ', ',', '\t', '\r'])
            .find(|field| !field.is_empty())?;
        first.parse::<f64>().ok().filter(|t| t.is_finite())
    })
}

/// What `--reference PATH` gives: the table, and the start pose a snippet sets.
#[derive(Clone, Debug, PartialEq)]
pub struct Reference {
    pub table: Table,
    /// `(reference.xd0, value)`, ... as the snippet sets them (a bare table sets none).
    pub pose: Vec<(String, f64)>,
}

impl Reference {
    /// A table file, or a `.toml` snippet `[reference] table = "FILE"` (relative to the
    /// snippet), `xd0`, `yd0`, `thetad0`.
    pub fn read(path: &Path) -> Result<Self, ReferenceError> {
        if path.extension().is_some_and(|e| e == "toml") {
            Self::snippet(path)
        } else {
            Ok(Self {
                table: Table::read(path)?,
                pose: Vec::new(),
            })
        }
    }

    fn snippet(path: &Path) -> Result<Self, ReferenceError> {
        let bad = |why: String| ReferenceError::Snippet {
            path: path.to_path_buf(),
            why,
        };
        let text = std::fs::read_to_string(path).map_err(|e| ReferenceError::ReadSnippet {
            path: path.to_path_buf(),
            why: io_text(&e),
        })?;
        let document: toml::Table = toml::from_str(&text)
            .map_err(|e: toml::de::Error| bad(format!("not valid TOML: {}", e.message())))?;
        let mut table_file = None;
        let mut pose = Vec::new();
        for (key, value) in &document {
            let toml::Value::Table(entries) = value else {
                return Err(bad(format!(
                    "unknown key `{key}`: a snippet has only a [reference] table"
                )));
            };
            if key != "reference" {
                return Err(bad(format!(
                    "unknown table [{key}]: a snippet has only a [reference] table"
                )));
            }
            for (field, value) in entries {
                match (field.as_str(), value) {
                    ("table", toml::Value::String(file)) => table_file = Some(file.clone()),
                    ("table", other) => {
                        return Err(bad(format!(
                            "reference.table = {other} must be a file name (a string)"
                        )))
                    }
                    (name, value) if POSE.contains(&name) => {
                        let number = match value {
                            toml::Value::Float(x) => *x,
                            toml::Value::Integer(i) => *i as f64,
                            other => {
                                return Err(bad(format!(
                                    "reference.{name} = {other} must be a number"
                                )))
                            }
                        };
                        pose.push((format!("reference.{name}"), number));
                        // In the order of POSE, whatever the file's.
                        pose.sort_by_key(|(n, _)| POSE.iter().position(|p| n.ends_with(p)));
                    }
                    (name, _) => {
                        return Err(bad(format!(
                            "unknown field `reference.{name}`: expected table, xd0, yd0, thetad0"
                        )))
                    }
                }
            }
        }
        let file = table_file.ok_or_else(|| bad("no [reference] table = \"FILE\"".to_owned()))?;
        let table = Table::read(&beside(path, &file))?;
        Ok(Self { table, pose })
    }
}

/// `file` relative to the folder of `origin` (a config or a snippet); an absolute `file` as is.
pub fn beside(origin: &Path, file: &str) -> PathBuf {
    match origin.parent() {
        Some(dir) => dir.join(file),
        None => PathBuf::from(file),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_last_time_skips_headers_comments_and_blank_lines() {
        let text = "t,vd,wd\n# ramp\n0, 0.2, 0.1\n\n1.5\t0.2\t0.1  # mid\n3 0.2 0.1\n# end\n\n";
        assert_eq!(last_time(text), Some(3.0));
        assert_eq!(last_time("t vd wd\n"), None);
        assert_eq!(last_time("0 1 2\r\n2.5,1,2\r\n"), Some(2.5));
    }

    #[test]
    fn a_snippet_names_its_table_beside_it_and_the_pose() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("p.csv"), "0 0.2 0\n4 0.2 0\n").unwrap();
        let snippet = dir.path().join("p.toml");
        std::fs::write(
            &snippet,
            "[reference]\ntable = \"p.csv\"\nxd0 = 1\nyd0 = -0.5\nthetad0 = 0.25\n",
        )
        .unwrap();
        let reference = Reference::read(&snippet).unwrap();
        assert_eq!(reference.table.path, dir.path().join("p.csv"));
        assert_eq!(reference.table.last_time(), Some(4.0));
        assert_eq!(
            reference.pose,
            vec![
                ("reference.xd0".to_owned(), 1.0),
                ("reference.yd0".to_owned(), -0.5),
                ("reference.thetad0".to_owned(), 0.25)
            ]
        );
        std::fs::write(&snippet, "[reference]\ntable = \"p.csv\"\nvd0 = 1\n").unwrap();
        let error = Reference::read(&snippet).unwrap_err().to_string();
        assert!(error.contains("unknown field `reference.vd0`"), "{error}");
        let missing = Reference::read(&dir.path().join("q.csv"))
            .unwrap_err()
            .to_string();
        assert!(
            missing.ends_with("q.csv: No such file or directory"),
            "{missing}"
        );
    }
}

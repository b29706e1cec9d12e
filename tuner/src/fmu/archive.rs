//! Checks an FMU file before the `fmi` crate extracts or parses it, so that a bad one is one
//! line naming what is wrong (the crate's own errors repeat themselves or say little).
//!
//! The archive is opened, every entry's name is checked (no absolute path, nothing leaving the
//! folder through `..`), every entry is read (a damaged one fails its CRC now, not halfway
//! through an extraction) and modelDescription.xml is read for well-formedness, refusing a
//! document type declaration before any entity in it could be expanded. The messages are the
//! Python driver's (python/src/wmr_fmu/archive.py), word for word.

use std::fs::File;
use std::io::{Read, Seek};
use std::path::Path;

use quick_xml::events::Event;
use quick_xml::Reader;

/// The description every FMU has at the root of its archive.
pub const DESCRIPTION: &str = "modelDescription.xml";

/// A local file header: a zip archive whose end (its central directory) is missing or broken.
const ZIP_MAGIC: &[u8; 4] = b"PK\x03\x04";

/// What is wrong with the FMU file at `path` as an archive, if anything (without the path).
pub fn problem(path: &Path) -> Option<String> {
    let mut file = match File::open(path) {
        Ok(file) => file,
        Err(e) => return Some(format!("cannot read it: {}", io_text(&e))),
    };
    let mut head = [0u8; 4];
    let is_zip_start = file.read_exact(&mut head).is_ok() && &head == ZIP_MAGIC;
    if let Err(e) = file.rewind() {
        return Some(format!("cannot read it: {}", io_text(&e)));
    }
    let Ok(mut archive) = zip::ZipArchive::new(file) else {
        return Some(if is_zip_start {
            "its zip archive is truncated or damaged".to_owned()
        } else {
            "it is not a zip archive (an FMU is one)".to_owned()
        });
    };
    let names: Vec<String> = (0..archive.len())
        .filter_map(|i| archive.name_for_index(i).map(str::to_owned))
        .collect();
    if let Some(why) = names.iter().find_map(|name| entry_problem(name)) {
        return Some(why);
    }
    if !names.iter().any(|n| n == DESCRIPTION) {
        return Some(format!("there is no {DESCRIPTION} in its archive"));
    }
    let mut description = Vec::new();
    for (index, name) in names.iter().enumerate() {
        let read = archive.by_index(index).and_then(|mut entry| {
            if name == DESCRIPTION {
                entry.read_to_end(&mut description)?;
            } else {
                std::io::copy(&mut entry, &mut std::io::sink())?;
            }
            Ok(())
        });
        if read.is_err() {
            return Some(format!(
                "its zip archive is truncated or damaged (entry \"{name}\")"
            ));
        }
    }
    description_problem(&description)
}

/// What is wrong with an archive entry's name, if anything.
pub fn entry_problem(name: &str) -> Option<String> {
    let drive =
        name.len() >= 2 && name.as_bytes()[0].is_ascii_alphabetic() && name.as_bytes()[1] == b':';
    if name.starts_with(['/', '\\']) || drive {
        return Some(format!(
            "archive entry \"{name}\" has an absolute path: refused"
        ));
    }
    if name.split(['/', '\\']).any(|part| part == "..") {
        return Some(format!(
            "archive entry \"{name}\" leaves the archive (\"..\"): refused"
        ));
    }
    None
}

/// What is wrong with the description's bytes, if anything: not UTF-8, a document type
/// declaration, or not well-formed XML.
pub fn description_problem(bytes: &[u8]) -> Option<String> {
    let Ok(text) = std::str::from_utf8(bytes) else {
        return Some(format!("{DESCRIPTION} is not UTF-8 text"));
    };
    let malformed = |why: String, at: u64| {
        let (line, column) = line_and_column(text, at);
        Some(format!(
            "{DESCRIPTION} is not well-formed XML: {why}: line {line}, column {column}"
        ))
    };
    let mut reader = Reader::from_str(text);
    let mut open: Vec<String> = Vec::new();
    let mut root_done = false;
    loop {
        let event = match reader.read_event() {
            Ok(event) => event,
            Err(e) => return malformed(e.to_string(), reader.error_position()),
        };
        let at = reader.buffer_position();
        match event {
            Event::DocType(_) => {
                return Some(format!(
                    "{DESCRIPTION} has a document type declaration (<!DOCTYPE>, which can \
                     declare entities): refused, entities are never expanded"
                ))
            }
            Event::Start(_) | Event::Empty(_) if root_done => {
                return malformed("junk after document element".to_owned(), at)
            }
            Event::Start(element) => {
                open.push(String::from_utf8_lossy(element.name().as_ref()).into_owned())
            }
            Event::Empty(_) if open.is_empty() => root_done = true,
            Event::End(_) => {
                open.pop();
                root_done = open.is_empty();
            }
            Event::Text(t) if open.is_empty() && !t.iter().all(u8::is_ascii_whitespace) => {
                return malformed("text outside the document element".to_owned(), at)
            }
            Event::Eof => {
                return match open.last() {
                    Some(tag) => malformed(format!("the document ends inside <{tag}>"), at),
                    None if !root_done => malformed("no element found".to_owned(), at),
                    None => None,
                }
            }
            _ => {}
        }
    }
}

/// 1-based line and 0-based column (in characters) of the byte offset `at`, as expat counts.
fn line_and_column(text: &str, at: u64) -> (usize, usize) {
    let at = (at as usize).min(text.len());
    let before = text.get(..at).unwrap_or(text);
    let line = before.matches('\n').count() + 1;
    let column = before
        .rsplit_once('\n')
        .map_or(before, |(_, last)| last)
        .chars()
        .count();
    (line, column)
}

/// An I/O error without Rust's ` (os error N)` suffix, as Python's `strerror`.
pub(crate) fn io_text(error: &std::io::Error) -> String {
    let text = error.to_string();
    match text.split_once(" (os error") {
        Some((message, _)) => message.to_owned(),
        None => text,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn entry_names_that_leave_the_folder_are_named() {
        assert!(entry_problem("binaries/linux64/M.so").is_none());
        assert!(entry_problem("/etc/passwd")
            .unwrap()
            .contains("absolute path"));
        assert!(entry_problem("C:/x").unwrap().contains("absolute path"));
        assert!(entry_problem("a/../../x").unwrap().contains("(\"..\")"));
        assert!(entry_problem("a..b/c").is_none());
    }

    #[test]
    fn descriptions_are_checked_for_form_and_entities() {
        assert!(description_problem(b"<?xml version=\"1.0\"?>\n<a><b/></a>\n").is_none());
        let entity = description_problem(b"<!DOCTYPE a [<!ENTITY e \"x\">]><a>&e;</a>").unwrap();
        assert!(
            entity.contains("refused, entities are never expanded"),
            "{entity}"
        );
        let unclosed = description_problem(b"<a>\n<b>").unwrap();
        assert!(unclosed.contains("ends inside <b>"), "{unclosed}");
        assert!(description_problem(b"<a/><b/>").unwrap().contains("junk"));
        assert!(description_problem(b"").unwrap().contains("no element"));
        assert!(description_problem(b"<a>\xff</a>")
            .unwrap()
            .contains("UTF-8"));
        let mismatched = description_problem(b"<a>\n  <b></a>").unwrap();
        assert!(mismatched.contains("line 2"), "{mismatched}");
    }
}

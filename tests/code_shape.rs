//! The shape `plan/pmp` keeps (issue 37): no file over 600 lines, no
//! function over 80, no comment that justifies code by a seeded case.
//!
//! Functions are measured from the line of their `fn` to the line of their
//! closing brace, on the source with comments, strings and character
//! literals blanked (a brace in any of them does not count). Hand-written
//! rather than with `syn`: the crate does not otherwise need a Rust parser,
//! and braces are all the measure asks.

use std::path::{Path, PathBuf};

const MAX_FILE_LINES: usize = 600;
const MAX_FN_LINES: usize = 80;

fn pmp_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src/plan/pmp")
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .expect("src/plan/pmp is readable")
        .map(|e| e.expect("a directory entry").path())
        .collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|e| e == "rs") {
            out.push(p);
        }
    }
}

/// `src` with every comment, string and character literal replaced by
/// spaces (newlines kept, so lines stay where they were).
fn blank(src: &str) -> String {
    let b: Vec<char> = src.chars().collect();
    let mut out = String::with_capacity(src.len());
    let mut i = 0;
    let keep = |c: char| if c == '\n' { '\n' } else { ' ' };
    while i < b.len() {
        let c = b[i];
        let next = b.get(i + 1).copied();
        if c == '/' && next == Some('/') {
            while i < b.len() && b[i] != '\n' {
                out.push(' ');
                i += 1;
            }
        } else if c == '/' && next == Some('*') {
            let mut depth = 0;
            while i < b.len() {
                if b[i] == '/' && b.get(i + 1) == Some(&'*') {
                    depth += 1;
                    out.push_str("  ");
                    i += 2;
                } else if b[i] == '*' && b.get(i + 1) == Some(&'/') {
                    depth -= 1;
                    out.push_str("  ");
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    out.push(keep(b[i]));
                    i += 1;
                }
            }
        } else if c == 'r'
            && (next == Some('"') || next == Some('#'))
            && !b.get(i.wrapping_sub(1)).is_some_and(|p| p.is_alphanumeric() || *p == '_')
        {
            // A raw string: r"..." or r#"..."#.
            let mut j = i + 1;
            let mut hashes = 0;
            while b.get(j) == Some(&'#') {
                hashes += 1;
                j += 1;
            }
            if b.get(j) != Some(&'"') {
                out.push(c);
                i += 1;
                continue;
            }
            let close: String = std::iter::once('"').chain(std::iter::repeat_n('#', hashes)).collect();
            let rest: String = b[j + 1..].iter().collect();
            let end = rest.find(&close).map_or(b.len(), |k| j + 1 + rest[..k].chars().count() + close.len());
            for &ch in &b[i..end] {
                out.push(keep(ch));
            }
            i = end;
        } else if c == '"' {
            out.push(' ');
            i += 1;
            while i < b.len() && b[i] != '"' {
                if b[i] == '\\' {
                    out.push(' ');
                    i += 1;
                }
                if i < b.len() {
                    out.push(keep(b[i]));
                    i += 1;
                }
            }
            out.push(' ');
            i += 1;
        } else if c == '\'' {
            // A character literal ('x', '\n', '\u{..}'), not a lifetime.
            let close = if next == Some('\\') {
                (i + 2..b.len().min(i + 12)).find(|&k| b[k] == '\'')
            } else {
                (b.get(i + 2) == Some(&'\'')).then_some(i + 2)
            };
            match close {
                Some(k) => {
                    (i..=k).for_each(|_| out.push(' '));
                    i = k + 1;
                }
                None => {
                    out.push(c);
                    i += 1;
                }
            }
        } else {
            out.push(c);
            i += 1;
        }
    }
    out
}

/// Each function of `src` (blanked) as (name, first line, lines).
fn functions(src: &str) -> Vec<(String, usize, usize)> {
    let lines: Vec<&str> = src.lines().collect();
    let mut out = Vec::new();
    for (i, line) in lines.iter().enumerate() {
        let words: Vec<&str> =
            line.split(|c: char| !(c.is_alphanumeric() || c == '_')).filter(|w| !w.is_empty()).collect();
        let Some(at) = words.iter().position(|w| *w == "fn") else { continue };
        let Some(name) = words.get(at + 1) else { continue };
        // From the `fn`, the first `{` opens the body; a `;` first: none.
        let mut depth = 0usize;
        let mut opened = false;
        'scan: for (j, l) in lines.iter().enumerate().skip(i) {
            let from = if j == i { line.find("fn").unwrap_or(0) } else { 0 };
            for ch in l[from..].chars() {
                match ch {
                    ';' if !opened => break 'scan,
                    '{' => {
                        depth += 1;
                        opened = true;
                    }
                    '}' if opened => {
                        depth -= 1;
                        if depth == 0 {
                            out.push((name.to_string(), i + 1, j - i + 1));
                            break 'scan;
                        }
                    }
                    _ => {}
                }
            }
        }
    }
    out
}

#[test]
fn no_pmp_file_is_over_600_lines() {
    let mut files = Vec::new();
    rust_files(&pmp_dir(), &mut files);
    assert!(files.len() > 10, "src/plan/pmp's files found: {files:?}");
    let long: Vec<String> = files
        .iter()
        .filter_map(|f| {
            let n = std::fs::read_to_string(f).expect("a source file").lines().count();
            (n > MAX_FILE_LINES).then(|| format!("{}: {n} lines", f.display()))
        })
        .collect();
    assert!(long.is_empty(), "files over {MAX_FILE_LINES} lines:\n{}", long.join("\n"));
}

#[test]
fn no_pmp_function_is_over_80_lines() {
    let mut files = Vec::new();
    rust_files(&pmp_dir(), &mut files);
    let mut long = Vec::new();
    let mut measured = 0;
    for f in &files {
        let src = blank(&std::fs::read_to_string(f).expect("a source file"));
        for (name, line, n) in functions(&src) {
            measured += 1;
            if n > MAX_FN_LINES {
                long.push(format!("{}:{line} {name}: {n} lines", f.display()));
            }
        }
    }
    assert!(measured > 200, "functions measured: {measured}");
    assert!(long.is_empty(), "functions over {MAX_FN_LINES} lines:\n{}", long.join("\n"));
}

/// The measure itself: a function's braces counted past comments,
/// strings and character literals, a declaration without a body skipped.
#[test]
fn the_measure_counts_a_function_from_fn_to_its_brace() {
    let src = "fn a() {\n    let s = \"}\"; // }\n    let c = '}';\n    /* } */\n}\ntrait T {\n    fn b(&self);\n}\nfn c<'a>(x: &'a str) -> &'a str {\n    let r = r#\"}\"#;\n    x\n}\n";
    let f = functions(&blank(src));
    assert_eq!(f, vec![("a".to_string(), 1, 5), ("c".to_string(), 9, 4)]);
}

/// Comments say what a heuristic does, not which seeded case or session
/// it was added for.
#[test]
fn no_pmp_comment_cites_a_seeded_case() {
    let mut files = Vec::new();
    rust_files(&pmp_dir(), &mut files);
    let cites = |c: &str| {
        let lower = c.to_lowercase();
        ["session", "seeded case", "held-out", "fails before", "used to"].iter().any(|w| lower.contains(w))
            || lower.split(|ch: char| !ch.is_ascii_alphanumeric()).any(|w| w == "case" || w == "family")
                && lower.chars().filter(char::is_ascii_digit).count() >= 4
    };
    let mut found = Vec::new();
    for f in &files {
        for (i, line) in std::fs::read_to_string(f).expect("a source file").lines().enumerate() {
            if let Some(at) = line.find("//")
                && cites(&line[at..])
            {
                found.push(format!("{}:{}: {}", f.display(), i + 1, line.trim()));
            }
        }
    }
    assert!(found.is_empty(), "comments citing cases:\n{}", found.join("\n"));
}

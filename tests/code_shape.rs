//! The shape `plan/pmp` keeps (issue 37): no file over 600 lines, no
//! function over 80, no comment that justifies code by a seeded case, and
//! phases that call forward only (no cycle among its modules).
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

/// A source file's module path under `src/plan/pmp`: `stages.rs` is
/// `["stages"]`, `shooting/mod.rs` `["shooting"]`, `shooting/eval.rs`
/// `["shooting", "eval"]`.
fn module_path(file: &Path) -> Vec<String> {
    let rel = file.strip_prefix(pmp_dir()).expect("a file under src/plan/pmp");
    let mut parts: Vec<String> = rel.iter().map(|p| p.to_string_lossy().into_owned()).collect();
    if let Some(last) = parts.pop() {
        let stem = last.trim_end_matches(".rs");
        if stem != "mod" {
            parts.push(stem.to_string());
        }
    }
    parts
}

/// `src` (blanked) without its `#[cfg(test)]` items: a test module's
/// `use super::*` is not a call of the code under test.
fn without_tests(src: &str) -> String {
    let mut out = src.to_string();
    while let Some(at) = out.find("#[cfg(test)]") {
        let Some(open) = out[at..].find('{').map(|k| at + k) else { break };
        let mut depth = 0;
        let mut end = out.len();
        for (k, ch) in out[open..].char_indices() {
            match ch {
                '{' => depth += 1,
                '}' => {
                    depth -= 1;
                    if depth == 0 {
                        end = open + k + 1;
                        break;
                    }
                }
                _ => {}
            }
        }
        out.replace_range(at..end, "");
    }
    out
}

fn ident_at(s: &str) -> &str {
    let n = s.find(|c: char| !(c.is_alphanumeric() || c == '_')).unwrap_or(s.len());
    &s[..n]
}

/// The sibling and cousin modules `src` (of the module at `path`) names
/// through `super::` (`super::touch::x`, `super::super::numeric::{..}`,
/// `super::{shooting, touch}`) or `crate::plan::pmp::`. A name that is
/// not a module (an item of the parent) is no edge.
fn modules_named(src: &str, path: &[String], modules: &[Vec<String>]) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    let mut push = |base: &[String], name: &str| {
        let mut m = base.to_vec();
        m.push(name.to_string());
        if modules.contains(&m) && m != path && !out.contains(&m) {
            out.push(m);
        }
    };
    let mut rest = src;
    while let Some(at) = rest.find("super::") {
        let before = rest[..at].chars().last();
        rest = &rest[at..];
        if before.is_some_and(|c| c.is_alphanumeric() || c == '_' || c == ':') {
            rest = &rest["super::".len()..];
            continue;
        }
        let mut ups = 0;
        while let Some(r) = rest.strip_prefix("super::") {
            ups += 1;
            rest = r;
        }
        let base = &path[..path.len().saturating_sub(ups)];
        if let Some(group) = rest.strip_prefix('{') {
            let end = group.find('}').unwrap_or(group.len());
            for item in group[..end].split(',') {
                push(base, ident_at(item.trim()));
            }
        } else {
            push(base, ident_at(rest));
        }
    }
    let mut rest = src;
    while let Some(at) = rest.find("crate::plan::pmp::") {
        rest = &rest[at + "crate::plan::pmp::".len()..];
        push(&[], ident_at(rest));
    }
    out
}

/// The methods each `impl Search` block of `src` defines.
fn search_methods(src: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut rest = src;
    while let Some(at) = rest.find("impl") {
        rest = &rest[at + 4..];
        let head_end = rest.find('{').unwrap_or(rest.len());
        let head = &rest[..head_end];
        let is_search = head.split(|c: char| !(c.is_alphanumeric() || c == '_')).any(|w| w == "Search")
            && !head.contains(" for ");
        if !is_search || head_end == rest.len() {
            continue;
        }
        let body = &rest[head_end..];
        let mut depth = 0;
        let mut end = body.len();
        for (k, ch) in body.char_indices() {
            match ch {
                '{' => depth += 1,
                '}' => {
                    depth -= 1;
                    if depth == 0 {
                        end = k;
                        break;
                    }
                }
                _ => {}
            }
        }
        for (name, _, _) in functions(&body[1..end]) {
            out.push(name);
        }
        rest = &body[end..];
    }
    out
}

/// A cycle in `edges` (node -> nodes it calls), if there is one.
fn cycle_of(edges: &[(usize, Vec<usize>)]) -> Option<Vec<usize>> {
    fn visit(
        u: usize,
        edges: &[(usize, Vec<usize>)],
        state: &mut [u8],
        stack: &mut Vec<usize>,
    ) -> Option<Vec<usize>> {
        state[u] = 1;
        stack.push(u);
        for &(from, ref to) in edges {
            if from != u {
                continue;
            }
            for &v in to {
                if state[v] == 1 {
                    let at = stack.iter().position(|&w| w == v).unwrap_or(0);
                    let mut c = stack[at..].to_vec();
                    c.push(v);
                    return Some(c);
                }
                if state[v] == 0
                    && let Some(c) = visit(v, edges, state, stack)
                {
                    return Some(c);
                }
            }
        }
        stack.pop();
        state[u] = 2;
        None
    }
    let n = edges
        .iter()
        .flat_map(|(f, t)| std::iter::once(*f).chain(t.iter().copied()))
        .max()
        .map_or(0, |m| m + 1);
    let mut state = vec![0u8; n];
    (0..n).find_map(|u| if state[u] == 0 { visit(u, edges, &mut state, &mut Vec::new()) } else { None })
}

/// The search's phases call forward only: no module of `plan/pmp` calls,
/// directly or through others, back into one that calls it. Edges are a
/// module's `super::`/`crate::plan::pmp::` paths to its siblings and
/// cousins, and its `self.method(..)` calls of `Search` methods that
/// another file's `impl Search` defines.
#[test]
fn the_pmp_phases_call_forward_only() {
    let mut files = Vec::new();
    rust_files(&pmp_dir(), &mut files);
    files.retain(|f| f.file_name().is_some_and(|n| n != "tests.rs"));
    let modules: Vec<Vec<String>> = files.iter().map(|f| module_path(f)).collect();
    let sources: Vec<String> = files
        .iter()
        .map(|f| without_tests(&blank(&std::fs::read_to_string(f).expect("a source file"))))
        .collect();
    let methods: Vec<Vec<String>> = sources.iter().map(|s| search_methods(s)).collect();
    assert!(methods.iter().filter(|m| !m.is_empty()).count() >= 5, "impl Search blocks found: {methods:?}");
    let mut edges = Vec::new();
    for (i, src) in sources.iter().enumerate() {
        let mut to: Vec<usize> = modules_named(src, &modules[i], &modules)
            .iter()
            .filter_map(|m| modules.iter().position(|n| n == m))
            .collect();
        let mut rest = src.as_str();
        while let Some(at) = rest.find("self.") {
            rest = &rest[at + 5..];
            let name = ident_at(rest);
            if !rest[name.len()..].starts_with('(') || methods[i].iter().any(|m| m == name) {
                continue;
            }
            for (j, m) in methods.iter().enumerate() {
                if j != i && m.iter().any(|x| x == name) && !to.contains(&j) {
                    to.push(j);
                }
            }
        }
        edges.push((i, to));
    }
    assert!(edges.iter().map(|(_, t)| t.len()).sum::<usize>() > 20, "edges found: {edges:?}");
    if let Some(c) = cycle_of(&edges) {
        let names: Vec<String> = c.iter().map(|&k| modules[k].join("::")).collect();
        panic!("a phase calls back into its caller: {}", names.join(" -> "));
    }
}

/// The cycle check itself, on a graph with and without a call back.
#[test]
fn the_cycle_check_finds_a_call_back() {
    let forward = [(0, vec![1, 2]), (1, vec![2]), (2, vec![])];
    assert_eq!(cycle_of(&forward), None);
    let back = [(0, vec![1]), (1, vec![2]), (2, vec![0])];
    assert_eq!(cycle_of(&back), Some(vec![0, 1, 2, 0]));
    let path = vec!["shooting".to_string(), "eval".to_string()];
    let modules = vec![
        vec!["shooting".to_string()],
        path.clone(),
        vec!["touch".to_string()],
        vec!["shooting".to_string(), "kkt".to_string()],
    ];
    let src = "use super::super::touch::x; use super::{kkt, Thing}; fn f() { super::eval::g(); }";
    assert_eq!(modules_named(src, &path, &modules), vec![modules[2].clone(), modules[3].clone()]);
}

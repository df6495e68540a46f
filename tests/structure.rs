//! The library's shape (issue 39): no import cycle between the files of `src/`, and no
//! function over 100 lines, each exception listed here with its reason.
//!
//! Both are read from the source text. An import is any path `crate::a::b::...`,
//! `super::...` or `self::...` in a file's code (a `use`, or a path written out in the code),
//! outside its `#[cfg(test)] mod tests`; it is an arrow to the deepest file module the path
//! names (`crate::engine::wall::mesh::Mesh` is `src/engine/wall/mesh.rs`). A function is counted from its
//! `fn` line to its closing brace, blank and comment lines included.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// Functions allowed over [`MAX_FUNCTION_LINES`], `(file, function, why)`.
const LONG_FUNCTIONS: &[(&str, &str, &str)] = &[];

/// Import cycles allowed, each as its files in order, with why.
const CYCLES: &[(&[&str], &str)] = &[];

/// The longest a library function may be.
const MAX_FUNCTION_LINES: usize = 100;

/// Every `.rs` file under `dir`, with its module path (`["wall", "mesh"]`).
fn modules(dir: &Path) -> BTreeMap<Vec<String>, PathBuf> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
                continue;
            }
            if p.extension().is_none_or(|x| x != "rs") {
                continue;
            }
            let rel = p.strip_prefix(dir).unwrap().with_extension("");
            let mut path: Vec<String> = rel.iter().map(|s| s.to_string_lossy().into()).collect();
            if path.last().is_some_and(|l| l == "mod" || l == "lib") {
                path.pop();
            }
            out.insert(path, p);
        }
    }
    out
}

/// A file's code without its test module, its comments and its string literals' contents.
fn code(text: &str) -> String {
    let text = match text.find("#[cfg(test)]\nmod tests") {
        Some(k) => &text[..k],
        None => text,
    };
    let mut out = String::with_capacity(text.len());
    for line in text.lines() {
        let line = match line.find("//") {
            Some(k) => &line[..k],
            None => line,
        };
        out.push_str(line);
        out.push('\n');
    }
    // Drop string literals (a message may name a path).
    let mut clean = String::with_capacity(out.len());
    let mut in_string = false;
    let mut prev = ' ';
    for c in out.chars() {
        if c == '"' && prev != '\\' && prev != '\'' {
            in_string = !in_string;
            clean.push('"');
        } else if !in_string {
            clean.push(c);
        }
        prev = if prev == '\\' && c == '\\' { ' ' } else { c };
    }
    clean
}

/// The paths a file's code names, each as its segments from the crate root, for a file of
/// module path `here`: `crate::a::b`, `super::c` (from `here`'s parent), `self::d`, with one
/// level of `{...}` groups expanded.
fn named_paths(code: &str, here: &[String]) -> Vec<Vec<String>> {
    let mut paths = Vec::new();
    let bytes: Vec<char> = code.chars().collect();
    let ident = |c: char| c.is_alphanumeric() || c == '_';
    let mut k = 0;
    while k < bytes.len() {
        let start_ok = k == 0 || !ident(bytes[k - 1]) && bytes[k - 1] != ':';
        let rest: String = bytes[k..bytes.len().min(k + 7)].iter().collect();
        let root = ["crate::", "super::", "self::"]
            .into_iter()
            .find(|r| start_ok && rest.starts_with(r));
        let Some(root) = root else {
            k += 1;
            continue;
        };
        // The module the path starts from (a `mod.rs` is its folder's module, so `super` is
        // the parent folder's, as for any other file of the folder's parent).
        let mut base: Vec<String> = match root {
            "crate::" => Vec::new(),
            "super::" => here[..here.len().saturating_sub(1)].to_vec(),
            _ => here.to_vec(),
        };
        k += root.len();
        // Further `super::`s.
        while bytes[k..].iter().take(7).collect::<String>() == "super::" {
            base.pop();
            k += 7;
        }
        let (prefix, groups, end) = read_path(&bytes, k);
        k = end;
        let mut full = base.clone();
        full.extend(prefix);
        if groups.is_empty() {
            paths.push(full.clone());
        }
        for g in groups {
            let mut p = full.clone();
            p.extend(g);
            paths.push(p);
        }
    }
    paths
}

/// The items of a `{...}` group, each as its segments (`self` and `*` dropped).
fn group_items(inner: &str) -> Vec<Vec<String>> {
    inner
        .split(',')
        .map(|item| {
            item.split("::")
                .map(|x| x.split_whitespace().next().unwrap_or("").to_string())
                .filter(|x| !x.is_empty() && x != "self" && x != "*")
                .collect::<Vec<String>>()
        })
        .collect()
}

/// Reads `a::b::{c, d::e}` from `k`: the segments before a group, the group's items' segments,
/// and where it ended.
fn read_path(s: &[char], mut k: usize) -> (Vec<String>, Vec<Vec<String>>, usize) {
    let ident = |c: char| c.is_alphanumeric() || c == '_';
    let mut segs = Vec::new();
    loop {
        // A group right after the root or a `::` (`super::{a, b}`).
        if k < s.len() && s[k] == '{' {
            let close = (k..s.len()).find(|&j| s[j] == '}').unwrap_or(s.len());
            let inner: String = s[k + 1..close].iter().collect();
            return (segs, group_items(&inner), close + 1);
        }
        let start = k;
        while k < s.len() && ident(s[k]) {
            k += 1;
        }
        if k > start {
            segs.push(s[start..k].iter().collect());
        }
        if s[k..].iter().take(2).collect::<String>() == "::" {
            k += 2;
            continue;
        }
        return (segs, Vec::new(), k);
    }
}

/// The deepest module of `modules` that `path` lies in.
fn file_of<'a>(
    path: &[String],
    modules: &'a BTreeMap<Vec<String>, PathBuf>,
) -> Option<&'a Vec<String>> {
    (0..=path.len())
        .rev()
        .find_map(|n| modules.get_key_value(&path[..n]).map(|(k, _)| k))
}

/// Every file's imports: module path -> the module paths it names (not itself).
fn imports(dir: &Path) -> BTreeMap<Vec<String>, BTreeSet<Vec<String>>> {
    let modules = modules(dir);
    let mut graph = BTreeMap::new();
    for (here, file) in &modules {
        let text = std::fs::read_to_string(file).unwrap();
        let mut targets = BTreeSet::new();
        for path in named_paths(&code(&text), here) {
            if let Some(m) = file_of(&path, &modules)
                && m != here
                && !m.is_empty()
            {
                targets.insert(m.clone());
            }
        }
        graph.insert(here.clone(), targets);
    }
    graph
}

/// The strongly connected components of more than one file (Tarjan's algorithm).
fn cycles(graph: &BTreeMap<Vec<String>, BTreeSet<Vec<String>>>) -> Vec<Vec<String>> {
    struct State<'g> {
        graph: &'g BTreeMap<Vec<String>, BTreeSet<Vec<String>>>,
        index: BTreeMap<&'g Vec<String>, usize>,
        low: BTreeMap<&'g Vec<String>, usize>,
        stack: Vec<&'g Vec<String>>,
        on: BTreeSet<&'g Vec<String>>,
        out: Vec<Vec<String>>,
    }
    fn visit<'g>(s: &mut State<'g>, v: &'g Vec<String>) {
        let n = s.index.len();
        s.index.insert(v, n);
        s.low.insert(v, n);
        s.stack.push(v);
        s.on.insert(v);
        for w in s.graph.get(v).into_iter().flatten() {
            if !s.graph.contains_key(w) {
                continue;
            }
            if !s.index.contains_key(w) {
                visit(s, w);
                let lw = s.low[w];
                let lv = s.low.get_mut(v).unwrap();
                *lv = (*lv).min(lw);
            } else if s.on.contains(w) {
                let iw = s.index[w];
                let lv = s.low.get_mut(v).unwrap();
                *lv = (*lv).min(iw);
            }
        }
        if s.low[v] == s.index[v] {
            let mut component = Vec::new();
            while let Some(w) = s.stack.pop() {
                s.on.remove(w);
                component.push(w.join("/"));
                if w == v {
                    break;
                }
            }
            if component.len() > 1 {
                component.sort();
                s.out.push(component);
            }
        }
    }
    let mut s = State {
        graph,
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        stack: Vec::new(),
        on: BTreeSet::new(),
        out: Vec::new(),
    };
    for v in graph.keys() {
        if !s.index.contains_key(v) {
            visit(&mut s, v);
        }
    }
    s.out.sort();
    s.out
}

#[test]
fn no_import_cycle_between_the_files_of_src() {
    let graph = imports(Path::new("src"));
    assert!(graph.len() > 50, "{} files read", graph.len());
    // The checker sees imports: the kernel's events name the particles' file.
    let path = |p: &str| p.split('/').map(String::from).collect::<Vec<String>>();
    let events = path("engine/contact/kernel/events");
    assert!(graph[&events].contains(&path("engine/particles")));
    // And a group right after the root (`use super::{Shape, ShapeHit}`, `crate::{a, b}`).
    assert!(graph[&path("engine/wall/plane")].contains(&path("engine/wall")));
    let grouped = named_paths("use super::{a, b::c};", &path("x/y"));
    assert_eq!(grouped, vec![path("x/a"), path("x/b/c")]);
    let found = cycles(&graph);
    let allowed: Vec<Vec<String>> = CYCLES
        .iter()
        .map(|(files, _)| files.iter().map(|f| f.to_string()).collect())
        .collect();
    let new: Vec<String> = found
        .iter()
        .filter(|c| !allowed.contains(c))
        .map(|c| {
            let arrows: Vec<String> = c
                .iter()
                .flat_map(|a| {
                    let from: Vec<String> = a.split('/').map(String::from).collect();
                    graph[&from]
                        .iter()
                        .map(|t| t.join("/"))
                        .filter(|t| c.contains(t))
                        .map(move |t| format!("{a} -> {t}"))
                        .collect::<Vec<_>>()
                })
                .collect();
            format!("{}: {}", c.join(", "), arrows.join("; "))
        })
        .collect();
    assert!(
        new.is_empty(),
        "import cycles between files of src/ (break each: move what both sides need to a \
         file below them):\n{}",
        new.join("\n")
    );
    let gone: Vec<&Vec<String>> = allowed.iter().filter(|c| !found.contains(c)).collect();
    assert!(
        gone.is_empty(),
        "listed cycles that no longer exist (remove them from CYCLES): {gone:?}"
    );
}

/// The layers of `src/`, lowest first: a file may import from its own layer and those before
/// it. (`lib.rs` and `api.rs`, above them all, may import from any.)
const LAYERS: &[&str] = &["base", "engine", "features", "io", "run"];

/// Imports allowed from a layer to one after it, `(importing module, imported module, why)`;
/// a module stands for itself and everything under it.
const UPWARD: &[(&str, &str, &str)] = &[
    (
        "features",
        "io::scene",
        "a plug-in builds itself from the validated scene (features::Kind::read), and the \
         scene holds every plug-in's settings: it is the one record of a case between the \
         reader and the run",
    ),
    (
        "engine::contact::catalog",
        "features::wear",
        "the part catalogue (`tumble parts`, docs/case-file.md) lists the wear parts beside the \
         contact parts: one table of every part a case can name",
    ),
    (
        "engine::parallel::coupled",
        "run::coupling",
        "the rank-split simulation implements the coupling interface (run::coupling::Coupled) \
         with its private slabs and loads held across moves, so the impl lives beside them",
    ),
];

/// Where `module` sits in [`LAYERS`] (`None` for the crate root and the API).
fn layer(module: &[String]) -> Option<usize> {
    let first = module.first()?;
    LAYERS.iter().position(|l| l == first)
}

/// Whether module `m` is `prefix` (`a::b`) or under it.
fn under(m: &[String], prefix: &str) -> bool {
    let p: Vec<&str> = prefix.split("::").collect();
    m.len() >= p.len() && m.iter().zip(&p).all(|(a, b)| a == b)
}

/// Each import from one layer to a later one that [`UPWARD`] does not allow.
fn upward_imports(graph: &BTreeMap<Vec<String>, BTreeSet<Vec<String>>>) -> Vec<String> {
    let mut out = Vec::new();
    for (from, tos) in graph {
        let Some(lf) = layer(from) else { continue };
        for to in tos {
            let lt = layer(to).unwrap_or(usize::MAX);
            let allowed = UPWARD
                .iter()
                .any(|(a, b, _)| under(from, a) && under(to, b));
            if lt > lf && !allowed {
                out.push(format!("{} -> {}", from.join("::"), to.join("::")));
            }
        }
    }
    out
}

#[test]
fn each_layer_imports_only_the_layers_below_it() {
    let graph = imports(Path::new("src"));
    for l in LAYERS {
        assert!(
            Path::new("src").join(l).join("mod.rs").is_file(),
            "src/{l}/mod.rs: a layer without its folder"
        );
    }
    let found = upward_imports(&graph);
    assert!(
        found.is_empty(),
        "imports from a layer to a later one (order: {}; move what is shared down, or list \
         the import in UPWARD with its reason):\n{}",
        LAYERS.join(", "),
        found.join("\n")
    );
    // The check itself sees an upward import: the engine's step naming a feature.
    let mut probe = BTreeMap::new();
    let sim: Vec<String> = vec!["engine".into(), "sim".into()];
    let flow: Vec<String> = vec!["features".into(), "flow".into()];
    probe.insert(sim, BTreeSet::from([flow]));
    assert_eq!(upward_imports(&probe), ["engine::sim -> features::flow"]);
    // Every listed exception is still needed.
    for (a, b, why) in UPWARD {
        let used = graph
            .iter()
            .any(|(from, tos)| under(from, a) && tos.iter().any(|t| under(t, b)));
        assert!(
            used,
            "UPWARD lists {a} -> {b} ({why}), which no file imports any more"
        );
    }
}

/// `(file, function, lines)` of every function of `src/` over `limit` lines.
fn long_functions(dir: &Path, limit: usize) -> Vec<(String, String, usize)> {
    let mut out = Vec::new();
    for file in modules(dir).values() {
        let text = std::fs::read_to_string(file).unwrap();
        let text = match text.find("#[cfg(test)]\nmod tests") {
            Some(k) => &text[..k],
            None => &text[..],
        };
        let lines: Vec<&str> = text.lines().collect();
        for (n, line) in lines.iter().enumerate() {
            let t = line.trim_start();
            let Some(name) = fn_name(t) else { continue };
            // The body: from the first `{` after the signature to its match, by counting
            // braces outside strings, characters and comments.
            let mut depth = 0i64;
            let mut opened = false;
            let mut end = None;
            'scan: for (m, l) in lines.iter().enumerate().skip(n) {
                if !opened && m > n && l.trim_start().starts_with("fn ") {
                    break; // a declaration without a body (a trait's)
                }
                let l = match l.find("//") {
                    Some(k) => &l[..k],
                    None => l,
                };
                let mut in_str = false;
                let mut prev = ' ';
                for c in l.chars() {
                    match c {
                        '"' if prev != '\\' && prev != '\'' => in_str = !in_str,
                        '{' if !in_str && prev != '\'' => {
                            depth += 1;
                            opened = true;
                        }
                        '}' if !in_str && prev != '\'' => depth -= 1,
                        ';' if !in_str && !opened => break 'scan,
                        _ => {}
                    }
                    prev = c;
                }
                if opened && depth == 0 {
                    end = Some(m);
                    break;
                }
            }
            if let Some(end) = end
                && end + 1 - n > limit
            {
                let rel = file.strip_prefix(dir).unwrap().display().to_string();
                out.push((rel, name, end + 1 - n));
            }
        }
    }
    out.sort();
    out
}

/// The name of the function a line declares, if it does.
fn fn_name(line: &str) -> Option<String> {
    let mut rest = line;
    for prefix in [
        "pub(crate) ",
        "pub(super) ",
        "pub ",
        "const ",
        "async ",
        "unsafe ",
        "extern \"C\" ",
    ] {
        rest = rest.strip_prefix(prefix).unwrap_or(rest);
    }
    let rest = rest.strip_prefix("fn ")?;
    let name: String = rest
        .chars()
        .take_while(|c| c.is_alphanumeric() || *c == '_')
        .collect();
    (!name.is_empty()).then_some(name)
}

#[test]
fn no_library_function_over_a_hundred_lines() {
    let found = long_functions(Path::new("src"), MAX_FUNCTION_LINES);
    // The checker measures: some function of the kernel is over 20 lines.
    assert!(!long_functions(Path::new("src/engine/contact"), 20).is_empty());
    let new: Vec<String> = found
        .iter()
        .filter(|(file, name, _)| {
            !LONG_FUNCTIONS
                .iter()
                .any(|(f, n, _)| f == file && n == name)
        })
        .map(|(file, name, n)| format!("src/{file}: fn {name}, {n} lines"))
        .collect();
    assert!(
        new.is_empty(),
        "functions over {MAX_FUNCTION_LINES} lines (split each into steps of their own):\n{}",
        new.join("\n")
    );
    let gone: Vec<String> = LONG_FUNCTIONS
        .iter()
        .filter(|(f, n, _)| !found.iter().any(|(file, name, _)| file == f && name == n))
        .map(|(f, n, _)| format!("{f}: {n}"))
        .collect();
    assert!(
        gone.is_empty(),
        "listed long functions that are no longer long (remove them): {gone:?}"
    );
}

/// Only the API module is public (issue 39, item 6): the layers are `pub(crate)` in the crate
/// root, so the compiler holds the C ABI, the Python module, the command-line tools and the
/// tests to `tumble::api`, and finds what nothing uses.
#[test]
fn the_api_is_the_only_public_module() {
    let lib = std::fs::read_to_string("src/lib.rs").unwrap();
    let code = code(&lib);
    let public: Vec<&str> = code
        .lines()
        .filter(|l| l.starts_with("pub mod") || l.starts_with("pub use"))
        .collect();
    assert_eq!(public, ["pub mod api;"], "src/lib.rs");
    let layers: Vec<&str> = code
        .lines()
        .filter_map(|l| l.strip_prefix("pub(crate) mod "))
        .map(|l| l.trim_end_matches(';'))
        .collect();
    assert_eq!(layers, LAYERS, "src/lib.rs: the layers, in order");
}

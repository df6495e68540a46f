//! Fuzzed inputs (issue 8): mutated case files and STL files never panic, hang or allocate
//! without bound; they load or they are refused with a message. Property-based (proptest) so
//! that it runs in the ordinary test suite for a bounded number of cases (`PROPTEST_CASES`
//! raises it for a longer hunt) and shrinks a failure to a small input. Inputs that once broke
//! something are kept in `tests/fuzz/` and replayed by `the_corpus_is_handled`.

use proptest::prelude::*;
use std::path::Path;
use std::time::{Duration, Instant};

/// Shipped cases the mutations start from (relative paths in them resolve as usual).
const CASES: &[&str] = &[
    "cases/quickstart.toml",
    "cases/verify/history-pile.toml",
    "cases/verify/hard-tunnel.toml",
    "cases/verify/history-cylinder.toml",
    "cases/bench/xu2010-mesh-20rpm-settled.toml",
];

/// Tokens that have broken parsers and validators elsewhere.
const TOKENS: &[&str] = &[
    "=",
    "[",
    "]",
    "[[",
    "]]",
    "{",
    "}",
    "\"",
    "'",
    ",",
    "\n",
    "#",
    "\0",
    "é",
    "nan",
    "inf",
    "-inf",
    "-1",
    "0",
    "1e308",
    "-1e308",
    "1e-308",
    "1e400",
    "999999999999",
    "18446744073709551615",
    "true",
    "\"\"",
    "[]",
    "{}",
    "[[particles]]",
    "[[wall]]",
    "[simulation]",
    "kind = \"mesh\"",
    "file = \"/dev/null\"",
    "file = \"..\"",
];

/// Values a number in the file is replaced with.
const NUMBERS: &[&str] = &[
    "0",
    "-0",
    "-1",
    "1",
    "0.5",
    "1e308",
    "-1e308",
    "1e-308",
    "5e-324",
    "nan",
    "inf",
    "-inf",
    "999999999999",
    "18446744073709551615",
    "1e400",
    "\"x\"",
    "[]",
    "true",
    "[0, 0]",
];

#[derive(Clone, Debug)]
enum Edit {
    Delete { at: f64, len: usize },
    Insert { at: f64, token: usize },
    Number { which: usize, value: usize },
    Truncate { at: f64 },
    DuplicateLine { at: f64 },
}

fn edit() -> impl Strategy<Value = Edit> {
    // Mostly values (they reach the validation and the kernels; syntax errors stop at the
    // TOML parser), some structure.
    prop_oneof![
        1 => (0.0..1.0, 1..40usize).prop_map(|(at, len)| Edit::Delete { at, len }),
        1 => (0.0..1.0, 0..TOKENS.len()).prop_map(|(at, token)| Edit::Insert { at, token }),
        6 => (0..400usize, 0..NUMBERS.len()).prop_map(|(which, value)| Edit::Number { which, value }),
        1 => (0.0..1.0).prop_map(|at| Edit::Truncate { at }),
        1 => (0.0..1.0).prop_map(|at| Edit::DuplicateLine { at }),
    ]
}

/// The byte offset nearest `at` of the way through `s` that is a char boundary.
fn boundary(s: &str, at: f64) -> usize {
    let mut k = ((s.len() as f64) * at) as usize;
    while k > 0 && !s.is_char_boundary(k) {
        k -= 1;
    }
    k.min(s.len())
}

/// Byte ranges of the numbers in `s` (a digit, or a minus before one, and what follows).
fn numbers(s: &str) -> Vec<(usize, usize)> {
    let b = s.as_bytes();
    let mut out = Vec::new();
    let mut k = 0;
    while k < b.len() {
        let starts = b[k].is_ascii_digit()
            || (b[k] == b'-' && b.get(k + 1).is_some_and(|c| c.is_ascii_digit()));
        if starts && (k == 0 || !b[k - 1].is_ascii_alphanumeric() && b[k - 1] != b'_') {
            let mut e = k + 1;
            while e < b.len() && (b[e].is_ascii_digit() || b".eE+-_".contains(&b[e])) {
                e += 1;
            }
            out.push((k, e));
            k = e;
        } else {
            k += 1;
        }
    }
    out
}

fn apply(text: &str, edits: &[Edit]) -> String {
    let mut s = text.to_string();
    for e in edits {
        match *e {
            Edit::Delete { at, len } => {
                let a = boundary(&s, at);
                let b = boundary(&s, (a + len).min(s.len()) as f64 / s.len().max(1) as f64);
                if b > a {
                    s.replace_range(a..b, "");
                }
            }
            Edit::Insert { at, token } => {
                let a = boundary(&s, at);
                s.insert_str(a, TOKENS[token]);
            }
            Edit::Number { which, value } => {
                let spans = numbers(&s);
                if !spans.is_empty() {
                    let (a, b) = spans[which % spans.len()];
                    s.replace_range(a..b, NUMBERS[value]);
                }
            }
            Edit::Truncate { at } => {
                let a = boundary(&s, at);
                s.truncate(a);
            }
            Edit::DuplicateLine { at } => {
                let a = boundary(&s, at);
                let start = s[..a].rfind('\n').map_or(0, |k| k + 1);
                let end = s[a..].find('\n').map_or(s.len(), |k| a + k + 1);
                let line = s[start..end].to_string();
                s.insert_str(end, &line);
            }
        }
    }
    s
}

/// Loads the text as the case file `name`; a scene that loads is also built and stepped a
/// little (small ones), so that odd but valid values reach the kernels too. Must not panic
/// and must finish in bounded time (a watchdog fails the case after 30 s with its text).
fn exercise(text: &str, name: &str) {
    let (done, wait) = std::sync::mpsc::channel();
    let (t, n) = (text.to_string(), name.to_string());
    let worker = std::thread::spawn(move || {
        let outcome = std::panic::catch_unwind(|| exercise_now(&t, &n));
        let _ = done.send(());
        outcome
    });
    if wait.recv_timeout(Duration::from_secs(30)).is_err() {
        panic!("no answer after 30 s (a hang or an unbounded fill) for:\n{text}");
    }
    if let Err(panic) = worker.join().unwrap() {
        std::panic::resume_unwind(panic);
    }
}

fn exercise_now(text: &str, name: &str) {
    let start = Instant::now();
    match tumble::api::load_str(text, Path::new(name)) {
        Ok(scene) => {
            if std::env::var("FUZZ_STATS").is_ok() {
                eprintln!("LOADED {} particles", scene.particles.len());
            }
            if scene.particles.len() <= 5000
                && let Ok(mut sim) = scene.simulation()
            {
                for _ in 0..20 {
                    sim.step();
                }
                let _ = sim.check_health();
            }
        }
        Err(e) => {
            assert!(!e.to_string().trim().is_empty(), "an empty message");
            if std::env::var("FUZZ_STATS").is_ok() {
                let line = e.to_string().lines().nth(1).unwrap_or("").to_string();
                eprintln!("REFUSED {}", &line[..line.len().min(90)]);
            }
        }
    }
    assert!(
        start.elapsed() < Duration::from_secs(20),
        "took {:?}: a hang or an unbounded fill",
        start.elapsed()
    );
}

/// Cases per property: 160, or `PROPTEST_CASES` for a longer hunt.
fn cases() -> u32 {
    std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(160)
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: cases(),
        // Failures (shrunk) are recorded next to the corpus and replayed first next time.
        failure_persistence: Some(Box::new(
            proptest::test_runner::FileFailurePersistence::Direct("tests/fuzz/proptest-regressions.txt"),
        )),
        ..ProptestConfig::default()
    })]

    #[test]
    fn mutated_case_files_are_loaded_or_refused(
        case in 0..CASES.len(),
        edits in proptest::collection::vec(edit(), 1..6),
    ) {
        let text = std::fs::read_to_string(CASES[case]).unwrap();
        exercise(&apply(&text, &edits), CASES[case]);
    }

    #[test]
    fn random_bytes_are_not_an_stl(bytes in proptest::collection::vec(any::<u8>(), 0..600)) {
        let _ = tumble::api::wall::stl::parse(&bytes, Path::new("fuzz.stl"));
    }

    #[test]
    fn damaged_stl_files_are_read_or_refused(
        ascii in any::<bool>(),
        flips in proptest::collection::vec((0.0..1.0f64, any::<u8>()), 0..12),
        cut in 0.0..1.0f64,
        count in proptest::option::of(any::<u32>()),
    ) {
        let mut bytes = stl_bytes(ascii);
        if let Some(n) = count.filter(|_| !ascii) {
            bytes[80..84].copy_from_slice(&n.to_le_bytes());
        }
        for (at, value) in flips {
            let k = ((bytes.len() as f64) * at) as usize;
            if k < bytes.len() {
                bytes[k] = value;
            }
        }
        if cut > 0.8 {
            bytes.truncate(((bytes.len() as f64) * (cut - 0.8) * 5.0) as usize);
        }
        if let Ok(triangles) = tumble::api::wall::stl::parse(&bytes, Path::new("fuzz.stl")) {
            // And the mesh built from whatever was read (NaN coordinates, slivers) is refused
            // or built, without a panic.
            let _ = tumble::api::wall::mesh::MeshShape::from_triangles(&triangles);
        }
    }
}

/// A small closed mesh (a tetrahedron), as binary or ASCII STL.
fn stl_bytes(ascii: bool) -> Vec<u8> {
    let v = [
        [0.0f32, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
    ];
    let faces = [[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]];
    if ascii {
        let mut s = String::from("solid t\n");
        for f in faces {
            s += "facet normal 0 0 0\nouter loop\n";
            for k in f {
                s += &format!("vertex {} {} {}\n", v[k][0], v[k][1], v[k][2]);
            }
            s += "endloop\nendfacet\n";
        }
        s += "endsolid t\n";
        return s.into_bytes();
    }
    let mut b = vec![0u8; 80];
    b.extend_from_slice(&(faces.len() as u32).to_le_bytes());
    for f in faces {
        b.extend_from_slice(&[0u8; 12]);
        for k in f {
            for c in v[k] {
                b.extend_from_slice(&c.to_le_bytes());
            }
        }
        b.extend_from_slice(&[0u8; 2]);
    }
    b
}

#[test]
fn the_corpus_is_handled() {
    // Inputs that broke tumble once, each with what broke.
    let mut seen = 0;
    for e in std::fs::read_dir("tests/fuzz").unwrap().flatten() {
        let path = e.path();
        let name = path.display().to_string();
        match path.extension().and_then(|x| x.to_str()) {
            Some("toml") => exercise(&std::fs::read_to_string(&path).unwrap(), &name),
            Some("stl") => {
                let _ = tumble::api::wall::stl::parse(&std::fs::read(&path).unwrap(), &path);
            }
            _ => continue,
        }
        seen += 1;
    }
    assert!(seen >= 2, "the corpus is in tests/fuzz/");
}

//! Builds `examples/c/coupled.c` against `include/tumble.h` and the shared library, runs it,
//! and checks that it reproduces the Stokes terminal velocity through the C ABI (issue 7).
//! Needs a C compiler: `$CC`, else `cc`.

use std::path::{Path, PathBuf};
use std::process::Command;

/// The folder holding this test binary's `libtumble_c.so` (target/<profile>/deps/..).
fn library_dir() -> PathBuf {
    let exe = std::env::current_exe().expect("the test knows its own path");
    let deps = exe.parent().expect("target/<profile>/deps");
    let name = format!(
        "{}tumble_c{}",
        std::env::consts::DLL_PREFIX,
        std::env::consts::DLL_SUFFIX
    );
    for dir in [deps, deps.parent().unwrap_or(deps)] {
        if dir.join(&name).exists() {
            return dir.to_path_buf();
        }
    }
    panic!(
        "{name} is not next to {}: build it with cargo build -p tumble-c",
        exe.display()
    );
}

/// Compiles `examples/c/<name>.c` against the header and the shared library, runs it with
/// `arg(out)` (a scratch path), and returns its standard output; panics with the compiler's
/// or the program's output when either fails.
fn build_and_run(name: &str, arg: impl Fn(&Path) -> PathBuf) -> String {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let lib = library_dir();
    let out = std::env::temp_dir().join(format!("tumble-{name}-{}", std::process::id()));
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".into());
    let build = Command::new(&cc)
        .args(["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic"])
        .arg("-I")
        .arg(root.join("include"))
        .arg(root.join(format!("examples/c/{name}.c")))
        .arg("-L")
        .arg(&lib)
        .args(["-ltumble_c", "-lm", "-o"])
        .arg(&out)
        .output()
        .unwrap_or_else(|e| panic!("cannot run the C compiler `{cc}` (set CC): {e}"));
    assert!(
        build.status.success(),
        "the C example {name} does not compile:\n{}",
        String::from_utf8_lossy(&build.stderr)
    );
    let run = Command::new(&out)
        .arg(arg(&out))
        .env("LD_LIBRARY_PATH", &lib)
        .env("DYLD_LIBRARY_PATH", &lib)
        .output()
        .expect("the C example runs");
    let _ = std::fs::remove_file(&out);
    let stdout = String::from_utf8_lossy(&run.stdout).into_owned();
    assert!(
        run.status.success(),
        "the C example {name} failed:\n{stdout}\n{}",
        String::from_utf8_lossy(&run.stderr)
    );
    stdout
}

#[test]
fn the_c_example_settles_at_the_stokes_velocity() {
    let stdout = build_and_run("coupled", |out| out.with_extension("tck"));
    assert!(stdout.contains("all checks passed"), "{stdout}");
}

#[test]
fn the_c_inflow_example_adds_removes_deposits_and_writes() {
    // Issue 25, item 2: particles added and removed from C, the solid fraction on a grid
    // against the spheres' volume, the state and a snapshot written, the thread count set.
    let stdout = build_and_run("inflow", |out| out.with_extension("out"));
    assert!(stdout.contains("all checks passed"), "{stdout}");
}

#[test]
fn the_header_compiles_as_cpp() {
    // C++ codes include the same header; skipped (with a note) where no C++ compiler exists.
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let cxx = std::env::var("CXX").unwrap_or_else(|_| "c++".into());
    match Command::new(&cxx)
        .args([
            "-std=c++11",
            "-Wall",
            "-Wextra",
            "-Werror",
            "-fsyntax-only",
            "-x",
            "c++",
        ])
        .arg(root.join("include/tumble.h"))
        .output()
    {
        Ok(out) => assert!(
            out.status.success(),
            "include/tumble.h is not valid C++:\n{}",
            String::from_utf8_lossy(&out.stderr)
        ),
        Err(e) => eprintln!("no C++ compiler `{cxx}` ({e}): the C++ check is skipped"),
    }
}

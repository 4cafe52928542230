//! The layering of the crate, checked on its source: the library stands alone under a thin CLI,
//! the shell is a pure solid, and the physics imports neither post-processing nor file formats.
//! Test modules (from `#[cfg(test)]` on) are exempt: they may read design files.
use std::path::{Path, PathBuf};

/// Every .rs file under `dir`.
fn sources(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            out.extend(sources(&path));
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
    out.sort();
    out
}

/// The lines of a file before its test module, with their numbers.
fn code_lines(path: &Path) -> Vec<(usize, String)> {
    let text = std::fs::read_to_string(path).unwrap();
    text.lines()
        .enumerate()
        .take_while(|(_, l)| !l.trim_start().starts_with("#[cfg(test)]"))
        .filter(|(_, l)| !l.trim_start().starts_with("//"))
        .map(|(i, l)| (i + 1, l.to_string()))
        .collect()
}

/// `file:line: text` for every code line of the files under src/`dirs` that names one of
/// `forbidden` (crate paths such as "crate::cli").
fn offenders(dirs: &[&str], forbidden: &[&str]) -> Vec<String> {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut out = Vec::new();
    for d in dirs {
        let root = src.join(d);
        let files = if root.is_dir() {
            sources(&root)
        } else {
            vec![root.with_extension("rs")]
        };
        for f in files {
            for (n, line) in code_lines(&f) {
                if forbidden.iter().any(|p| line.contains(p)) {
                    out.push(format!("{}:{n}: {}", f.display(), line.trim()));
                }
            }
        }
    }
    out
}

/// No module of the library outside src/cli (and main.rs) imports the CLI.
#[test]
fn the_library_does_not_import_the_cli() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let dirs: Vec<String> = std::fs::read_dir(&src)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| !p.ends_with("cli") && !p.ends_with("main.rs"))
        .map(|p| {
            p.file_name()
                .unwrap()
                .to_string_lossy()
                .trim_end_matches(".rs")
                .to_string()
        })
        .collect();
    assert!(dirs.len() > 10, "{dirs:?}");
    let dirs: Vec<&str> = dirs.iter().map(String::as_str).collect();
    let bad = offenders(&dirs, &["crate::cli", "super::cli"]);
    assert!(
        bad.is_empty(),
        "the library imports the CLI:\n{}",
        bad.join("\n")
    );
}

/// The shell is a pure solid: it imports neither its coupling to the fluid (fsi) nor the fluid
/// (stokes), nor the surrogate.
#[test]
fn the_shell_does_not_import_the_coupling() {
    let bad = offenders(&["shell"], &["crate::fsi", "crate::stokes", "crate::rod"]);
    assert!(
        bad.is_empty(),
        "the shell imports its coupling:\n{}",
        bad.join("\n")
    );
}

/// The physics (models, solids, fluids, numerics, the simulator interface, designs) imports
/// neither the studies built on it nor file formats and file output.
#[test]
fn the_physics_imports_neither_studies_nor_io() {
    let bad = offenders(
        &[
            "sim",
            "rod",
            "shell",
            "stokes",
            "fsi",
            "numerics",
            "design",
            "reference",
        ],
        &[
            "crate::study",
            "crate::io",
            "crate::sweep",
            "crate::optimize",
            "crate::plot",
            "crate::export",
        ],
    );
    assert!(
        bad.is_empty(),
        "physics imports post-processing or io:\n{}",
        bad.join("\n")
    );
}

/// The checks see what they should: a forbidden path in a checked file is found.
#[test]
fn the_checks_can_fail() {
    assert!(!offenders(&["cli"], &["crate::setup"]).is_empty());
    assert!(!offenders(&["fsi"], &["crate::shell"]).is_empty());
}

//! The crates a user takes from crates.io package on their own: every file their sources,
//! build scripts and docs read is inside the package, and the metadata crates.io shows is set.
//!
//! `cargo package --list` is what `cargo publish` would upload; a file read from outside the
//! package directory (`include_str!("../../specs/…")`, a build script's `../specs/…`) would
//! make the published crate fail to build, so each one is checked against that list.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The crates meant for crates.io, the CLI and the libraries it depends on included.
const PUBLISHED: [&str; 9] = [
    "quadctl-spec",
    "quadctl-runtime",
    "quadctl-fpu",
    "quadctl-codegen",
    "quadctl-macros",
    "quadctl-sim",
    "quadctl-reference",
    "quadctl-bench",
    "quadctl",
];

/// The metadata keys crates.io shows on a crate's page.
const METADATA: [&str; 7] = [
    "description",
    "license",
    "repository",
    "readme",
    "keywords",
    "categories",
    "rust-version",
];

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .map(Path::to_path_buf)
        .unwrap_or_default()
}

/// The files `cargo package` would upload for `krate`, relative to its directory.
fn package_list(krate: &str) -> BTreeSet<String> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let out = Command::new(cargo)
        .current_dir(workspace())
        .args([
            "package",
            "--list",
            "--allow-dirty",
            "--offline",
            "-p",
            krate,
        ])
        .output()
        .expect("cargo runs");
    assert!(
        out.status.success(),
        "cargo package --list -p {krate} failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(str::to_owned)
        .collect()
}

/// Every path a source file of `dir` reads at compile time through `include_str!` or
/// `include_bytes!` with a literal path, resolved against the file's directory, relative to
/// `dir`; paths leaving `dir` are returned as they resolve (starting with `..`).
fn included_files(dir: &Path) -> Vec<(PathBuf, String)> {
    let mut found = Vec::new();
    let mut stack = vec![dir.join("src")];
    if dir.join("build.rs").is_file() {
        found.extend(build_script_reads(dir));
    }
    while let Some(d) = stack.pop() {
        let Ok(entries) = std::fs::read_dir(&d) else {
            continue;
        };
        for entry in entries.flatten() {
            let path = entry.path();
            if path.is_dir() {
                stack.push(path);
                continue;
            }
            if path.extension().is_none_or(|e| e != "rs") {
                continue;
            }
            let text = std::fs::read_to_string(&path).unwrap_or_default();
            for macro_name in ["include_str!(\"", "include_bytes!(\""] {
                for (at, _) in text.match_indices(macro_name) {
                    let rest = &text[at + macro_name.len()..];
                    let Some(end) = rest.find('"') else { continue };
                    let literal = &rest[..end];
                    // Only plain relative literals (not `concat!(env!("OUT_DIR"), ..)`).
                    if literal.contains('{') || literal.starts_with('/') {
                        continue;
                    }
                    let base = path.parent().unwrap_or(dir);
                    found.push((path.clone(), relative(dir, &base.join(literal))));
                }
            }
        }
    }
    found
}

/// The `specs/…` files a build script names as string literals, relative to the crate.
fn build_script_reads(dir: &Path) -> Vec<(PathBuf, String)> {
    let script = dir.join("build.rs");
    let text = std::fs::read_to_string(&script).unwrap_or_default();
    text.split('"')
        .skip(1)
        .step_by(2)
        .filter(|s| s.ends_with(".toml"))
        .map(|s| (script.clone(), relative(dir, &dir.join(s))))
        .collect()
}

/// `path` relative to `dir`, `..` components kept when it leaves `dir`.
fn relative(dir: &Path, path: &Path) -> String {
    let mut parts: Vec<String> = Vec::new();
    for c in path.strip_prefix(dir).unwrap_or(path).components() {
        match c {
            std::path::Component::ParentDir if parts.last().is_some_and(|p| p != "..") => {
                parts.pop();
            }
            std::path::Component::CurDir => {}
            other => parts.push(other.as_os_str().to_string_lossy().into_owned()),
        }
    }
    parts.join("/")
}

#[test]
fn every_file_a_published_crate_reads_is_in_its_package() {
    let root = workspace();
    let mut missing = Vec::new();
    for krate in PUBLISHED {
        let dir = root.join(krate);
        let listed = package_list(krate);
        let reads = included_files(&dir);
        assert!(
            krate != "quadctl-spec" || reads.len() >= 5,
            "the scan found only {reads:?} in quadctl-spec, which embeds the shipped specs"
        );
        for (from, file) in reads {
            if !listed.contains(&file) {
                missing.push(format!("{krate}: {} reads {file}", from.display()));
            }
        }
    }
    assert!(
        missing.is_empty(),
        "files read from outside the package (the published crate would not build):\n{}",
        missing.join("\n")
    );
}

#[test]
fn published_crates_carry_their_metadata_and_readme() {
    let root = workspace();
    for krate in PUBLISHED {
        let manifest = std::fs::read_to_string(root.join(krate).join("Cargo.toml"))
            .expect("the manifest reads");
        for key in METADATA {
            assert!(
                manifest.lines().any(|l| l.starts_with(&format!("{key} ")) || l.starts_with(&format!("{key}."))),
                "{krate}/Cargo.toml has no `{key}`"
            );
        }
        assert!(
            !manifest.contains("publish = false"),
            "{krate} is meant for crates.io but says publish = false"
        );
        let readme = manifest
            .lines()
            .find_map(|l| l.strip_prefix("readme = \""))
            .and_then(|r| r.strip_suffix('"'))
            .unwrap_or("");
        let listed = package_list(krate);
        assert!(
            listed.contains(readme),
            "{krate}'s readme {readme:?} is not in its package"
        );
    }
}

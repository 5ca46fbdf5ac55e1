//! The checked-in `include/quadctl.h` is the header of the default settings (the paper spec
//! at its precision, a pool of one), and the build settings refuse what they cannot use.
//! `QUADCTL_BLESS=1 cargo test -p quadctl-ffi --test header` rewrites the checked-in copy.

use std::path::Path;
use std::process::Command;

use quadctl_ffi::abi::CommandOf;

#[path = "../build/header.rs"]
#[allow(dead_code)]
mod header;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("the workspace root")
}

#[test]
fn checked_in_header_is_the_default_builds() {
    let settings = header::default_settings(root()).expect("the default spec loads");
    let text = header::header(&settings);
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("include/quadctl.h");
    if std::env::var_os("QUADCTL_BLESS").is_some() {
        std::fs::write(&path, &text).expect("write include/quadctl.h");
    }
    let checked_in = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        checked_in == text,
        "{} is not the default build's header; regenerate it with \
         `QUADCTL_BLESS=1 cargo test -p quadctl-ffi --test header`",
        path.display()
    );
    // A build with nothing set is exactly that header.
    let default_build = std::env::var_os(header::ENV_SPEC).is_none()
        && std::env::var_os(header::ENV_PRECISION).is_none()
        && std::env::var_os(header::ENV_POOL_SIZE).is_none();
    if default_build {
        assert!(quadctl_ffi::HEADER == text, "this build's header differs");
    }
}

#[test]
fn header_states_this_builds_settings() {
    let h = quadctl_ffi::HEADER;
    let has = |line: String| assert!(h.contains(&line), "the header lacks `{line}`");
    has(format!(
        "#define QUADCTL_PREVIEW_POINTS {}",
        quadctl_ffi::PREVIEW_POINTS
    ));
    has(format!(
        "#define QUADCTL_POOL_SIZE {}",
        quadctl_ffi::POOL_SIZE
    ));
    has(format!(
        "#define QUADCTL_SPEC_ID UINT64_C(0x{:016x})",
        quadctl_ffi::SPEC_ID
    ));
    has(format!(
        "#define QUADCTL_SPEC_NAME \"{}\"",
        quadctl_ffi::spec::NAME
    ));
    let real = if std::mem::size_of::<quadctl_ffi::Real>() == 4 {
        "float"
    } else {
        "double"
    };
    has(format!("typedef {real} quadctl_real;"));
    has(format!("#define QUADCTL_ROTORS {}", quadctl_ffi::ROTORS));
    let (m, s, c) = header::layout_sizes(
        std::mem::size_of::<quadctl_ffi::Real>(),
        quadctl_ffi::ROTORS,
    );
    assert_eq!(m, std::mem::size_of::<quadctl_ffi::abi::Measurement>());
    assert_eq!(s, std::mem::size_of::<quadctl_ffi::abi::Subsystem>());
    assert_eq!(c, std::mem::size_of::<quadctl_ffi::abi::Command>());
    // The status table the header is written from is the library's.
    for (name, value, _) in header::STATUSES {
        let status = quadctl_ffi::abi::Status::from_code(value).expect("a library status");
        assert_eq!(
            status.name().to_str().unwrap(),
            format!("QUADCTL_{name}"),
            "status {value}"
        );
        has(format!("QUADCTL_{name} = {value}"));
    }
    assert_eq!(header::STATUSES.len(), quadctl_ffi::abi::Status::ALL.len());
}

#[test]
fn settings_refuse_what_they_cannot_use() {
    assert_eq!(header::pool_size(None), Ok(header::DEFAULT_POOL_SIZE));
    assert_eq!(header::pool_size(Some("4")), Ok(4));
    for bad in ["0", "256", "-1", "two", "1.5"] {
        let e = header::pool_size(Some(bad)).unwrap_err();
        assert!(e.contains("QUADCTL_POOL_SIZE") && e.contains(bad), "{e}");
    }
    assert_eq!(header::precision_override(None), Ok(None));
    assert_eq!(header::precision_override(Some("")), Ok(None));
    assert_eq!(
        header::precision_override(Some("f32")),
        Ok(Some(quadctl_spec::Precision::F32))
    );
    let e = header::precision_override(Some("f16")).unwrap_err();
    assert!(e.contains("QUADCTL_PRECISION") && e.contains("f16"), "{e}");
    let (path, label) = header::spec_path(root(), None);
    assert_eq!(label, header::DEFAULT_SPEC);
    assert!(path.is_file());
    let (abs, _) = header::spec_path(root(), Some("/tmp/x.toml"));
    assert_eq!(abs, Path::new("/tmp/x.toml"));
}

#[test]
fn spec_id_tells_specs_and_precisions_apart() {
    let path = root().join(header::DEFAULT_SPEC);
    let source = std::fs::read(&path).unwrap();
    let spec = quadctl_spec::load_spec(&path).unwrap();
    let id = |src: &[u8], p| header::settings(&spec, "x", src, p, 1).spec_id;
    let f64_id = id(&source, quadctl_spec::Precision::F64);
    assert_ne!(f64_id, id(&source, quadctl_spec::Precision::F32));
    let mut edited = source.clone();
    edited.push(b'\n');
    assert_ne!(f64_id, id(&edited, quadctl_spec::Precision::F64));
    // Line endings do not count.
    let crlf: Vec<u8> = source
        .iter()
        .flat_map(|b| {
            if *b == b'\n' {
                vec![b'\r', b'\n']
            } else {
                vec![*b]
            }
        })
        .collect();
    assert_eq!(f64_id, id(&crlf, quadctl_spec::Precision::F64));
}

/// `sizeof` and the offsets of `quadctl_command` as a C compiler lays out the header of this
/// build's settings with `rotors` rotors.
fn c_command_layout(rotors: usize) -> String {
    let mut settings = header::default_settings(root()).expect("the default spec loads");
    settings.precision = if std::mem::size_of::<quadctl_ffi::Real>() == 4 {
        quadctl_spec::Precision::F32
    } else {
        quadctl_spec::Precision::F64
    };
    settings.rotors = rotors;
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("quadctl-ffi")
        .join(format!("layout-{rotors}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("create the work directory");
    std::fs::write(dir.join("quadctl.h"), header::header(&settings)).expect("write the header");
    let probe = dir.join("probe.c");
    std::fs::write(
        &probe,
        "#include <stddef.h>\n#include <stdio.h>\n#include \"quadctl.h\"\n\
         int main(void) {\n\
         quadctl_command c;\n\
         printf(\"%d %u %u %u %u %u %u %u %u\\n\", QUADCTL_ROTORS,\n\
         (unsigned)(sizeof c.w_cmd / sizeof c.w_cmd[0]), (unsigned)sizeof c,\n\
         (unsigned)offsetof(quadctl_command, thrust), (unsigned)offsetof(quadctl_command, force),\n\
         (unsigned)offsetof(quadctl_command, translation),\n\
         (unsigned)offsetof(quadctl_command, rotation),\n\
         (unsigned)offsetof(quadctl_command, status),\n\
         (unsigned)offsetof(quadctl_command, saturated));\n\
         return 0;\n}\n",
    )
    .expect("write the probe");
    let exe = dir.join("probe");
    let cc = std::env::var("CC")
        .ok()
        .filter(|c| !c.is_empty())
        .unwrap_or_else(|| "cc".to_string());
    // C11: the header's static assertions of the sizes hold too.
    let out = Command::new(&cc)
        .args(["-std=c11", "-Wall", "-Wextra", "-Werror", "-pedantic", "-I"])
        .arg(&dir)
        .arg(&probe)
        .arg("-o")
        .arg(&exe)
        .output()
        .unwrap_or_else(|e| panic!("cannot run {cc}: {e}"));
    assert!(
        out.status.success(),
        "the header of {rotors} rotors does not compile:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let out = Command::new(&exe).output().expect("run the probe");
    assert!(out.status.success());
    String::from_utf8(out.stdout)
        .expect("UTF-8")
        .trim()
        .to_string()
}

/// Rust's `sizeof` and offsets of `CommandOf<N>`, in the probe's words.
fn rust_command_layout<const N: usize>() -> String {
    use std::mem::{offset_of, size_of};
    let (_, _, size) = header::layout_sizes(size_of::<quadctl_ffi::Real>(), N);
    assert_eq!(size, size_of::<CommandOf<N>>(), "layout_sizes, {N} rotors");
    format!(
        "{N} {N} {} {} {} {} {} {} {}",
        size_of::<CommandOf<N>>(),
        offset_of!(CommandOf<N>, thrust),
        offset_of!(CommandOf<N>, force),
        offset_of!(CommandOf<N>, translation),
        offset_of!(CommandOf<N>, rotation),
        offset_of!(CommandOf<N>, status),
        offset_of!(CommandOf<N>, saturated),
    )
}

#[test]
fn header_of_every_rotor_count_lays_out_the_command_as_rust() {
    assert_eq!(header::ROTOR_COUNTS, [4, 6, 8]);
    assert_eq!(c_command_layout(4), rust_command_layout::<4>());
    assert_eq!(c_command_layout(6), rust_command_layout::<6>());
    assert_eq!(c_command_layout(8), rust_command_layout::<8>());
    // Four rotors keep the layout of the interface before the rotor count was a setting: the
    // same bytes whatever the build's count.
    let real = std::mem::size_of::<quadctl_ffi::Real>();
    assert_eq!(
        header::layout_sizes(real, 4).2,
        14 * real + 2 * (18 * real + 8) + 8
    );
}

#[test]
fn rotor_count_is_the_specs_and_refuses_others() {
    let path = root().join("specs/hexarotor.toml");
    let spec = quadctl_spec::load_spec(&path).expect("the hexarotor spec loads");
    assert_eq!(header::rotor_count(&spec, "specs/hexarotor.toml"), Ok(6));
    let source = std::fs::read(&path).unwrap();
    let settings = header::settings(&spec, "x", &source, spec.precision, 1);
    assert_eq!(settings.rotors, 6);
    assert!(header::header(&settings).contains("#define QUADCTL_ROTORS 6\n"));
    let mut five = spec.clone();
    five.vehicle.rotors.truncate(5);
    let e = header::rotor_count(&five, "five.toml").unwrap_err();
    assert!(
        e.contains("QUADCTL_SPEC") && e.contains("five.toml") && e.contains("vehicle.rotor"),
        "{e}"
    );
    assert!(e.contains("not 5"), "{e}");
}

//! The checked-in `include/quadctl.h` is the header of the default settings (the paper spec
//! at its precision, a pool of one), and the build settings refuse what they cannot use.
//! `QUADCTL_BLESS=1 cargo test -p quadctl-ffi --test header` rewrites the checked-in copy.

use std::path::Path;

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
    let (m, s, c) = header::layout_sizes(std::mem::size_of::<quadctl_ffi::Real>());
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

//! Packaging: build the FMU shared libraries in release mode, for Linux and (cross-built with
//! mingw-w64) for 64-bit Windows, and write each `.fmu` zip with `modelDescription.xml` (the
//! committed file under `modelDescription/`), `binaries/linux64/<modelIdentifier>.so`,
//! `binaries/win64/<modelIdentifier>.dll` and `resources/` where a model has any.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;

use model_description::ModelDescription;

use crate::catalogue;
use crate::error::{HarnessError, Result};

/// The project folder `start` is in: the nearest of it and its parents that holds
/// catalogue.toml and Cargo.toml (what `harness package` builds from).
pub fn workspace_of(start: &Path) -> Option<PathBuf> {
    start
        .ancestors()
        .find(|dir| dir.join("catalogue.toml").is_file() && dir.join("Cargo.toml").is_file())
        .map(Path::to_path_buf)
}

/// The workspace root this crate was compiled in (the harness crate's parent folder): for the
/// tests and benchmarks, which run inside it.
pub fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .map(Path::to_path_buf)
        .unwrap_or_else(|| PathBuf::from("."))
}

/// The Rust target the win64 binaries are built for: mingw-w64, so the DLLs need no
/// Visual C++ runtime.
pub const WINDOWS_TARGET: &str = "x86_64-pc-windows-gnu";

fn target_dir(root: &Path) -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| root.join("target"))
}

/// Where the built libraries are: (linux64 folder, win64 folder).
pub fn library_dirs(root: &Path) -> (PathBuf, PathBuf) {
    let target = target_dir(root);
    (
        target.join("release"),
        target.join(WINDOWS_TARGET).join("release"),
    )
}

/// Build the shared libraries with cargo in release mode (`quiet`: without cargo's output),
/// for this machine and, with `win64`, for 64-bit Windows; returns [`library_dirs`].
pub fn build_libraries(root: &Path, quiet: bool, win64: bool) -> Result<(PathBuf, PathBuf)> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let targets: &[Option<&str>] = if win64 {
        &[None, Some(WINDOWS_TARGET)]
    } else {
        &[None]
    };
    for target in targets {
        let mut cmd = Command::new(&cargo);
        cmd.current_dir(root).args(["build", "--release"]);
        if let Some(t) = target {
            cmd.args(["--target", t]);
        }
        if quiet {
            cmd.arg("-q");
        }
        for fmu in catalogue::all() {
            cmd.args(["-p", fmu.cargo_package]);
        }
        let status = cmd
            .status()
            .map_err(|e| HarnessError::Package(format!("cannot run {cargo}: {e}")))?;
        if !status.success() {
            return Err(HarnessError::Package(match target {
                None => format!("cargo build of the FMU libraries failed ({status})"),
                Some(t) => format!(
                    "cargo build --target {t} of the win64 FMU libraries failed ({status}); scripts/setup.sh installs the target and the mingw-w64 linker, or package with --no-win64"
                ),
            }));
        }
    }
    Ok(library_dirs(root))
}

/// The folder of the packaged FMUs, `<workspace>/target/fmu`, built and packaged from the
/// current sources once per process: what the tests and benchmarks load, so that `cargo test`
/// on a fresh clone needs no step before it and never tests stale FMUs. The FMUs carry their
/// win64 DLLs where this machine can cross-build them ([`win64_toolchain_missing`]); the
/// tests that load those DLLs ask for them with [`packaged_fmus_with_win64`].
pub fn packaged_fmus() -> Result<PathBuf> {
    static PACKAGED: std::sync::OnceLock<std::result::Result<PathBuf, String>> =
        std::sync::OnceLock::new();
    let win64 = win64_toolchain_missing().is_none();
    PACKAGED
        .get_or_init(|| package_for_tests(win64))
        .clone()
        .map_err(HarnessError::Package)
}

/// [`packaged_fmus`] with the win64 DLLs, which need the Windows target and mingw-w64:
/// where they are missing, an error that says so and names the command that installs them.
pub fn packaged_fmus_with_win64() -> Result<PathBuf> {
    if let Some(missing) = win64_toolchain_missing() {
        return Err(HarnessError::Package(format!(
            "these tests load the FMUs' win64 DLLs, and {missing}: `scripts/setup.sh --wine` installs the Windows target, mingw-w64 and Wine"
        )));
    }
    packaged_fmus()
}

fn package_for_tests(win64: bool) -> std::result::Result<PathBuf, String> {
    let root = workspace_root();
    let out = root.join("target/fmu");
    build_libraries(&root, true, win64)
        .and_then(|(linux, win)| package_all(&root, &linux, win64.then_some(&win), &out))
        .map(|_| out)
        .map_err(|e| e.to_string())
}

/// What this machine lacks to cross-build the win64 DLLs (the Rust standard library for
/// [`WINDOWS_TARGET`], or the mingw-w64 linker on PATH); `None` where it has both.
pub fn win64_toolchain_missing() -> Option<String> {
    let rustc = std::env::var("RUSTC").unwrap_or_else(|_| "rustc".into());
    let libdir = Command::new(&rustc)
        .args(["--print", "target-libdir", "--target", WINDOWS_TARGET])
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| PathBuf::from(String::from_utf8_lossy(&o.stdout).trim()));
    let has_std = libdir.is_some_and(|dir| {
        std::fs::read_dir(dir).is_ok_and(|mut entries| {
            entries.any(|e| e.is_ok_and(|e| e.file_name().to_string_lossy().starts_with("libstd-")))
        })
    });
    if !has_std {
        return Some(format!("the Rust target {WINDOWS_TARGET} is not installed"));
    }
    let linker = "x86_64-w64-mingw32-gcc";
    let on_path = std::env::var_os("PATH")
        .is_some_and(|path| std::env::split_paths(&path).any(|dir| dir.join(linker).is_file()));
    (!on_path).then(|| format!("the mingw-w64 linker {linker} is not on PATH"))
}

/// Write `<out>/<id>.fmu` for every FMU from the built libraries in `lib_dir` (and the
/// win64 DLLs in `win_dir`).
pub fn package_all(
    root: &Path,
    lib_dir: &Path,
    win_dir: Option<&Path>,
    out: &Path,
) -> Result<Vec<PathBuf>> {
    std::fs::create_dir_all(out).map_err(|e| HarnessError::io(out, e))?;
    catalogue::all()
        .map(|fmu| {
            let id = fmu.model_identifier;
            let xml_path = root.join("modelDescription").join(format!("{id}.xml"));
            let lib = lib_dir.join(format!("lib{id}.so"));
            let dll = win_dir.map(|d| d.join(format!("{id}.dll")));
            let resources = fmu.resources.map(|r| root.join(r));
            write_fmu(
                &xml_path,
                &lib,
                dll.as_deref(),
                resources.as_deref(),
                &out.join(format!("{id}.fmu")),
            )
        })
        .collect()
}

/// Zip one FMU (with the win64 DLL `windows_library` where given). The archive is written
/// next to its destination and renamed into place.
pub fn write_fmu(
    xml_path: &Path,
    library: &Path,
    windows_library: Option<&Path>,
    resources: Option<&Path>,
    dest: &Path,
) -> Result<PathBuf> {
    let xml = std::fs::read_to_string(xml_path).map_err(|e| HarnessError::io(xml_path, e))?;
    let md = ModelDescription::parse(&xml).map_err(|e| HarnessError::Fmu {
        path: xml_path.to_path_buf(),
        message: e.to_string(),
    })?;
    let id = md.model_identifier().ok_or_else(|| HarnessError::Fmu {
        path: xml_path.to_path_buf(),
        message: "no CoSimulation modelIdentifier".into(),
    })?;
    let binary = std::fs::read(library).map_err(|e| HarnessError::io(library, e))?;
    let mut entries = vec![
        ("modelDescription.xml".to_string(), xml.into_bytes()),
        (format!("binaries/linux64/{id}.so"), binary),
    ];
    if let Some(dll) = windows_library {
        let data = std::fs::read(dll).map_err(|e| HarnessError::io(dll, e))?;
        entries.push((format!("binaries/win64/{id}.dll"), data));
    }
    if let Some(resources) = resources {
        let mut files: Vec<_> = std::fs::read_dir(resources)
            .map_err(|e| HarnessError::io(resources, e))?
            .filter_map(|e| e.ok())
            .filter(|e| e.path().is_file())
            .collect();
        files.sort_by_key(|e| e.file_name());
        for entry in files {
            let path = entry.path();
            let data = std::fs::read(&path).map_err(|e| HarnessError::io(&path, e))?;
            entries.push((
                format!("resources/{}", entry.file_name().to_string_lossy()),
                data,
            ));
        }
    }
    write_zip(dest, &entries)?;
    Ok(dest.to_path_buf())
}

/// Write a deflated zip of (name, bytes) entries next to `dest` and rename it into place, so a
/// reader never sees half an archive.
pub fn write_zip(dest: &Path, entries: &[(String, Vec<u8>)]) -> Result<()> {
    let tmp = dest.with_extension("zip.tmp");
    // A folder that cannot take the file is the destination's problem: name what was typed.
    let file = std::fs::File::create(&tmp).map_err(|e| HarnessError::io(dest, e))?;
    let mut zip = zip::ZipWriter::new(file);
    let options = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated);
    let zerr = |e: zip::result::ZipError| HarnessError::Package(format!("{}: {e}", tmp.display()));
    for (name, data) in entries {
        zip.start_file(name.as_str(), options).map_err(zerr)?;
        zip.write_all(data).map_err(|e| HarnessError::io(&tmp, e))?;
    }
    zip.finish().map_err(zerr)?;
    std::fs::rename(&tmp, dest).map_err(|e| HarnessError::io(dest, e))
}

//! Where the FMU's resources are: from the `fmuResourceLocation` URI the importer passes, or,
//! where it passes none, from the path of this loaded library (binaries/<platform>/<id>.so
//! inside the unpacked FMU, whose resources/ is two folders up).

use std::path::PathBuf;

/// The folder a `file:` URI names, with percent-escapes decoded, as a path of this platform.
pub fn path_from_file_uri(uri: &str) -> Option<PathBuf> {
    path_from_file_uri_on(uri, cfg!(windows)).map(PathBuf::from)
}

/// [`path_from_file_uri`] for a Windows or a Unix path, as text: `file:///C:/a%20b` is
/// `C:/a b` on Windows (the drive letter's leading slash dropped) and `/C:/a b` on Unix;
/// `file://server/share` is the UNC path `//server/share` on Windows and refused on Unix;
/// `file://C:/x`, the form some tools write, is `C:/x` on Windows.
pub fn path_from_file_uri_on(uri: &str, windows: bool) -> Option<String> {
    let rest = uri
        .strip_prefix("file:")
        .or_else(|| uri.strip_prefix("FILE:"))?;
    let path = if let Some(after) = rest.strip_prefix("//") {
        let slash = after.find('/').unwrap_or(after.len());
        let host = &after[..slash];
        if host.is_empty() || host.eq_ignore_ascii_case("localhost") {
            after[slash..].to_string()
        } else if windows && is_drive(host) {
            after.to_string()
        } else if windows {
            format!("//{after}")
        } else {
            return None;
        }
    } else {
        rest.to_string()
    };
    let decoded = percent_decode(&path)?;
    if windows {
        // "/C:/x" -> "C:/x"; "/C|/x" (an old form) likewise.
        let b = decoded.as_bytes();
        if b.len() >= 3
            && b[0] == b'/'
            && b[1].is_ascii_alphabetic()
            && (b[2] == b':' || b[2] == b'|')
        {
            return Some(format!("{}:{}", &decoded[1..2], &decoded[3..]));
        }
    }
    Some(decoded)
}

/// "C:" or "c|".
fn is_drive(host: &str) -> bool {
    let b = host.as_bytes();
    b.len() == 2 && b[0].is_ascii_alphabetic() && (b[1] == b':' || b[1] == b'|')
}

fn percent_decode(text: &str) -> Option<String> {
    let bytes = text.as_bytes();
    let mut decoded = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = std::str::from_utf8(bytes.get(i + 1..i + 3)?).ok()?;
            decoded.push(u8::from_str_radix(hex, 16).ok()?);
            i += 3;
        } else {
            decoded.push(bytes[i]);
            i += 1;
        }
    }
    String::from_utf8(decoded).ok()
}

/// resources/ of the unpacked FMU this library was loaded from, where it exists.
pub fn resources_beside_library() -> Option<PathBuf> {
    let library = own_library_path()?;
    let root = library.parent()?.parent()?.parent()?;
    let resources = root.join("resources");
    resources.is_dir().then_some(resources)
}

/// The file this code was loaded from.
#[cfg(unix)]
fn own_library_path() -> Option<PathBuf> {
    use std::ffi::{CStr, c_char, c_int, c_void};
    use std::os::unix::ffi::OsStrExt;
    #[repr(C)]
    struct DlInfo {
        dli_fname: *const c_char,
        dli_fbase: *mut c_void,
        dli_sname: *const c_char,
        dli_saddr: *mut c_void,
    }
    unsafe extern "C" {
        fn dladdr(addr: *const c_void, info: *mut DlInfo) -> c_int;
    }
    let mut info = DlInfo {
        dli_fname: std::ptr::null(),
        dli_fbase: std::ptr::null_mut(),
        dli_sname: std::ptr::null(),
        dli_saddr: std::ptr::null_mut(),
    };
    let address = own_library_path as *const c_void;
    // SAFETY: dladdr reads the loader's tables for an address of this library's code and
    // writes the struct we own; it returns 0 when it cannot tell.
    let found = unsafe { dladdr(address, &mut info) };
    if found == 0 || info.dli_fname.is_null() {
        return None;
    }
    // SAFETY: dli_fname is a NUL-terminated path owned by the loader, valid while the library
    // stays loaded (it is: this code is running).
    let name = unsafe { CStr::from_ptr(info.dli_fname) };
    let path = PathBuf::from(std::ffi::OsStr::from_bytes(name.to_bytes()));
    Some(std::fs::canonicalize(&path).unwrap_or(path))
}

/// The file this code was loaded from.
#[cfg(windows)]
fn own_library_path() -> Option<PathBuf> {
    use std::ffi::c_void;
    use std::os::windows::ffi::OsStringExt;
    const FROM_ADDRESS: u32 = 0x4;
    const UNCHANGED_REFCOUNT: u32 = 0x2;
    #[link(name = "kernel32")]
    unsafe extern "system" {
        fn GetModuleHandleExW(flags: u32, address: *const c_void, module: *mut *mut c_void) -> i32;
        fn GetModuleFileNameW(module: *mut c_void, name: *mut u16, size: u32) -> u32;
    }
    let mut module = std::ptr::null_mut();
    // SAFETY: the address is this function's own code; the call writes the module handle we
    // own and, with UNCHANGED_REFCOUNT, takes no reference that would need freeing.
    let ok = unsafe {
        GetModuleHandleExW(
            FROM_ADDRESS | UNCHANGED_REFCOUNT,
            own_library_path as *const c_void,
            &mut module,
        )
    };
    if ok == 0 {
        return None;
    }
    let mut buffer = vec![0u16; 32_768];
    // SAFETY: the buffer is ours and its length is passed; the call writes at most that.
    let n = unsafe { GetModuleFileNameW(module, buffer.as_mut_ptr(), buffer.len() as u32) };
    if n == 0 || n as usize >= buffer.len() {
        return None;
    }
    Some(PathBuf::from(std::ffi::OsString::from_wide(
        &buffer[..n as usize],
    )))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn file_uris_on_unix() {
        let unix = |u: &str| path_from_file_uri_on(u, false);
        assert_eq!(
            unix("file:///tmp/a%20b/resources").as_deref(),
            Some("/tmp/a b/resources")
        );
        assert_eq!(unix("file:/tmp/x").as_deref(), Some("/tmp/x"));
        assert_eq!(unix("file://localhost/tmp/x").as_deref(), Some("/tmp/x"));
        assert_eq!(
            unix("file:///tmp/%C3%A9t%C3%A9").as_deref(),
            Some("/tmp/été")
        );
        assert_eq!(unix("file://server/share"), None);
        assert_eq!(unix("http://x/y"), None);
        assert_eq!(unix("file:///bad%zz"), None);
    }

    #[test]
    fn file_uris_on_windows() {
        let win = |u: &str| path_from_file_uri_on(u, true);
        // What Simulink and Dymola pass, and what Wine's masters pass for the Linux root.
        assert_eq!(
            win("file:///C:/Users/a%20b/resources").as_deref(),
            Some("C:/Users/a b/resources")
        );
        assert_eq!(
            win("file:///Z:/tmp/x/resources").as_deref(),
            Some("Z:/tmp/x/resources")
        );
        assert_eq!(win("file:/C:/x").as_deref(), Some("C:/x"));
        assert_eq!(win("file://localhost/C:/x").as_deref(), Some("C:/x"));
        assert_eq!(win("file://C:/x").as_deref(), Some("C:/x"));
        assert_eq!(win("file:///C|/x").as_deref(), Some("C:/x"));
        assert_eq!(
            win("file:///D:/Pr%C3%BCfung/Test%20FMU").as_deref(),
            Some("D:/Prüfung/Test FMU")
        );
        assert_eq!(
            win("file://server/share/fmu").as_deref(),
            Some("//server/share/fmu")
        );
    }

    #[test]
    fn this_library_knows_its_own_path() {
        // Linked into the test binary, this code's file is that binary: the one the
        // operating system says is running.
        let path = own_library_path().expect("the loader names this code's file");
        let running = std::fs::canonicalize(std::env::current_exe().unwrap()).unwrap();
        assert_eq!(std::fs::canonicalize(&path).unwrap(), running);
    }
}

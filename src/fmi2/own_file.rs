//! The path of the library file this code was loaded from, asked of the platform's loader on
//! Windows (`GetModuleHandleExW` from an address, `GetModuleFileNameW`) and macOS (`dladdr`).
//! Linux needs no unsafe code for it: [`super::packaging`] reads `/proc/self/maps`.
#![allow(unsafe_code)]

/// The file holding this function's code, if the loader says.
#[cfg(windows)]
pub fn library_file() -> Option<String> {
    use windows_sys::Win32::System::LibraryLoader::{
        GetModuleFileNameW, GetModuleHandleExW, GET_MODULE_HANDLE_EX_FLAG_FROM_ADDRESS,
        GET_MODULE_HANDLE_EX_FLAG_UNCHANGED_REFCOUNT,
    };
    let address = library_file as fn() -> Option<String> as *const u16;
    let mut module = std::ptr::null_mut();
    // SAFETY: `address` lies in this module's code; with UNCHANGED_REFCOUNT the handle needs
    // no release, and `module` is a valid out-pointer.
    let found = unsafe {
        GetModuleHandleExW(
            GET_MODULE_HANDLE_EX_FLAG_FROM_ADDRESS | GET_MODULE_HANDLE_EX_FLAG_UNCHANGED_REFCOUNT,
            address,
            &mut module,
        )
    };
    if found == 0 {
        return None;
    }
    // Long paths reach 32767 UTF-16 units.
    let mut buffer = vec![0u16; 32768];
    let capacity = u32::try_from(buffer.len()).ok()?;
    // SAFETY: `buffer` holds `capacity` units; the call writes at most that many.
    let length = unsafe { GetModuleFileNameW(module, buffer.as_mut_ptr(), capacity) } as usize;
    (length > 0 && length < buffer.len()).then(|| String::from_utf16_lossy(&buffer[..length]))
}

/// The file holding this function's code, if the loader says.
#[cfg(target_os = "macos")]
pub fn library_file() -> Option<String> {
    let address = library_file as fn() -> Option<String> as *const libc::c_void;
    // SAFETY: Dl_info is plain pointers, valid when zeroed; dladdr only writes it.
    let mut info: libc::Dl_info = unsafe { std::mem::zeroed() };
    // SAFETY: any address may be asked about; `info` is a valid out-pointer.
    if unsafe { libc::dladdr(address, &mut info) } == 0 || info.dli_fname.is_null() {
        return None;
    }
    // SAFETY: dladdr's file name is a NUL-terminated string owned by the loader, alive while
    // the library is loaded (it is: this code runs from it).
    let name = unsafe { std::ffi::CStr::from_ptr(info.dli_fname) };
    Some(name.to_string_lossy().into_owned())
}

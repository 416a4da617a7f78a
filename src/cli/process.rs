//! What the command line sets up for the whole process before any subcommand runs: removal of
//! the staged outputs on SIGINT / SIGTERM, and a private runtime folder for Mesa's Vulkan
//! drivers when the session has none.

use std::os::unix::fs::{DirBuilderExt, MetadataExt, PermissionsExt};
use std::path::Path;

use signal_hook::consts::{SIGINT, SIGTERM};
use signal_hook::iterator::Signals;

/// On SIGINT or SIGTERM: removes every uncommitted output ([`wangfab::export::abandon_all`]),
/// says so and exits with 128 + the signal's number, as the shell reports a death by signal.
pub fn remove_outputs_on_signals() {
    let Ok(mut signals) = Signals::new([SIGINT, SIGTERM]) else { return };
    std::thread::spawn(move || {
        if let Some(signal) = signals.forever().next() {
            wangfab::export::abandon_all();
            eprintln!("wangfab: interrupted: nothing was written");
            std::process::exit(128 + signal);
        }
    });
}

/// Mesa's window-system code prints "XDG_RUNTIME_DIR is invalid or not set" when the Vulkan
/// loader starts without one (a service, a container, `su`). wangfab opens no window outside the
/// viewer, so a private folder (mode 0700, owned by the user, as the XDG spec asks) stands in.
/// Must run before any thread starts.
pub fn ensure_runtime_dir() {
    if std::env::var_os("XDG_RUNTIME_DIR").is_some_and(|d| is_private_dir(Path::new(&d))) {
        return;
    }
    let uid = std::fs::metadata("/proc/self").map(|m| m.uid()).unwrap_or(0);
    let dir = std::env::temp_dir().join(format!("wangfab-runtime-{uid}"));
    let _ = std::fs::DirBuilder::new().mode(0o700).create(&dir);
    if is_private_dir(&dir) {
        // SAFETY: called at the start of main, before any other thread exists.
        unsafe { std::env::set_var("XDG_RUNTIME_DIR", dir) };
    }
}

/// A folder of this user's that only this user can enter.
fn is_private_dir(dir: &Path) -> bool {
    let own_uid = std::fs::metadata("/proc/self").map(|m| m.uid()).ok();
    std::fs::symlink_metadata(dir)
        .is_ok_and(|m| m.is_dir() && Some(m.uid()) == own_uid && m.permissions().mode() & 0o077 == 0)
}
